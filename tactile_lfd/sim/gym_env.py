"""The pinch-grasp tasks as Gymnasium environments.

Importing this module registers one id per task of :data:`~tactile_lfd.sim.registry.ALL_TASKS`
(:data:`GYM_IDS`)::

    import gymnasium
    import tactile_lfd.sim.gym_env  # registers the ids
    env = gymnasium.make("tactile_lfd/PinchGrasp-v0", render_tactile=False)
    observation, info = env.reset(seed=0)

(or ``gymnasium.make("tactile_lfd.sim.gym_env:tactile_lfd/PinchGrasp-v0")``, which imports
it). :class:`PinchGraspGymEnv` wraps the dm_control environment of
:func:`~tactile_lfd.sim.registry.load`: the same physics, task, observations and actions.

- Observations: a ``Dict`` space with the keys, shapes and dtypes of the dm_control
  observation spec (``proprio`` ``(12,)`` float64, ``proprio_stream`` and
  ``command_stream`` ``(16, 12)`` float64, ``tactile_left``/``tactile_right`` ``(H, W, 3)``
  uint8 when ``render_tactile``); the privileged keys (``object_pose`` ``(7,)``,
  ``taxel_depth_left``/``right`` ``(330,)``) only with ``privileged=True``.
- Actions: a ``Box`` ``(12,)`` float64 of the action spec's bounds (target poses
  ``[p_left, r_left, p_right, r_right]``, metres and rotation vectors).
- ``reset(seed=s)`` reseeds the task: the same seed gives the same episode.
- ``step``: the task's reward; ``terminated`` when the task decided an outcome (success,
  dropped, out of workspace, diverged physics), ``truncated`` when the time limit ended it;
  ``info["outcome"]`` is the outcome's value (``"success"``, ``"timeout"``, ...) once the
  episode is over, else ``None``.
- ``render_mode="rgb_array"``: ``render()`` is the scene camera's image (needs OpenGL,
  ``MUJOCO_GL=egl``).
"""

from __future__ import annotations

from typing import Any

import dm_env
import gymnasium
import numpy as np
from dm_env import specs
from gymnasium import spaces

from tactile_lfd.sim.environment import PinchGraspEnvironment
from tactile_lfd.sim.pinch_grasp import MODALITIES
from tactile_lfd.sim.registry import ALL_TASKS, load
from tactile_lfd.sim.video import render_scene

GYM_IDS: dict[str, str] = {
    task: "tactile_lfd/" + "".join(part.capitalize() for part in task.split("_")) + "-v0"
    for task in ALL_TASKS
}
"""The Gymnasium id of each task: ``tactile_lfd/PinchGrasp-v0``,
``tactile_lfd/PinchGraspDisturbance-v0``, ``tactile_lfd/PinchGraspRegrasp-v0``."""


def _space(spec: specs.Array) -> spaces.Box:
    """The ``Box`` of a dm_env array spec (bounded, uint8 in [0, 255], else unbounded)."""
    if isinstance(spec, specs.BoundedArray):
        low, high = spec.minimum, spec.maximum
    elif np.issubdtype(spec.dtype, np.integer):
        info = np.iinfo(spec.dtype)
        low, high = info.min, info.max
    else:
        low, high = -np.inf, np.inf
    return spaces.Box(low, high, spec.shape, spec.dtype)


class PinchGraspGymEnv(gymnasium.Env[dict[str, np.ndarray], np.ndarray]):
    """A pinch-grasp task behind Gymnasium's API (module docstring).

    Args:
        task: One of :data:`~tactile_lfd.sim.registry.ALL_TASKS`.
        privileged: Include the privileged observations (analysis only).
        render_mode: ``None`` or ``"rgb_array"`` (the scene camera).
        render_size: ``(width, height)`` of :meth:`render`'s images.
        **task_kwargs: Overrides of the task's settings, as for
            :func:`~tactile_lfd.sim.registry.load` (``object="marker"``,
            ``render_tactile=False``, ``tactile={"width": 64, "height": 64}``, ...).

    Raises:
        ValueError: On an unknown task or render mode.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 60}

    def __init__(
        self,
        task: str = "pinch_grasp",
        privileged: bool = False,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (640, 480),
        **task_kwargs: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r}: expected None or 'rgb_array'")
        self.env: PinchGraspEnvironment = load(task, **task_kwargs)
        self.render_mode, self.render_size = render_mode, tuple(render_size)
        hidden = () if privileged else MODALITIES["privileged"]
        self.observation_space = spaces.Dict(
            {key: _space(spec) for key, spec in self.env.observation_spec().items()
             if key not in hidden}
        )
        self.action_space = _space(self.env.action_spec())
        self.metadata = {**self.metadata, "render_fps": round(1.0 / self.env.control_timestep())}

    def _observation(self, timestep: dm_env.TimeStep) -> dict[str, np.ndarray]:
        return {key: np.asarray(timestep.observation[key], dtype=space.dtype)
                for key, space in self.observation_space.spaces.items()}

    def _info(self) -> dict[str, Any]:
        outcome = self.env.task.outcome
        return {"outcome": None if outcome is None else outcome.value}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
        """Start an episode; with ``seed``, the episode that seed draws.

        Returns:
            The first observation and ``info`` (``outcome`` ``None``).
        """
        super().reset(seed=seed)
        if seed is not None:
            self.env.task.reseed(seed)
        return self._observation(self.env.reset()), self._info()

    def step(
        self, action: np.ndarray
    ) -> tuple[dict[str, np.ndarray], float, bool, bool, dict[str, Any]]:
        """One control step (one tactile frame, 1/60 s) towards the target poses ``action``.

        Returns:
            ``observation``, ``reward``, ``terminated`` (the task ended it), ``truncated``
            (the time limit ended it), ``info`` (``outcome``).
        """
        timestep = self.env.step(action)
        truncated = timestep.last() and self.env.truncated
        terminated = timestep.last() and not truncated
        return (self._observation(timestep), float(timestep.reward), terminated, truncated,
                self._info())

    def render(self) -> np.ndarray | None:
        """The scene camera's ``(H, W, 3)`` uint8 image with ``render_mode="rgb_array"``."""
        if self.render_mode is None:
            return None
        width, height = self.render_size
        return render_scene(self.env.physics, width, height)


def register_envs() -> None:
    """Register :data:`GYM_IDS` with Gymnasium (done on import; registering again is a no-op)."""
    for task, env_id in GYM_IDS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(env_id, entry_point=PinchGraspGymEnv, kwargs={"task": task})


register_envs()
