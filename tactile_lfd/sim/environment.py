"""A ``dm_control`` environment that steps substep by substep and survives divergence.

:class:`dm_control.rl.control.Environment` steps the physics ``n_sub_steps`` at once; the
pinch-grasp task sets new inputs at every substep (interpolated targets, pushes, the rod) and
records the 1 kHz proprioception stream, and must end a diverging episode cleanly instead of
raising. This subclass does both: the task plans a control step's substeps as arrays
(:meth:`PinchGrasp.before_step`) and one tight loop runs them
(:meth:`~tactile_lfd.sim.physics.Physics.run_substeps`), with no Python hook per substep;
everything else (reset, specs, time limit) is the parent's.
"""

from __future__ import annotations

import dm_env
import mujoco
import numpy as np
from dm_control.rl import control

from tactile_lfd.sim.physics import Physics
from tactile_lfd.sim.pinch_grasp import PinchGrasp


class PinchGraspEnvironment(control.Environment):
    """The pinch-grasp environment.

    Args:
        physics: The scene's physics.
        task: The task.
        time_limit: Episode length, seconds.
        n_sub_steps: Physics steps per control step.

    Attributes:
        divergence: Why the last episode diverged (``None`` if it did not).
        truncated: Whether the time limit ended the last episode (not the task's outcome).
    """

    def __init__(
        self, physics: Physics, task: PinchGrasp, time_limit: float, n_sub_steps: int
    ) -> None:
        super().__init__(
            physics, task, time_limit=time_limit, n_sub_steps=n_sub_steps, legacy_step=False
        )
        self._raw = physics.model.ptr, physics.data.ptr  # MjModel, MjData: cheaper to reach
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._saved = np.empty(mujoco.mj_stateSize(physics.model.ptr, self._state_spec))
        self.divergence: str | None = None
        self.truncated = False

    @property
    def task(self) -> PinchGrasp:
        """The task (``task.outcome`` tells why an episode ended)."""
        return self._task

    @property
    def step_limit(self) -> int | float:
        """The control steps after which the time limit ends an episode (``inf``: none)."""
        return self._step_limit

    def reset(self) -> dm_env.TimeStep:
        """Start a new episode."""
        self.divergence = None
        self.truncated = False
        return super().reset()

    def _advance(self) -> None:
        """Run the substeps of one control step (the task's plan, :meth:`PinchGrasp.advance`)."""
        with self._physics.check_invalid_state():
            self._task.advance(self._physics)

    def step(self, action: np.ndarray) -> dm_env.TimeStep:
        """Advance one control step; a diverging step ends the episode, never raises.

        On divergence the state before the step is restored, ``task.outcome`` becomes
        ``physics_diverged`` and a last time step with reward 0 and discount 0 is returned.
        """
        if self._reset_next_step:
            return self.reset()
        model, data = self._raw
        mujoco.mj_getState(model, data, self._saved, self._state_spec)
        try:
            self._task.before_step(action, self._physics)
            self._advance()
            self.divergence = self._task.divergence(self._physics)
        except control.PhysicsError as error:
            self.divergence = str(error)
        if self.divergence is not None:
            mujoco.mj_setState(model, data, self._saved, self._state_spec)
            mujoco.mj_forward(model, data)
            self._task.abort_step(self._physics)
            self._reset_next_step = True
            return dm_env.TimeStep(
                dm_env.StepType.LAST, 0.0, 0.0, self._task.get_observation(self._physics)
            )
        self._task.after_step(self._physics)
        self._step_count += 1
        discount = self._task.get_termination(self._physics)
        if discount is None and self._step_count >= self._step_limit:
            self.truncated = True
            self._task.end_by_time_limit(self._physics)
            discount = 1.0
        reward = self._task.get_reward(self._physics)
        observation = self._task.get_observation(self._physics)
        if discount is None:
            return dm_env.TimeStep(dm_env.StepType.MID, reward, 1.0, observation)
        self._reset_next_step = True
        return dm_env.TimeStep(dm_env.StepType.LAST, reward, discount, observation)
