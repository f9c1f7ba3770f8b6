"""The top-level config schema, its registration in Hydra's ConfigStore, and composing it.

Defaults live in the dataclass schemas (here and in each package's ``schema`` module); YAML
files under ``conf/`` hold only what makes an option that option (the deltas), so the Python
API (``TactipConfig()``, ``tactile_lfd.sim.load(name)``) and ``python run.py`` run the same
values. Because ``conf/config.yaml`` starts its defaults list with ``config_schema``, every
group option is merged into a typed, struct-mode node: a misspelt key, a value of the wrong
type or a value outside an enum fails when the config is composed, naming the key (and the
valid values). What a type cannot say (``stage`` and ``policy.monitor`` names, bounds of
numbers, sizes the CAE can take, Lightning's precision, the evaluation's objects) is checked
by :func:`validate`, all at once and in well under a second: :func:`compose` calls it, and
so does ``run.py`` before the first stage.

:func:`compose` is the one way code outside ``run.py`` composes the config (tests, tools,
benchmarks, docs); :func:`~tactile_lfd.structured.to_dataclass` turns a node into its schema.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig, ListConfig, OmegaConf

from tactile_lfd.data.schema import (
    DataConfig,
    ExportConfig,
    ImporterConfig,
    PreprocessConfig,
    register_data_configs,
)
from tactile_lfd.demos.schema import CollectConfig, register_demo_configs
from tactile_lfd.evaluation.schema import DaggerConfig, EvalConfig, register_eval_configs
from tactile_lfd.models.schema import (
    MONITORS,
    EncoderConfig,
    FusionConfig,
    LoggerConfig,
    PolicyConfig,
    TrainConfig,
    TrainerConfig,
    register_model_configs,
)
from tactile_lfd.saliency.schema import SaliencyConfig, register_saliency_configs
from tactile_lfd.sim.schema import RobotConfig, TaskConfig, register_sim_configs
from tactile_lfd.structured import to_dataclass
from tactile_lfd.tactile.schema import TactipConfig, register_tactile_configs

__all__ = ["CONF_DIR", "Config", "StageName", "compose", "register_configs", "to_dataclass",
           "stage_names", "validate"]

CONF_DIR = Path(__file__).resolve().parent / "conf"
"""The package's ``conf/`` (``pkg://tactile_lfd.conf``, what ``run.py`` composes): in a checkout
a link to the repository's top-level ``conf/``, in a wheel a copy of it."""


class StageName(StrEnum):
    """The stages ``stage=`` selects (:data:`tactile_lfd.study.pipeline.STAGES`), in run order."""

    import_ = "import"
    preview = "preview"
    collect = "collect"
    export = "export"
    preprocess = "preprocess"
    train_cae = "train_cae"
    train_bc = "train_bc"
    dagger = "dagger"
    evaluate = "evaluate"
    saliency = "saliency"
    report = "report"


def stage_names(selection: Any) -> list[StageName] | None:
    """``cfg.stage`` as stage names: ``None`` (the study), or the names given.

    Args:
        selection: ``None``, one name, or a list of names.

    Raises:
        ValueError: If a name is not a stage; the message lists the valid names.
    """
    if selection is None:
        return None
    names = list(selection) if isinstance(selection, list | tuple | ListConfig) else [selection]
    valid = [s.value for s in StageName]
    unknown = [str(n) for n in names if str(n) not in valid]
    if unknown:
        raise ValueError(f"stage={unknown} is not a stage; known stages: {valid}")
    return [StageName(str(n)) for n in names]


POSITIVE = (
    "task.time_limit", "task.physics_rate_hz", "task.n_sub_steps", "task.lift_height",
    "task.hold_duration", "task.knock_off.speed", "task.divergence_speed", "data.num_demos",
    "collect.demo_attempts", "collect.cae_trial_time", "collect.workers",
    "preprocess.image_size", "preprocess.chunk_frames", "encoder.net.latent_size",
    "encoder.batch_size", "encoder.max_epochs", "encoder.optimizer.lr", "policy.chunk",
    "policy.replan_every",
    "policy.step_fraction", "policy.batch_size", "policy.max_epochs", "policy.encode_batch_size",
    "policy.optimizer.lr", "policy.head.bottleneck_size", "trainer.devices",
    "trainer.num_nodes", "trainer.accumulate_grad_batches", "trainer.log_every_n_steps",
    "trainer.check_val_every_n_epoch", "eval.episodes", "eval.workers", "eval.torch_threads",
    "eval.pushes.duration", "eval.video.width", "eval.video.height", "eval.video.stride",
    "data.lock_timeout", "eval.wall_time_limit", "collect.wall_time_limit",
    "dagger.episodes", "dagger.max_epochs", "dagger.workers",
    "demonstrator.params.touch_steepest",
)
"""Keys whose value must be above 0 (``null``, where allowed, is not checked)."""
NON_NEGATIVE = (
    "seed", "data.seed", "data.num_cae_trials", "data.num_heldout_demos", "encoder.seed",
    "eval.seed", "task.initial_pose.position_range", "task.initial_pose.yaw_range_deg",
    "eval.initial_pose.position_range", "eval.initial_pose.yaw_range_deg",
    "task.knock_off.onset", "task.knock_off.clearance", "task.table_friction", "task.impratio",
    "preprocess.command_lead", "encoder.optimizer.weight_decay",
    "policy.optimizer.weight_decay", "policy.ensemble_decay", "policy.lambda_rel",
    "trainer.num_sanity_val_steps", "train.num_workers", "eval.pushes.count",
    "eval.video.per_protocol", "dagger.rounds", "export.crf",
)
"""Keys whose value must be 0 or above."""
FRACTIONS = ("encoder.split", "policy.split")
"""Splits whose ``val_fraction`` and ``test_fraction`` lie in [0, 1) and sum below 1."""
ODD = ("preprocess.image_median_kernel", "preprocess.command_median_kernel",
       "preprocess.ssim_window")
