"""The training stages: build everything from config, fit, and report ``results.json`` entries.

Each stage writes into ``<run_dir>/<stage>/``: ``checkpoints/`` (``best-*.ckpt`` by
``val/loss`` and ``last.ckpt``), the loggers' folders (``csv/``, ``tensorboard/``,
``wandb/``) and, for the CAE, ``figures/``.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pytorch_lightning as pl
from hydra.utils import instantiate
from omegaconf import DictConfig
from pytorch_lightning.callbacks import Callback, ModelCheckpoint
from pytorch_lightning.loggers import Logger

from tactile_lfd.data.artifacts import set_aside
from tactile_lfd.data.processed import ProcessedEpisode
from tactile_lfd.models.bc_net import build_bc_net
from tactile_lfd.models.cae import ConvAutoencoder
from tactile_lfd.models.checkpoints import DamagedCheckpointError, load_checkpoint, plain_config
from tactile_lfd.models.datamodules import (
    DemoDataModule,
    TactileFramesDataModule,
    pinned,
    select_kinds,
)
from tactile_lfd.models.factory import load_policy
from tactile_lfd.models.figures import ReconstructionFigures
from tactile_lfd.models.latents import cached_latents
from tactile_lfd.models.modules import BCModule, CAEModule, StageModule

log = logging.getLogger(__name__)

LAST = "last.ckpt"
POLICY = "policy.pt"
"""The whole trained policy of ``train_bc`` (encoder, BC network, their config), in ``bc/``."""


def build_loggers(logger_cfg: DictConfig, save_dir: Path) -> list[Logger]:
    """Instantiate every non-null entry of ``cfg.logger``, writing under ``save_dir``."""
    return [
        instantiate(entry, save_dir=str(save_dir))
        for entry in logger_cfg.values()
        if entry is not None
    ]


def close_loggers(loggers: Sequence[Logger]) -> None:
    """End the loggers' runs, so that the next stage starts its own (wandb)."""
    for logger in loggers:
        logger.finalize("success")
        finish = getattr(logger.experiment, "finish", None)
        if callable(finish):
            finish()


def build_trainer(
    cfg: DictConfig,
    stage_dir: Path,
    max_epochs: int,
    callbacks: Sequence[Callback] = (),
    monitor: str = "val/loss",
) -> tuple[pl.Trainer, ModelCheckpoint]:
    """A Trainer from ``cfg.trainer`` and ``cfg.logger`` with best/last checkpointing.

    Args:
        cfg: The composed config.
        stage_dir: The stage's folder in the run directory.
        max_epochs: Epochs of this stage.
        callbacks: Stage-specific callbacks, added to the configured ones.
        monitor: The validation metric whose minimum is the best checkpoint.

    ``last.ckpt`` is written by a callback of its own after every epoch: Lightning 2.6
    writes a ``save_last`` checkpoint only when a top-k one is written, so after the best
    epoch it would keep the best weights, and a resumed run would restart from there.

    Returns:
        The trainer and its best-checkpoint callback.
    """
    checkpoint = ModelCheckpoint(
        dirpath=stage_dir / "checkpoints",
        filename="best-{epoch:03d}",
        monitor=monitor,
        mode="min",
        save_top_k=1,
        auto_insert_metric_name=False,
    )
    last = ModelCheckpoint(
        dirpath=stage_dir / "checkpoints",
        filename=LAST.removesuffix(".ckpt"),
        save_top_k=1,
        enable_version_counter=False,
    )
    trainer = instantiate(
        cfg.trainer,
        callbacks=[checkpoint, last, *callbacks, *instantiate(cfg.trainer.callbacks)],
        logger=build_loggers(cfg.logger, stage_dir) or False,
        max_epochs=max_epochs,
        default_root_dir=str(stage_dir),
    )
    return trainer, checkpoint


def checkpoint_stage(path: str | Path) -> str | None:
    """The stage that wrote the checkpoint at ``path`` (``None`` if it is not marked).

    Raises:
        CheckpointError: If the checkpoint would run code or is damaged
            (:func:`~tactile_lfd.models.checkpoints.load_checkpoint`).
    """
    return load_checkpoint(path).get("stage")


