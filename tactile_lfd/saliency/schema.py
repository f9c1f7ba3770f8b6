"""Typed schema of the ``saliency`` config node (values in ``conf/saliency/default.yaml``).

``attribution``, ``normalization``, ``format`` and ``protocol`` are enums, so a misspelt
value fails at compose time, naming the valid ones. Units: metres.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum

from hydra.core.config_store import ConfigStore

from tactile_lfd.evaluation.schema import ProtocolName


class AttributionMethod(str, Enum):
    """How an output is attributed to an input feature (:mod:`.attribution`)."""

    grad_x_input = "grad_x_input"
    gradient = "gradient"


class Normalization(str, Enum):
    """The paper's ``N(.)`` applied to the modality importances ``I`` and ``J``."""

    none = "none"
    size = "size"
    minmax = "minmax"


class ArrayFormat(str, Enum):
    """How the per-step arrays of an episode are written."""

    npz = "npz"
    json = "json"


@dataclass
class StageThresholds:
    """The automatic segmentation into the paper's four stages (:mod:`.grasp_stages`).

    Attributes:
        lift_start: Object lift (m above its first height) that starts roll-and-lift.
        settle_fraction: Stabilise starts when the lift first reaches this fraction of its
            maximum after the lift started (if that maximum reaches ``task.lift_height``).
    """

    lift_start: float = 0.002
    settle_fraction: float = 0.9


@dataclass
class SaliencyConfig:
    """The ``saliency`` stage: modality weights along closed-loop rollouts (paper IV-G).

    Attributes:
        episodes: Rollouts of the learned policy to analyse.
        protocol: The evaluation protocol they are drawn from.
        seed: Seed base; the episodes' seeds carry their own tag, so they never coincide
            with the ``evaluate`` stage's episodes, whatever ``eval.seed``.
        attribution: ``grad_x_input`` or ``gradient``, in normalised input units.
        normalization: ``N``: ``none`` (shares of the summed attribution), ``size`` (per
            feature of each group) or ``minmax`` (over the episode).
        format: ``npz`` or ``json`` for the per-step arrays.
        stages: The stage segmentation's thresholds.
        progress: Show a progress bar per rollout (its control steps); not part of the
            stage's cache key.
    """

    episodes: int = 2
    protocol: ProtocolName = ProtocolName.initial_pose
    seed: int = 0
    attribution: AttributionMethod = AttributionMethod.grad_x_input
    normalization: Normalization = Normalization.none
    format: ArrayFormat = ArrayFormat.npz
    stages: StageThresholds = field(default_factory=StageThresholds)
    progress: bool = True


def register_saliency_configs(cs: ConfigStore) -> None:
    """Store the ``saliency`` group's schema in ``cs``."""
    cs.store(group="saliency", name="saliency_schema", node=SaliencyConfig)
