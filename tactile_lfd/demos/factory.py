"""Building a demonstrator from its config node."""

from __future__ import annotations

from typing import Any

from hydra.utils import instantiate
from omegaconf import DictConfig

from tactile_lfd.demos.base import Demonstrator
from tactile_lfd.demos.schema import ScriptedConfig
from tactile_lfd.sim.schema import ArmConfig
from tactile_lfd.structured import to_dataclass
from tactile_lfd.tactile.schema import TactipConfig


def control_dt(cfg: DictConfig) -> float:
    """The control period of the composed config's task, seconds."""
    return float(cfg.task.n_sub_steps) / float(cfg.task.physics_rate_hz)


def build_demonstrator(node: Any, cfg: DictConfig, **overrides: Any) -> Demonstrator:
    """Instantiate a ``demonstrator`` config node for the composed config's sensors and rate.

    Args:
        node: A ``demonstrator`` option (``cfg.demonstrator``, ``cfg.collect.explorer``).
        cfg: The composed config (``tactile`` and ``task`` are used; the scripted expert is
            also told ``robot.arm`` when the tips ride on arms).
        **overrides: Extra constructor arguments, e.g. ``episode=`` for a replay.
    """
    tactile = to_dataclass(cfg.tactile, TactipConfig)
    if node.get("_target_") == ScriptedConfig._target_ and cfg.robot.get("arm") is not None:
        overrides.setdefault("arm", to_dataclass(cfg.robot.arm, ArmConfig))
    return instantiate(node, tactile=tactile, control_dt=control_dt(cfg), **overrides)
