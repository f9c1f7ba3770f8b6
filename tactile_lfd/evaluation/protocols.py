"""The paper's four validation trials (IV-C) as episode plans.

A protocol maps an episode index to the task it runs and that task's settings:

- ``initial_pose``: ``pinch_grasp`` with the demonstrations' object (``task.object``, the
  vial) from a random initial pose within ``eval.initial_pose`` (+-2 cm, +-20 deg);
- ``unseen_objects``: ``pinch_grasp`` with ``eval.objects[i % len]`` (the ten unseen
  objects); episodes are grouped by object;
- ``pushes``: ``pinch_grasp_disturbance`` pushed ``eval.pushes.count`` times from
  ``eval.pushes.directions[i % len]`` during the hold; grouped by direction;
- ``regrasp``: ``pinch_grasp_regrasp``: a knock-off rod pushes the held object down out of
  the pinch onto the desk (``task.knock_off``), success needs a new hold.

Every protocol shares the physical settings of ``cfg.task`` (rates, success criterion,
workspace, frictions; not its object, initial pose, pushes, knock-off or time limit) and the sensors
and robot of ``cfg.tactile`` and ``cfg.robot``; tactile frames are always rendered.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from omegaconf import DictConfig, OmegaConf

from tactile_lfd.evaluation.seeds import episode_seed
from tactile_lfd.sim.objects import OBJECTS
from tactile_lfd.sim.perturbations import DIRECTIONS
from tactile_lfd.sim.registry import SETTINGS

PROTOCOL_KEYS = ("object", "initial_pose", "pushes", "random_pushes", "knock_off", "time_limit")
"""Task settings a protocol decides; the others come from ``cfg.task``."""

Trial = tuple[str, dict[str, Any], str | None]
"""A protocol's episode: task name, its settings, its group (``None``: ungrouped)."""


@dataclass(frozen=True)
class EpisodeSpec:
    """One evaluation episode, everything a worker needs besides the config and the agent.

    Attributes:
        protocol: The protocol's name.
        index: The episode's index within its protocol.
        seed: Seed of the task and of the agent (:mod:`tactile_lfd.evaluation.seeds`).
        task: A task of :data:`tactile_lfd.sim.ALL_TASKS`.
        settings: Keyword settings of :func:`tactile_lfd.sim.load`.
        group: Object or push direction the episode is counted under, if any.
        video: Whether to record a video of it.
    """

    protocol: str
    index: int
    seed: int
    task: str
    settings: dict[str, Any] = field(default_factory=dict)
    group: str | None = None
    video: bool = False


def _object(cfg: DictConfig) -> dict[str, Any]:
    return OmegaConf.to_container(cfg.task.object, resolve=True)


def initial_pose(cfg: DictConfig, index: int) -> Trial:
    """The demonstrations' object from a random initial pose."""
    return "pinch_grasp", {"object": _object(cfg)}, None


def unseen_objects(cfg: DictConfig, index: int) -> Trial:
    """The ``index % len``-th object of ``eval.objects``."""
    name = str(cfg.eval.objects[index % len(cfg.eval.objects)])
    return "pinch_grasp", {"object": name}, name


def pushes(cfg: DictConfig, index: int) -> Trial:
    """Pushes from ``eval.pushes.directions[index % len]`` after the grasp."""
    trial = cfg.eval.pushes
    direction = str(trial.directions[index % len(trial.directions)])
    random_pushes = {
        "count": trial.count,
        "directions": [direction],
        "force": list(trial.force),
        "onset": list(trial.onset),
        "duration": trial.duration,
    }
    return (
        "pinch_grasp_disturbance",
        {"object": _object(cfg), "random_pushes": random_pushes},
        direction,
    )


def regrasp(cfg: DictConfig, index: int) -> Trial:
    """The knock-off rod of ``task.knock_off`` (turned on), then a new grasp."""
    knock_off = OmegaConf.to_container(cfg.task.knock_off, resolve=True)
    settings = {"object": _object(cfg), "knock_off": {**knock_off, "enabled": True}}
    return "pinch_grasp_regrasp", settings, None


PROTOCOLS: dict[str, Callable[[DictConfig, int], Trial]] = {
    fn.__name__: fn for fn in (initial_pose, unseen_objects, pushes, regrasp)
}
"""Every protocol by name, in the paper's order."""


def shared_settings(cfg: DictConfig) -> dict[str, Any]:
    """The task settings every protocol takes from ``cfg`` (module docstring)."""
    settings = {key: cfg.task[key] for key in SETTINGS if key not in PROTOCOL_KEYS}
    settings = OmegaConf.to_container(OmegaConf.create(settings), resolve=True)
    settings["render_tactile"] = True
    settings["initial_pose"] = OmegaConf.to_container(cfg.eval.initial_pose, resolve=True)
    if cfg.eval.time_limit is not None:
        settings["time_limit"] = float(cfg.eval.time_limit)
    return settings


def check(cfg: DictConfig) -> None:
    """Fail early, naming the key, on ``eval`` values every episode would fail on.

    Raises:
        ValueError: If ``eval.episodes`` is below 1, or ``eval.objects`` or
            ``eval.pushes.directions`` is empty or names an unknown object or direction.
    """
    if cfg.eval.episodes < 1:
        raise ValueError(f"eval.episodes must be at least 1, got {cfg.eval.episodes}")
    for key, known in (("objects", OBJECTS), ("pushes.directions", DIRECTIONS)):
        values = list(OmegaConf.select(cfg.eval, key))
        unknown = [v for v in values if v not in known]
        if unknown or not values:
            raise ValueError(f"eval.{key}={values}: {unknown or 'empty'}; known: {list(known)}")


def plan(cfg: DictConfig) -> list[EpisodeSpec]:
    """Every episode of the selected protocols, protocol by protocol, in index order.

    Raises:
        ValueError: If :func:`check` fails or a protocol is unknown.
    """
    check(cfg)
    shared = shared_settings(cfg)
    specs = []
    for protocol in (str(getattr(p, "value", p)) for p in cfg.eval.protocols):
        if protocol not in PROTOCOLS:
            raise ValueError(f"eval.protocols: {protocol!r} is not one of {list(PROTOCOLS)}")
        for index in range(cfg.eval.episodes):
            task, settings, group = PROTOCOLS[protocol](cfg, index)
            specs.append(
                EpisodeSpec(
                    protocol=protocol,
                    index=index,
                    seed=episode_seed(cfg.eval.seed, protocol, index),
                    task=task,
                    settings={**shared, **settings},
                    group=group,
                    video=index < cfg.eval.video.per_protocol,
                )
            )
    return specs
