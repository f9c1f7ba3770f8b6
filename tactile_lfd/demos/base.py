"""What every demonstrator is, and how one drives an environment through an episode."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from typing import Protocol

import dm_env
import numpy as np

from tactile_lfd.sim.environment import PinchGraspEnvironment
from tactile_lfd.sim.pinch_grasp import MODALITIES

PRIVILEGED: tuple[str, ...] = MODALITIES["privileged"]
"""Observation keys a policy never sees (object pose, taxel depths)."""

Observation = Mapping[str, np.ndarray]

WALL_TIME_LIMIT = "wall_time_limit"
"""The outcome of an episode that ran past its wall-clock limit (:class:`WallTimeLimitError`)."""


class WallTimeLimitError(RuntimeError):
    """An episode ran past its wall-clock limit (checked between control steps).

    Attributes:
        steps: Control steps it took.
    """

    def __init__(self, seconds: float, limit: float, steps: int) -> None:
        self.steps = steps
        super().__init__(f"the episode ran {seconds:.3g} s of wall-clock time, past its "
                         f"limit of {limit:g} s, after {steps} control steps")


class Demonstrator(Protocol):
    """A source of actions for the pinch-grasp environment.

    ``reset`` gets the episode's first observation (privileged keys included: a human sees
    the scene before starting); every later call gets one control step's observation and
    returns the next ``(12,)`` absolute pose command ``[p_l, r_l, p_r, r_r]``.
    """

    name: str

    def reset(self, observation: Observation, seed: int) -> None:
        """Start an episode from its first observation, drawing variability from ``seed``."""

    def __call__(self, observation: Observation) -> np.ndarray:
        """The next action, ``(12,)``, for the latest observation."""


def without_privileged(observation: Observation) -> dict[str, np.ndarray]:
    """The observation with the :data:`PRIVILEGED` keys removed."""
    return {key: value for key, value in observation.items() if key not in PRIVILEGED}


def rollout(
    env: PinchGraspEnvironment,
    demonstrator: Demonstrator,
    seed: int,
    on_step: Callable[[dm_env.TimeStep, np.ndarray | None], None] | None = None,
    blind: bool = True,
    wall_time_limit: float | None = None,
) -> dm_env.TimeStep:
    """Run one episode of ``env`` (reset here) with ``demonstrator``.

    Args:
        env: The environment.
        demonstrator: Its source of actions.
        seed: The demonstrator's variability seed.
        on_step: Called with each time step and the action that produced it (``None`` for
            the first).
        blind: Hide the privileged keys from the demonstrator after the first observation.
        wall_time_limit: Wall-clock seconds the episode may run, from the reset, checked
            after every control step; ``None``: no limit.

    Returns:
        The last time step (``env.task.outcome`` tells how the episode ended).

    Raises:
        WallTimeLimitError: If the episode runs past ``wall_time_limit`` (the steps taken
            until then went through ``on_step``).
    """
    start = time.perf_counter()
    steps = 0
    time_step = env.reset()
    demonstrator.reset(time_step.observation, seed)
    if on_step is not None:
        on_step(time_step, None)
    while not time_step.last():
        observation = time_step.observation
        action = demonstrator(without_privileged(observation) if blind else observation)
        time_step = env.step(action)
        steps += 1
        if on_step is not None:
            on_step(time_step, action)
        seconds = time.perf_counter() - start
        if wall_time_limit is not None and seconds > wall_time_limit and not time_step.last():
            raise WallTimeLimitError(seconds, wall_time_limit, steps)
    return time_step