def resume_checkpoint(resume: Any, stage: str, stage_dir: Path) -> str | None:
    """The checkpoint ``train.resume`` asks the stage ``stage`` to continue from.

    Args:
        resume: ``false``/``null``; ``true`` (``stage_dir``'s last checkpoint); a run
            directory (its ``<stage>/checkpoints/last.ckpt``); or a ``.ckpt`` file. Only
            a checkpoint the stage ``stage`` wrote is used.
        stage: ``cae`` or ``bc``.
        stage_dir: The stage's folder in this run.

    Returns:
        The path, or ``None`` to start afresh (also when the last checkpoint is missing).

    Raises:
        FileNotFoundError: If a ``.ckpt`` file is named and missing.
        CheckpointError: If the checkpoint would run code or is damaged (read here, before
            Lightning loads it, so that the error names it). With ``true``, a last checkpoint
            of this stage that cannot be read (a write cut short) is logged and moved
            aside to ``last.ckpt.damaged-<time>`` instead, and the stage starts afresh; one
            that would run code is refused.
    """
    if resume in (None, False):
        return None
    path = Path(str(resume))
    if path.suffix == ".ckpt":
        if not path.is_file():
            raise FileNotFoundError(f"train.resume={resume}: no such checkpoint")
    else:
        path = (stage_dir if resume is True else path / stage) / "checkpoints" / LAST
        if not path.is_file():
            log.info("train.resume: no %s, stage %s starts afresh", path, stage)
            return None
    try:
        written_by = checkpoint_stage(path)
    except DamagedCheckpointError as error:
        if resume is not True:
            raise
        # this stage's own last checkpoint, damaged (say its write was killed): kept aside
        log.warning("train.resume: %s; moved to %s, stage %s starts afresh", error,
                    set_aside(path), stage)
        return None
    return str(path) if written_by == stage else None


def _fit_and_evaluate(
    cfg: DictConfig,
    module: StageModule,
    datamodule: pl.LightningDataModule,
    stage_dir: Path,
    max_epochs: int,
    callbacks: Sequence[Callback] = (),
) -> tuple[pl.Trainer, str, dict[str, float], dict[str, float]]:
    """Fit (resuming as ``train.resume`` says), then evaluate the best weights.

    Lightning loads every checkpoint here with ``weights_only=True``
    (:mod:`tactile_lfd.models.checkpoints`).

    Returns:
        The trainer, the best (else last) checkpoint path (``""`` if none was written), the
        validation metrics and the test metrics (empty without a test split).
    """
    trainer, checkpoint = build_trainer(cfg, stage_dir, max_epochs, callbacks, module.monitor)
    trainer.fit(
        module,
        datamodule=datamodule,
        ckpt_path=resume_checkpoint(cfg.train.resume, module.stage, stage_dir),
        weights_only=True,
    )
    best = checkpoint.best_model_path or _last_written(stage_dir)
    evaluation = {"datamodule": datamodule, "ckpt_path": best or None, "verbose": False,
                  "weights_only": True}
    [val] = trainer.validate(module, **evaluation)
    test = {}
    if len(datamodule.datasets["test"]):
        [test] = trainer.test(module, **evaluation)
    close_loggers(trainer.loggers)
    return trainer, best, val, test


def _last_written(stage_dir: Path) -> str:
    """The stage's ``last.ckpt``, or ``""`` if none was written."""
    path = stage_dir / "checkpoints" / LAST
    return str(path) if path.is_file() else ""


def _stage_dir(run_dir: str | Path, stage: str) -> Path:
    path = Path(run_dir) / stage
    path.mkdir(parents=True, exist_ok=True)
    return path


def train_cae(
    cfg: DictConfig, episodes: Sequence[ProcessedEpisode], run_dir: str | Path
) -> dict[str, Any]:
    """Train the tactile encoder on the frames of ``cfg.encoder.kinds`` episodes.

    Args:
        cfg: The composed config (``encoder`` with its ``seed``, ``trainer``, ``logger``,
            ``train``).
        episodes: Processed episodes; those of other kinds are ignored.
        run_dir: The run directory; the stage writes into ``run_dir/cae``.

    Returns:
        ``results.json``'s ``cae`` entries: ``val_mse``, ``val_ssim``, ``val_loss``,
        ``checkpoint`` (best weights; load them with :func:`load_encoder`),
        ``latent_shape``, ``epochs``, ``global_step``.

    Raises:
        ValueError: If the images' size is not ``cfg.encoder.net.input_size``.
        NonFiniteLossError: At the first NaN or infinite loss (naming the stage and step).
    """
    pl.seed_everything(cfg.encoder.seed, workers=True)
    stage_dir = _stage_dir(run_dir, "cae")
    datamodule = TactileFramesDataModule(
        select_kinds(episodes, cfg.encoder.kinds),
        split=cfg.encoder.split,
        batch_size=cfg.encoder.batch_size,
        num_workers=cfg.train.num_workers,
        pin_memory=pinned(cfg.train.pin_memory, cfg.trainer.accelerator),
    )
    net: ConvAutoencoder = instantiate(cfg.encoder.net)
    if datamodule.image_size != net.input_size:
        raise ValueError(
            f"tactile images are {datamodule.image_size} px but "
            f"encoder.net.input_size={net.input_size}"
        )
    module = CAEModule(net, instantiate(cfg.encoder.optimizer),
                       {"encoder": {"net": plain_config(cfg.encoder.net)}})
    figures = ReconstructionFigures(stage_dir / "figures", cfg.encoder.num_logged_images)
    trainer, best, val, _ = _fit_and_evaluate(
        cfg, module, datamodule, stage_dir, cfg.encoder.max_epochs, [figures]
    )
    return {
        "val_mse": val["val/mse"],
        "val_ssim": val["val/ssim"],
        "val_loss": val["val/loss"],
        "checkpoint": best,
        "latent_shape": list(net.latent_shape),
        "epochs": trainer.current_epoch,
        "global_step": trainer.global_step,
    }


