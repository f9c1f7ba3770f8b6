"""An open-loop roll-and-lift: the reference grasp that shows the task is feasible.

A tip resting on the desk touches a thin cylinder above its equator, so squeezing and lifting
straight up pushes the cylinder down onto the desk. The paper's demonstrators instead roll
the two tips in opposite senses about the cylinder's axis while closing a little: the skins'
upward motion at the contacts rolls the cylinder up between them, and then a lift holds it.

The plan is a list of keyframes (poses in the action layout, linear in between), computed
from the object's initial pose and the tip radius (privileged information: this is a
feasibility check and a test fixture, not a policy):

1. approach: above the desk, ``clearance`` beside where the tips would touch the object;
2. lower: the tips press the desk by ``press``;
3. squeeze: close until the skins are ``squeeze`` into the object;
4. roll: turn each tip by ``roll`` about the object's axis (contacts moving up), closing by
   ``close`` more;
5. lift: rise by ``lift`` while opening to a ``hold_squeeze`` pinch at the cylinder's
   equator (where its centre will be);
6. hold: stay.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import dm_env
import numpy as np

from tactile_lfd.sim.environment import PinchGraspEnvironment
from tactile_lfd.sim.physics import POSE_DIM, Physics, poses_to_vector
from tactile_lfd.sim.rotations import quat_multiply, rotvec_to_quat


@dataclass(frozen=True)
class RollAndLift:
    """Parameters of the open-loop roll-and-lift (metres, radians, seconds).

    The phase durations are, in order: approach, lower, squeeze, roll, lift, hold.
    """

    clearance: float = 0.012
    press: float = 0.001
    squeeze: float = 0.0025
    roll: float = 0.8
    close: float = 0.0005
    lift: float = 0.06
    hold_squeeze: float = 0.0025
    durations: tuple[float, ...] = (0.5, 0.5, 0.6, 1.0, 1.0, 3.0)


@dataclass(frozen=True)
class Keyframes:
    """A piecewise-linear command trajectory.

    Attributes:
        times: ``(K,)`` increasing times, seconds from the start of the episode.
        poses: ``(K, 12)`` commands in the action layout.
    """

    times: np.ndarray
    poses: np.ndarray

    def __call__(self, time: float) -> np.ndarray:
        """The command at ``time``, ``(12,)`` (held constant after the last keyframe)."""
        return np.array([np.interp(time, self.times, column) for column in self.poses.T])

    @property
    def duration(self) -> float:
        """Time of the last keyframe."""
        return float(self.times[-1])


def roll_and_lift(
    physics: Physics, tip_radius: float, home_pose: np.ndarray, params: RollAndLift = RollAndLift()
) -> Keyframes:
    """The roll-and-lift plan for the object where it lies now.

    Args:
        physics: The scene, at the start of an episode.
        tip_radius: Radius of the TacTip dome.
        home_pose: ``(12,)`` the end-effectors' initial poses.
        params: The plan's parameters.

    Returns:
        The keyframes, starting at ``home_pose`` at time 0.
    """
    pose = physics.object_pose()
    centre, radius = pose[:3], physics.object_radius()
    axis = _rotate(pose[3:], np.array([0.0, 1.0, 0.0]))
    # x-offsets of the tip centres at first touch; a yawed cylinder turns square to the
    # squeezing tips, so its yaw is ignored here
    touch_low = 2.0 * np.sqrt(tip_radius * radius)  # tip resting on the desk
    touch_level = tip_radius + radius  # tip centre level with the object's axis
    home = np.asarray(home_pose, dtype=float).reshape(2, POSE_DIM)
    home_quats = rotvec_to_quat(home[:, 3:])
    rest = tip_radius - params.press

    def frame(dx: float, z: float, roll: float) -> np.ndarray:
        positions = np.array([[centre[0] - dx, centre[1], z], [centre[0] + dx, centre[1], z]])
        # left turns by -roll, right by +roll about the axis: both contacts move up
        turns = rotvec_to_quat(np.outer([-roll, roll], axis))
        return poses_to_vector(np.concatenate([positions, quat_multiply(turns, home_quats)], 1))

    frames = [
        poses_to_vector(np.concatenate([home[:, :3], home_quats], axis=1)),
        frame(touch_low + params.clearance, home[0, 2], 0.0),
        frame(touch_low + params.clearance, rest, 0.0),
        frame(touch_low - params.squeeze, rest, 0.0),
        frame(touch_low - params.squeeze - params.close, rest, params.roll),
        frame(touch_level - params.hold_squeeze, rest + params.lift, params.roll),
        frame(touch_level - params.hold_squeeze, rest + params.lift, params.roll),
    ]
    times = np.concatenate([[0.0], np.cumsum(params.durations)])
    return Keyframes(times=times, poses=np.stack(frames))


def _rotate(quat: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``vector`` rotated by ``quat`` (wxyz)."""
    q_vector = np.concatenate([[0.0], vector])
    conjugate = quat * np.array([1.0, -1.0, -1.0, -1.0])
    return quat_multiply(quat_multiply(quat, q_vector), conjugate)[1:]


def run(
    env: PinchGraspEnvironment,
    params: RollAndLift = RollAndLift(),
    on_step: Callable[[dm_env.TimeStep], None] | None = None,
) -> dm_env.TimeStep:
    """Play the roll-and-lift in ``env`` from a fresh episode until it ends.

    Args:
        env: A pinch-grasp environment (reset here).
        params: The plan's parameters.
        on_step: Called with every time step, the first included.

    Returns:
        The last time step; ``env.task.outcome`` tells how the episode ended.
    """
    time_step = env.reset()
    tip_radius = env.task.sensors["left"].cfg.radius
    plan = roll_and_lift(env.physics, tip_radius, env.task.home_pose, params)
    dt = env.control_timestep()
    while True:
        if on_step is not None:
            on_step(time_step)
        if time_step.last():
            return time_step
        time_step = env.step(plan(env.physics.data.time + dt))
