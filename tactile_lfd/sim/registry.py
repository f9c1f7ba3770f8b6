"""The task registry: named, tagged factories of pinch-grasp environments.

Every factory takes ``random`` (a seed or ``RandomState``) and keyword overrides: any field
of :class:`~tactile_lfd.sim.schema.TaskConfig` but ``name`` and ``kwargs`` (``object`` may be
a catalogue name, a ``task.object`` node, a mapping or an
:class:`~tactile_lfd.sim.objects.ObjectSpec`), plus ``tactile`` (a ``TactipConfig`` or node)
and ``robot`` (a ``RobotConfig`` or node). An override of ``None`` keeps the task's default.

The tasks are the paper's validation trials (IV-C): ``pinch_grasp`` (the vial from a
randomised initial pose; with ``object=...`` the unseen objects), ``pinch_grasp_disturbance``
(random pushes on the grasped object from the four directions) and ``pinch_grasp_regrasp``
(a knock-off rod pushes the object down out of the grasp; success needs a new hold).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from dm_control.utils import containers
from omegaconf import DictConfig, OmegaConf

from tactile_lfd.sim import uncertainty
from tactile_lfd.sim.environment import PinchGraspEnvironment
from tactile_lfd.sim.objects import resolve_object
from tactile_lfd.sim.panda import build_arms
from tactile_lfd.sim.physics import Physics
from tactile_lfd.sim.pinch_grasp import PinchGrasp
from tactile_lfd.sim.scene import SceneSpec, scene_xml
from tactile_lfd.sim.schema import (
    InitialPoseConfig,
    KnockOffConfig,
    RandomPushConfig,
    RobotConfig,
    TaskConfig,
)
from tactile_lfd.structured import to_dataclass
from tactile_lfd.tactile.schema import TactipConfig

SUITE = containers.TaggedTasks()
ROBOTS = ("floating", "panda")
SETTINGS = tuple(f.name for f in dataclasses.fields(TaskConfig) if f.name not in ("name", "kwargs"))
"""The task settings a factory accepts as keyword overrides (besides tactile and robot)."""


def _settings(name: str, overrides: Mapping[str, Any], defaults: Mapping[str, Any]) -> TaskConfig:
    unknown = set(overrides) - set(SETTINGS)
    if unknown:
        raise TypeError(
            f"task {name!r} got unknown arguments {sorted(unknown)}; valid: "
            f"{sorted([*SETTINGS, 'tactile', 'robot'])}"
        )
    given = {key: value for key, value in overrides.items() if value is not None}
    settings = dataclasses.replace(TaskConfig(name=name), **{**defaults, **given})
    return dataclasses.replace(
        settings,
        initial_pose=to_dataclass(settings.initial_pose, InitialPoseConfig),
        knock_off=to_dataclass(settings.knock_off, KnockOffConfig),
        uncertainty=uncertainty.as_config(settings.uncertainty),
    )


def build(
    name: str,
    random: int | np.random.RandomState | None,
    overrides: dict[str, Any],
    **defaults: Any,
) -> PinchGraspEnvironment:
    """Build a pinch-grasp environment.

    Args:
        name: The task's name.
        random: Seed or random state of the task.
        overrides: The caller's keyword arguments (module docstring).
        **defaults: The task's own settings, below the caller's.

    Returns:
        The environment.

    Raises:
        TypeError: On an unknown argument (the message lists the valid ones).
        ValueError: On an unknown object or robot (the message lists the valid ones), or
            arm gains that are negative or unstable at the physics rate (``robot=panda``).
    """
    overrides = dict(overrides)
    tactile = to_dataclass(overrides.pop("tactile", None), TactipConfig)
    robot = to_dataclass(overrides.pop("robot", None), RobotConfig)
    if robot.name not in ROBOTS:
        raise ValueError(f"robot={robot.name!r} is not a robot; known robots: {list(ROBOTS)}")
    settings = _settings(name, overrides, defaults)
    obj = resolve_object(settings.object)
    scene = SceneSpec(
        obj=obj,
        tactile=tactile,
        robot=robot,
        timestep=1.0 / settings.physics_rate_hz,
        table_friction=settings.table_friction,
        impratio=settings.impratio,
    )
    if robot.name == "panda":
        physics = build_arms(scene_xml(scene), robot)
    else:
        physics = Physics.from_xml_string(scene_xml(scene))
    task = PinchGrasp(obj, tactile, settings, np.asarray(robot.home_pose), random=random)
    return PinchGraspEnvironment(physics, task, settings.time_limit, settings.n_sub_steps)


@SUITE.add("grasp", "initial_pose", "unseen_objects")
def pinch_grasp(random: int | np.random.RandomState | None = None, **overrides: Any):
    """Grasp and lift the object (the vial by default) from a randomised initial pose."""
    return build("pinch_grasp", random, overrides)


@SUITE.add("disturbance")
def pinch_grasp_disturbance(random: int | np.random.RandomState | None = None, **overrides: Any):
    """As ``pinch_grasp``, with two random pushes (left/right/up/down) after the grasp."""
    return build(
        "pinch_grasp_disturbance", random, overrides, random_pushes=RandomPushConfig(count=2)
    )


@SUITE.add("regrasp")
def pinch_grasp_regrasp(random: int | np.random.RandomState | None = None, **overrides: Any):
    """As ``pinch_grasp``; a knock-off 1 s after the grasp pushes the object out of the pinch."""
    return build(
        "pinch_grasp_regrasp", random, overrides, knock_off=KnockOffConfig(enabled=True),
        time_limit=20.0,
    )


ALL_TASKS: tuple[str, ...] = tuple(SUITE)
"""Every registered task name."""


def load(name: str, seed: int | None = None, **task_kwargs: Any) -> PinchGraspEnvironment:
    """The environment of a registered task.

    Args:
        name: One of :data:`ALL_TASKS`.
        seed: Seed of the task's random state (initial poses, random pushes).
        **task_kwargs: Overrides of the task's settings (module docstring).

    Raises:
        ValueError: If ``name`` is not registered (the message lists the tasks).
    """
    factory: Callable[..., PinchGraspEnvironment] | None = SUITE.get(name)
    if factory is None:
        raise ValueError(f"task {name!r} is not a task; known tasks: {list(ALL_TASKS)}")
    return factory(random=seed, **task_kwargs)


def make_env(cfg: DictConfig, **overrides: Any) -> PinchGraspEnvironment:
    """The environment a composed config describes (``cfg.task``, ``tactile``, ``robot``, ``seed``).

    Args:
        cfg: The composed Hydra config.
        **overrides: Last-minute overrides of task settings (e.g. ``render_tactile=False``).
    """
    task = cfg.task
    settings = {key: task[key] for key in SETTINGS}
    kwargs = {**settings, **OmegaConf.to_container(task.kwargs), **overrides}
    return load(task.name, seed=cfg.seed, tactile=cfg.tactile, robot=cfg.robot, **kwargs)