"""Filter sides: odd integers, 1 or above."""
UPPER = {"task.physics_rate_hz": 20000.0, "task.n_sub_steps": 1000, "export.crf": 51,
         "demonstrator.params.touch_steepest": math.pi / 2}
"""Largest sensible values (a physics rate of 1e7 Hz runs for days; an angle below the
horizontal within a quarter turn; ``null``, where allowed, is not checked)."""
PRECISIONS = ("64-true", "32-true", "16-true", "16-mixed", "bf16-true", "bf16-mixed",
              "transformer-engine", "transformer-engine-float16", "64", "32", "16", "bf16")
"""``trainer.precision`` values Lightning accepts."""


def _bad(key: str, value: Any, rule: str) -> ValueError:
    return ValueError(f"{key}={value!r} is invalid: it must {rule}")


def _check_numbers(cfg: DictConfig) -> None:
    """The bounds of :data:`POSITIVE`, :data:`NON_NEGATIVE`, :data:`UPPER` and :data:`ODD`."""
    for keys, fails, rule in ((POSITIVE, lambda v: v <= 0, "be above 0"),
                              (NON_NEGATIVE, lambda v: v < 0, "be 0 or above")):
        for key in keys:
            value = OmegaConf.select(cfg, key)
            if value is not None and fails(value):
                raise _bad(key, value, rule)
    for key, high in UPPER.items():
        if (value := OmegaConf.select(cfg, key)) is not None and value > high:
            raise _bad(key, value, f"be at most {high:g}")
    for key in ODD:
        value = OmegaConf.select(cfg, key)
        if value < 1 or value % 2 != 1:
            raise _bad(key, value, "be an odd integer, 1 or above")
    for key in FRACTIONS:
        split = OmegaConf.select(cfg, key)
        fractions = (split.val_fraction, split.test_fraction)
        if not all(0 <= f < 1 for f in fractions) or sum(fractions) >= 1:
            raise _bad(f"{key}.val_fraction/test_fraction", list(fractions),
                       "each lie in [0, 1) and sum below 1")


def _check_models(cfg: DictConfig) -> None:
    """The CAE's sizes, Lightning's precision and progress bar, replanning within a chunk."""
    from tactile_lfd.models.layers import halvings

    size, latent = cfg.preprocess.image_size, cfg.encoder.net.latent_size
    try:
        stages = halvings(size, latent)
    except ValueError:
        stages = -1
    if not 0 <= stages <= len(cfg.encoder.net.channels):
        raise _bad("preprocess.image_size", size,
                   f"be encoder.net.latent_size={latent} times 2**k with k <= "
                   f"{len(cfg.encoder.net.channels)} (the encoder's conv layers)")
    if str(cfg.trainer.precision) not in PRECISIONS:
        raise _bad("trainer.precision", cfg.trainer.precision, f"be one of {list(PRECISIONS)}")
    if cfg.trainer.accelerator == "cpu" and str(cfg.trainer.precision).startswith("16"):
        raise _bad("trainer.precision", cfg.trainer.precision,
                   "not be float16 with trainer.accelerator=cpu (mixed float16 is for GPUs): "
                   "use 32-true or bf16-mixed, or trainer=gpu")
    bars = [c.get("_target_", "") for c in cfg.trainer.callbacks or ()
            if str(c.get("_target_", "")).endswith("ProgressBar")]
    if bars and not cfg.trainer.enable_progress_bar:
        raise _bad("trainer.enable_progress_bar", False,
                   f"be true while trainer.callbacks holds {bars} (or set trainer.callbacks=[])")
    if cfg.policy.replan_every > cfg.policy.chunk:
        raise _bad("policy.replan_every", cfg.policy.replan_every,
                   f"lie in [1, policy.chunk={cfg.policy.chunk}] (a chunk's frames)")