def train_bc(
    cfg: DictConfig,
    episodes: Sequence[ProcessedEpisode],
    encoder: ConvAutoencoder,
    run_dir: str | Path,
    dataset_key: str | None = None,
    heldout: Sequence[ProcessedEpisode] = (),
) -> dict[str, Any]:
    """Train the BC network on the cached latents of the frozen ``encoder``.

    Args:
        cfg: The composed config (``fusion``, ``policy``, ``trainer``, ``logger``,
            ``train``, ``seed``).
        episodes: Processed episodes; those not of ``cfg.policy.kinds`` are ignored.
        encoder: The trained tactile encoder (not updated).
        run_dir: The run directory; the stage writes into ``run_dir/bc``.
        dataset_key: Names the episodes in the latent cache's key (default: a hash of them).
        heldout: Episodes never trained on that validate and test instead of the random
            split of ``cfg.policy.split`` (see :func:`~.datamodules.heldout_split`).

    Returns:
        ``results.json``'s ``bc`` entries: ``val_loss``, ``test_loss`` (over whole chunks;
        ``None`` without a test split), ``test_loss_next`` (the next frame's),
        ``input_shape``, ``bottleneck_shape``, ``checkpoint`` (load it with
        :func:`load_policy`), ``policy`` (the whole policy, best weights and config: load
        it with ``Policy.from_checkpoint``), ``latents_cached``, ``epochs``, ``global_step``.

    Raises:
        NonFiniteLossError: At the first NaN or infinite loss (naming the stage and step).
    """
    pl.seed_everything(cfg.seed, workers=True)
    stage_dir = _stage_dir(run_dir, "bc")
    demos = select_kinds(episodes, cfg.policy.kinds) + list(heldout)
    net = build_bc_net(cfg, encoder.latent_shape)
    latents, cached = None, False
    if net.uses_tactile:
        latents, cached = cached_latents(
            encoder, demos, cfg.train.latent_cache_dir, dataset_key, cfg.policy.encode_batch_size,
            cfg.data.lock_timeout,
        )
    datamodule = DemoDataModule(
        demos,
        latents,
        instantiate(cfg.policy.tactile),
        split=cfg.policy.split,
        batch_size=cfg.policy.batch_size,
        num_workers=cfg.train.num_workers,
        pin_memory=pinned(cfg.train.pin_memory, cfg.trainer.accelerator),
        heldout=[e.name for e in heldout],
        chunk=cfg.policy.chunk,
    )
    net.fit_normalizers(datamodule.train_arrays())
    module = BCModule(
        net,
        instantiate(cfg.policy.optimizer),
        cfg.policy.lambda_rel,
        cfg.policy.state_noise,
        cfg.policy.monitor,
        str(cfg.policy.lr_schedule),
    )
    trainer, best, val, test = _fit_and_evaluate(
        cfg, module, datamodule, stage_dir, cfg.policy.max_epochs
    )
    policy = load_policy(cfg, encoder, best).save(stage_dir / POLICY) if best else ""
    return {
        "val_loss": val["val/loss"],
        "test_loss": test.get("test/loss"),
        "test_loss_next": test.get("test/loss_next"),
        "input_shape": list(net.input_shape),
        "bottleneck_shape": list(net.bottleneck_shape),
        "checkpoint": best,
        "policy": str(policy),
        "latents_cached": cached,
        "epochs": trainer.current_epoch,
        "global_step": trainer.global_step,
    }
