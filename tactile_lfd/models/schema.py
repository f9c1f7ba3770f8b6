"""Typed schemas of the model and training config groups.

Groups: ``encoder``, ``fusion``, ``policy`` (with its ``policy/head`` schemas and the
``policy/combination`` markers), ``trainer``, ``logger``; and the top-level ``train`` node.
Defaults live here; ``conf/<group>/*.yaml`` hold each option's deltas and name their schema
first in their defaults list, so misspelt keys, wrong types and values outside an enum
(``policy.target``, ``kinds``) fail when the config is composed.

Valid ``fusion`` x ``policy`` pairs are the files of ``conf/policy/combination/``, named
``<fusion>_<policy>.yaml``: ``conf/config.yaml`` selects ``policy/combination:
${fusion}_${policy}``, so an unsupported pair fails at compose time and Hydra's message lists
the valid ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from tactile_lfd.data.schema import EpisodeKind

MONITORS = ("val/loss_next", "val/loss")
"""The BC metrics ``policy.monitor`` may name (checked by :func:`tactile_lfd.config.validate`)."""


class Target(StrEnum):
    """What the BC head predicts (:mod:`tactile_lfd.models.bc_net`).

    ``absolute``: the commanded poses (the paper's); ``delta``: their displacement from the
    measured poses (the policy adds it back).
    """

    absolute = "absolute"
    delta = "delta"


class LrSchedule(StrEnum):
    """The BC training's learning-rate schedule (:class:`~tactile_lfd.models.modules.StageModule`).

    ``constant``: the optimizer's rate throughout (the default); ``cosine``: annealed to 0
    over ``max_epochs``.
    """

    constant = "constant"
    cosine = "cosine"


class SsimFeature(StrEnum):
    """How the BC network reads each sensor's SSIM ``e_t`` (:mod:`tactile_lfd.models.bc_net`).

    ``ssim``: the SSIM itself, standardised (the paper's); ``log_dissimilarity``:
    ``-log10(1 - e_t + 1e-4)``, standardised (beyond the paper), which spreads the SSIM's
    last per mille (a tip resting on the desk: 0.99-0.999) over about as wide a range as
    the rest (an object's press: 0.8-0.95).
    """

    ssim = "ssim"
    log_dissimilarity = "log_dissimilarity"


@dataclass
class OptimizerConfig:
    """A ``torch.optim`` optimizer, built as a partial that the module gives its parameters."""

    _target_: str = "torch.optim.Adam"
    _partial_: bool = True
    lr: float = 1e-3
    weight_decay: float = 0.0


@dataclass
class SplitConfig:
    """Train/val/test split BY EPISODE (never by frame); see ``split_by_episode``."""

    val_fraction: float = 0.2
    test_fraction: float = 0.0
    seed: int = 0


@dataclass
class CAENetConfig:
    """``ConvAutoencoder``: ``channels`` lists the encoder's conv layers (last = latent maps).

    The decoder mirrors them, so the network has ``2 * len(channels)`` conv layers.
    """

    _target_: str = "tactile_lfd.models.cae.ConvAutoencoder"
    input_size: int = "${oc.select:preprocess.image_size,64}"  # type: ignore[assignment]
    channels: list[int] = field(default_factory=lambda: [32, 64, 64, 16])
    latent_size: int = 16


@dataclass
class EncoderConfig:
    """The tactile encoder and how it is trained (``train_cae``).

    ``kinds`` selects the episodes whose frames (both sensors) train it: ``[cae_trial]`` as
    in the paper, ``[cae_trial, demo]`` to add the demonstrations.
    """

    name: str = MISSING
    net: CAENetConfig = field(default_factory=CAENetConfig)
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    kinds: list[EpisodeKind] = field(default_factory=lambda: [EpisodeKind.cae_trial])
    split: SplitConfig = field(default_factory=SplitConfig)
    batch_size: int = 32
    max_epochs: int = 20
    num_logged_images: int = 8
    # seeds the CAE's training, apart from the job's ``seed`` (BC), so jobs can share it
    seed: int = 0


@dataclass
class FusionModuleConfig:
    """A fusion module of :mod:`tactile_lfd.models.fusion` (they take no arguments)."""

    _target_: str = MISSING


@dataclass
class FusionConfig:
    """How latent maps, SSIM differences and proprioception become the head's input."""

    name: str = MISSING
    module: FusionModuleConfig = field(default_factory=FusionModuleConfig)


@dataclass
class HeadConfig:
    """A fully connected head (``FCNHead``); ``input_shape`` is given at build time."""

    _target_: str = "tactile_lfd.models.heads.FCNHead"
    hidden: list[int] = field(default_factory=lambda: [256, 256])


@dataclass
class ConvFCNHeadConfig(HeadConfig):
    """The paper's head (``ConvFCNHead``): conv layers down to the bottleneck, then an FCN."""

    _target_: str = "tactile_lfd.models.heads.ConvFCNHead"
    conv_channels: list[int] = field(default_factory=lambda: [32, 16, 1])
    bottleneck_size: int = 8
    hidden: list[int] = field(default_factory=lambda: [64])


@dataclass
class TactileStreamConfig:
    """What the policy sees of touch: ``LiveTactile`` or ``FrozenTactile`` (first frame)."""

    _target_: str = "tactile_lfd.models.tactile_stream.LiveTactile"


@dataclass
class PolicyConfig:
    """The BC head, its loss and how it is trained (``train_bc``).

    Attributes:
        name: The option (``conv_fcn``, ``fcn``).
        head: The head network.
        tactile: What the policy sees of touch (``FrozenTactile``: the first frame).
        target: What the head predicts: ``absolute`` (the commanded poses, the paper's) or
            ``delta`` (their displacement from the measured poses; the policy adds it back);
            see :mod:`tactile_lfd.models.bc_net`.
        step_fraction: With ``target=delta``: the part of the predicted displacement
            executed per control step.
        state_noise: Stds ``[position (m), rotation vector (rad)]`` of the perturbation of
            the measured poses in training batches (see
            :class:`tactile_lfd.models.modules.BCModule`).
        chunk: Action chunking (beyond the paper, after ACT): the head predicts the next
            ``chunk`` frames' commands at once (40 frames: 0.67 s); 1 is the paper's head
            (only the next).
        ssim_feature: How the network reads the SSIM: as it is (``ssim``, the paper's) or
            as ``log_dissimilarity`` (beyond the paper; see :class:`SsimFeature`).
        ensemble_decay: The policy executes the mean of every live chunk's prediction for
            the current frame, weighted ``exp(decay * age in steps)`` (see
            :class:`tactile_lfd.models.policy.Policy`).
        replan_every: Steps between the chunks the policy predicts, in ``[1, chunk]``: 1
            (the default) predicts one every step and ensembles them; R > 1 (beyond the
            paper) executes the live chunks open loop for R steps (see
            :class:`tactile_lfd.models.chunk_ensemble.ChunkEnsemble`).
        monitor: The validation metric of the best checkpoint (:data:`MONITORS`):
            ``val/loss_next`` (the next command's loss) or ``val/loss`` (the chunk's).
        optimizer: The optimizer.
        lr_schedule: Its learning rate's schedule: ``constant`` or ``cosine`` (annealed to
            0 over ``max_epochs``; see :class:`LrSchedule`).
        lambda_rel: Weight of the relative-position term of the loss (see
            :func:`tactile_lfd.models.losses.bc_loss`).
        kinds: The episodes it trains on.
        split: The split by episode (recorded data; simulated data holds demos out).
        batch_size: Training batch size.
        max_epochs: Training epochs.
        encode_batch_size: Batch size of encoding the episodes into latents.
    """

    name: str = MISSING
    head: HeadConfig = field(default_factory=HeadConfig)
    tactile: TactileStreamConfig = field(default_factory=TactileStreamConfig)
    target: Target = Target.absolute
    step_fraction: float = 1.0
    state_noise: list[float] = field(default_factory=lambda: [0.0, 0.0])
    chunk: int = 40
    ssim_feature: SsimFeature = SsimFeature.ssim
    ensemble_decay: float = 0.05
    replan_every: int = 1
    monitor: str = "val/loss_next"
    optimizer: OptimizerConfig = field(default_factory=OptimizerConfig)
    lr_schedule: LrSchedule = LrSchedule.constant
    lambda_rel: float = 1.0
    kinds: list[EpisodeKind] = field(default_factory=lambda: [EpisodeKind.demo])
    split: SplitConfig = field(default_factory=lambda: SplitConfig(test_fraction=0.2))
    batch_size: int = 64
    max_epochs: int = 200
    encode_batch_size: int = 256


@dataclass
class TrainerConfig:
    """``pytorch_lightning.Trainer`` arguments; ``max_epochs`` comes from the stage's group.

    ``callbacks`` are built from config; the stage adds its checkpoint callbacks.
    """

    _target_: str = "pytorch_lightning.Trainer"
    accelerator: str = "cpu"
    devices: Any = 1
    strategy: str = "auto"
    num_nodes: int = 1
    precision: str = "32-true"
    sync_batchnorm: bool = False
    deterministic: bool = False
    benchmark: bool | None = None
    gradient_clip_val: float | None = None
    accumulate_grad_batches: int = 1
    log_every_n_steps: int = 10
    check_val_every_n_epoch: int = 1
    num_sanity_val_steps: int = 2
    limit_train_batches: Any = None
    limit_val_batches: Any = None
    limit_test_batches: Any = None
    fast_dev_run: Any = False
    enable_progress_bar: bool = True
    enable_model_summary: bool = True
    callbacks: list[Any] = field(default_factory=list)


@dataclass
class CSVLoggerConfig:
    """``CSVLogger``; ``save_dir`` is the stage's folder in the run directory."""

    _target_: str = "pytorch_lightning.loggers.CSVLogger"
    name: str = "csv"
    version: Any = None


@dataclass
class TensorBoardLoggerConfig:
    """``TensorBoardLogger`` (needs the ``tensorboard`` package)."""

    _target_: str = "pytorch_lightning.loggers.TensorBoardLogger"
    name: str = "tensorboard"
    version: Any = None
    default_hp_metric: bool = False


@dataclass
class WandbLoggerConfig:
    """``WandbLogger``; ``mode`` follows ``WANDB_MODE`` and is ``offline`` when it is unset.

    ``group`` and ``tags`` left ``null`` become the job's experiment and its overrides
    (:func:`tactile_lfd.study.jobs.fill_tracking`).
    """

    _target_: str = "pytorch_lightning.loggers.WandbLogger"
    project: str = "tactile_lfd"
    entity: str | None = None
    group: str | None = None
    tags: list[str] | None = None
    mode: str = "${oc.env:WANDB_MODE,offline}"
    log_model: bool = False


@dataclass
class LoggerConfig:
    """The loggers a stage writes to: every non-null entry.

    ``conf/logger/<name>.yaml`` each set one entry, so ``logger=[csv,wandb]`` or
    ``logger=many`` select several and ``~logger`` none. They name no schema in their
    defaults (it would reset the entries set before them); ``Config.logger`` types them.
    """

    csv: CSVLoggerConfig | None = None
    tensorboard: TensorBoardLoggerConfig | None = None
    wandb: WandbLoggerConfig | None = None


@dataclass
class TrainConfig:
    """Options shared by the training stages.

    ``resume``: ``false``; ``true`` (each stage continues from ``<run_dir>/<stage>/
    checkpoints/last.ckpt`` when it exists); a run directory (the same, inside it); or a
    ``.ckpt`` file (continues the stage that wrote it).

    ``num_workers``: DataLoader worker processes (kept alive across epochs when above 0);
    ``pin_memory``: page-locked batches, copied to the GPU asynchronously; ``null`` pins
    them when the trainer trains on a GPU (:func:`tactile_lfd.models.datamodules.pinned`).
    """

    resume: Any = False
    latent_cache_dir: str = "${oc.select:data.cache_dir,outputs/cache}/latents"
    num_workers: int = 0
    pin_memory: bool | None = None


def register_model_configs(cs: ConfigStore) -> None:
    """Store the schemas of the model and training groups in ``cs``."""
    cs.store(group="encoder", name="encoder_schema", node=EncoderConfig)
    cs.store(group="fusion", name="fusion_schema", node=FusionConfig)
    cs.store(group="policy", name="policy_schema", node=PolicyConfig)
    cs.store(group="policy/head", name="fcn_head_schema", node=HeadConfig)
    cs.store(group="policy/head", name="conv_fcn_head_schema", node=ConvFCNHeadConfig)
    cs.store(group="trainer", name="trainer_schema", node=TrainerConfig)