def validate(cfg: DictConfig) -> DictConfig:
    """Check at once, before any stage runs, the values the schema cannot type; returns ``cfg``.

    ``stage`` and ``policy.monitor`` against their names, the numeric bounds
    (:data:`POSITIVE`, :data:`NON_NEGATIVE`, :data:`FRACTIONS`, :data:`ODD`, :data:`UPPER`),
    the CAE's input size, Lightning's precision and progress bar, and the evaluation's
    objects and directions (:func:`tactile_lfd.evaluation.protocols.check`), the rig's
    uncertainty ranges (:func:`tactile_lfd.sim.uncertainty.check`) and the arms' gains'
    signs (:func:`tactile_lfd.sim.panda.controller.check_signs`): the whole config,
    whichever stages run.

    Raises:
        ValueError: Naming the key, its value and the valid values or range.
    """
    from tactile_lfd.evaluation.protocols import check as check_protocols
    from tactile_lfd.sim.panda.controller import check_signs as check_arm
    from tactile_lfd.sim.uncertainty import as_config as check_uncertainty

    stage_names(cfg.stage)
    if cfg.policy.monitor not in MONITORS:
        raise ValueError(
            f"policy.monitor={cfg.policy.monitor!r} is not a BC metric; valid: {list(MONITORS)}"
        )
    _check_numbers(cfg)
    _check_models(cfg)
    check_protocols(cfg)
    check_uncertainty(cfg.task.uncertainty)
    if cfg.robot.arm is not None:
        check_arm(cfg.robot.arm)
    return cfg


@dataclass
class PreviewConfig:
    """The ``preview`` stage: the reference roll-and-lift, recorded.

    Attributes:
        frames: PNG snapshots spread over the episode.
        video: Write ``preview.mp4`` (scene camera beside both tactile frames).
        video_fps: The video's frame rate (every ``60 / video_fps``-th control step).
        progress: Show a progress bar over the episode's control steps.
    """

    frames: int = 4
    video: bool = True
    video_fps: int = 30
    progress: bool = True


@dataclass
class Config:
    """Everything ``run.py`` composes.

    Attributes:
        seed: Seeds the BC training of this job (collection: ``data.seed``; the CAE:
            ``encoder.seed``).
        stage: ``null`` (the study's stages: ``collect`` .. ``report``), one
            :class:`StageName` (``stage=preview``) or a list (``stage=[collect,preprocess]``);
            checked by :func:`validate`.
        optimized_metric: The dotted key of ``results.json`` a job returns to a sweeper
            (``bc.val_loss``, ``eval.initial_pose.success_rate``; ``conf/hparams_search/``);
            ``null``: none.
    """

    task: TaskConfig = field(default_factory=TaskConfig)
    tactile: TactipConfig = field(default_factory=TactipConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    preview: PreviewConfig = field(default_factory=PreviewConfig)
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    fusion: FusionConfig = field(default_factory=FusionConfig)
    policy: PolicyConfig = field(default_factory=PolicyConfig)
    trainer: TrainerConfig = field(default_factory=TrainerConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    train: TrainConfig = field(default_factory=TrainConfig)
    data: DataConfig = field(default_factory=DataConfig)
    preprocess: PreprocessConfig = field(default_factory=PreprocessConfig)
    importer: ImporterConfig = field(default_factory=ImporterConfig)
    export: ExportConfig = field(default_factory=ExportConfig)
    demonstrator: Any = None
    collect: CollectConfig = field(default_factory=CollectConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    saliency: SaliencyConfig = field(default_factory=SaliencyConfig)
    dagger: DaggerConfig = field(default_factory=DaggerConfig)
    seed: int = 0
    stage: Any = None
    optimized_metric: str | None = None


@functools.cache
def register_configs() -> None:
    """Store every schema so YAML defaults lists can name them (``<group>_schema``).

    Once per process: Hydra's ConfigStore is a process-wide singleton, and storing the
    schemas again (a fifth of a :func:`compose`) changes nothing.
    """
    cs = ConfigStore.instance()
    cs.store(name="config_schema", node=Config)
    register_sim_configs(cs)
    register_tactile_configs(cs)
    register_model_configs(cs)
    register_data_configs(cs)
    register_demo_configs(cs)
    register_eval_configs(cs)
    register_saliency_configs(cs)


def compose(overrides: Sequence[str] = (), *, return_hydra_config: bool = False) -> DictConfig:
    """``conf/config.yaml`` composed with ``overrides``, as ``python run.py`` would.

    Args:
        overrides: Hydra overrides, e.g. ``["encoder=cae_small", "seed=1"]``.
        return_hydra_config: Keep the ``hydra`` node (its help, sweeper, launcher).

    Returns:
        The composed, validated config.

    Raises:
        hydra.errors.ConfigCompositionException: On an unknown option, key or value.
        ValueError: From :func:`validate`.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir

    register_configs()
    with initialize_config_dir(version_base="1.3", config_dir=str(CONF_DIR)):
        cfg = hydra_compose(
            "config", overrides=list(overrides), return_hydra_config=return_hydra_config
        )
    return validate(cfg)
