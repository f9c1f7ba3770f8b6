"""The bimanual pinch grasp: two TacTips lift a cylinder lying on the desk (paper, IV-A).

Scene (``pinch_grasp.xml``, filled by :mod:`tactile_lfd.sim.scene`): the table top is the
plane z = 0; the left end-effector starts at -x and the right at +x, each one TacTip body
whose frame is the sensor frame (+z through the dome apex, so +z points along +x for the
left tip and along -x for the right one); the object lies between them with its axis along y.

Control: the action is 12 absolute Cartesian target poses ``[p_left(3), r_left(3),
p_right(3), r_right(3)]`` (world frame, metres, rotation vectors). Within a control step of
``n_sub_steps`` physics steps (16 at 960 Hz: one tactile frame at 60 Hz) the target moves
linearly from the previous command to the new one, like a 1 kHz setpoint stream; mocap
targets pull the end-effectors through soft welds, so the measured poses lag and deviate
from the commands under contact.

Episode outcomes (:class:`Outcome`, on ``task.outcome`` once the episode ends): ``success``
when the object is *held* (its centre ``lift_height`` above its resting height, both tips
touching it) for ``hold_duration`` seconds after the last push; ``out_of_workspace`` when its
centre leaves the workspace box; ``dropped`` when it falls back on the table after a hold
(at once with ``terminate_on_drop``, else at the time limit); ``timeout`` when time runs out
otherwise; ``physics_diverged`` on NaN, MuJoCo instability warnings or absurd speeds;
with ``robot=panda``, ``joint_limit`` or ``singularity`` when an arm reaches a joint's
position or velocity limit or a singular posture (:mod:`tactile_lfd.sim.panda.controller`).

Reward, in [0, 1]: 1 while the object is held; otherwise ``0.25 c (1 + h)``, with ``c`` the
fraction of tips touching the object (0, 0.5 or 1) and ``h`` its lift as a fraction of
``lift_height`` clipped to [0, 1].
"""

from __future__ import annotations

import collections
import enum

import numpy as np
from dm_control.suite import base
from dm_env import specs

from tactile_lfd.sim.knock_off import Stroke, plan_stroke
from tactile_lfd.sim.objects import ObjectSpec
from tactile_lfd.sim.perturbations import Push, PushSchedule, RandomPushes, as_pushes
from tactile_lfd.sim.physics import POSE_DIM, Physics, SubstepTargets, poses_to_vector
from tactile_lfd.sim.rotations import rotvec_to_quat
from tactile_lfd.sim.scene import KNOCKER_HALF_LENGTH, KNOCKER_RADIUS, SIDES, prefix
from tactile_lfd.sim.schema import InitialPoseConfig, TaskConfig
from tactile_lfd.sim.uncertainty import Rig, RigSample
from tactile_lfd.tactile.binding import TaxelReader
from tactile_lfd.tactile.schema import TactipConfig
from tactile_lfd.tactile.sensor import TacTip
from tactile_lfd.tactile.state import TaxelState

ACTION_DIM = 2 * POSE_DIM

MODALITIES: dict[str, tuple[str, ...]] = {
    "proprioception": ("proprio", "proprio_stream", "command_stream"),
    "tactile": ("tactile_left", "tactile_right"),
    "privileged": ("object_pose", "taxel_depth_left", "taxel_depth_right"),
}
"""Observation keys by modality, in the order of the observation spec."""


def home_in_world(sample: RigSample, home_pose: np.ndarray) -> np.ndarray:
    """The home pose ``(12,)`` (commanded, believed frames) as executed in the world."""
    pose = np.asarray(home_pose, dtype=float).reshape(len(SIDES), POSE_DIM)
    positions, quats = sample.to_world(pose[:, :3], rotvec_to_quat(pose[:, 3:]))
    return poses_to_vector(np.concatenate([positions, quats], axis=-1))


class Outcome(str, enum.Enum):
    """Why an episode ended."""

    SUCCESS = "success"
    DROPPED = "dropped"
    OUT_OF_WORKSPACE = "out_of_workspace"
    TIMEOUT = "timeout"
    PHYSICS_DIVERGED = "physics_diverged"
    JOINT_LIMIT = "joint_limit"
    SINGULARITY = "singularity"


class PinchGrasp(base.Task):
    """Lift the object between the two tips and hold it.

    Args:
        obj: The object on the table.
        tactile: Config of both TacTips.
        settings: Task settings (``pushes`` and ``random_pushes`` already resolved).
        home_pose: ``(12,)`` initial end-effector poses, action layout.
        random: Seed or ``numpy.random.RandomState`` for the initial object pose and the
            random pushes.

    Attributes:
        outcome: Why the last episode ended (``None`` while it runs).
        schedule: This episode's pushes (:meth:`schedule_push` adds to it).
    """

    def __init__(
        self,
        obj: ObjectSpec,
        tactile: TactipConfig,
        settings: TaskConfig,
        home_pose: np.ndarray,
        random: int | np.random.RandomState | None = None,
    ) -> None:
        super().__init__(random=random)
        self.object = obj
        self.settings = settings
        self.home_pose = np.asarray(home_pose, dtype=float)
        self.sensors = {side: TacTip(tactile, prefix(side)) for side in SIDES}
        self._frame_shape = (tactile.height, tactile.width, 3)
        self._num_pins = self.sensors[SIDES[0]].layout.num_pins
        self._fixed_pushes = as_pushes(settings.pushes)
        self._random_pushes = RandomPushes.from_config(settings.random_pushes)
        n = settings.n_sub_steps
        self._fractions = np.arange(1, n + 1)[:, None] / n
        self.outcome: Outcome | None = None
        self.schedule = PushSchedule()
        self._reader: TaxelReader | None = None  # both sensors in one pass over the contacts
        self._reader_model: object = None
        self.last_taxels: dict[str, TaxelState] = {}
        """Both sensors' taxel states, by side, as the last observation read them."""
        self._rig = Rig(settings.uncertainty, obj)
        self.rig: RigSample | None = None
        self._reset_episode_state()

    def _reset_episode_state(self) -> None:
        n = self.settings.n_sub_steps
        self.outcome = None
        self._command = self.home_pose.copy()
        self._previous_command = self._command
        self._command_stream = np.tile(self.home_pose, (n, 1))
        self._proprio_stream = np.tile(self.home_pose, (n, 1))
        self._pose_stream = np.zeros((n, 2, 7))
        self._held_since: float | None = None
        self._was_held = False
        self.rig = None
        self._stroke: Stroke | None = None
        self._targets: SubstepTargets | None = None
        self._touch: tuple[float, np.ndarray] | None = None  # lift, contacts after a step

    # --- episode ------------------------------------------------------------------------

    def initialize_episode(self, physics: Physics) -> None:
        """Place the end-effectors at home and the object at a random pose near the middle."""
        self._reset_episode_state()
        self._timestep = physics.timestep()
        self._substep_offsets = self._timestep * np.arange(self.settings.n_sub_steps)
        init: InitialPoseConfig = self.settings.initial_pose
        x, y = self.random.uniform(-init.position_range, init.position_range, size=2)
        yaw = np.deg2rad(self.random.uniform(-init.yaw_range_deg, init.yaw_range_deg))
        physics.set_object_pose(
            np.array([x, y, self.object.radius]), rotvec_to_quat(np.array([0.0, 0.0, yaw]))
        )
        physics.place_end_effectors(self.home_pose)
        self.schedule = PushSchedule(self._fixed_pushes + self._random_pushes.sample(self.random))
        if self._rig.enabled:
            self._start_rig(physics, x, y, yaw)

    def _start_rig(self, physics: Physics, x: float, y: float, yaw: float) -> None:
        """Draw and apply the episode's uncertainties (:mod:`tactile_lfd.sim.uncertainty`)."""
        self.rig = self._rig.sample(self.random)
        self._rig.apply(physics, self.rig)
        physics.table = self.rig
        quat = rotvec_to_quat(np.array([0.0, 0.0, yaw]))
        physics.set_object_pose(*self._rig.place(self.rig, x, y, quat, physics.object_radius()))
        if self.rig.moves_arms:
            physics.place_end_effectors(home_in_world(self.rig, self.home_pose))

    def _measured_now(self, physics: Physics) -> np.ndarray:
        """The measured poses ``(12,)`` now.

        After the first step, the stream's last row: the same instant (the kinematics of the
        last substep, or of the restored state after a divergence), converted once.
        """
        if physics.data.time > 0:
            return self._proprio_stream[-1].copy()
        return self._measured(physics.ee_poses())

    def _measured(self, poses: np.ndarray) -> np.ndarray:
        """World poses ``(..., 2, 7)`` as the arms measure them, in the action's layout."""
        if self.rig is not None and self.rig.moves_arms:
            poses = self.rig.to_believed(poses)
        return poses_to_vector(poses)

    def schedule_push(
        self, direction: str, force: float, onset: float, duration: float, reference: str = "grasp"
    ) -> None:
        """Add a push to the running episode (see :class:`~tactile_lfd.sim.perturbations.Push`).

        Pushes of the ``pushes`` setting are re-scheduled every episode; these are not.
        """
        self.schedule.add(Push(direction, force, onset, duration, reference))

    def reseed(self, seed: int | None) -> None:
        """Draw the next episodes (initial pose, pushes, rig errors) from a new ``seed``."""
        self._random = np.random.RandomState(seed)

    # --- control ------------------------------------------------------------------------

    def action_spec(self, physics: Physics) -> specs.BoundedArray:
        """12 target-pose values; positions bounded by the workspace, rotation vectors by pi.

        The bounds describe sensible commands; they are not enforced (a command beyond them
        is executed, and one absurd enough ends the episode as ``physics_diverged``).
        """
        hx, hy, hz = self.settings.workspace_half_extent
        low = np.array([-hx, -hy, 0.0, -np.pi, -np.pi, -np.pi] * 2)
        high = np.array([hx, hy, hz, np.pi, np.pi, np.pi] * 2)
        return specs.BoundedArray((ACTION_DIM,), float, low, high, name="pose_command")

    def before_step(self, action: np.ndarray, physics: Physics) -> None:
        """Plan the substeps' targets: linear from the previous command to ``action``."""
        action = np.asarray(action, dtype=float)
        if action.shape != (ACTION_DIM,):
            raise ValueError(f"the action must have shape ({ACTION_DIM},), got {action.shape}")
        self._command_stream = self._command + self._fractions * (action - self._command)
        poses = self._command_stream.reshape(-1, 2, POSE_DIM)
        positions = poses[..., :3]
        quats = rotvec_to_quat(poses[..., 3:])
        if self.rig is not None and self.rig.moves_arms:
            positions, quats = self.rig.to_world(positions, quats)
        times = physics.data.time + self._substep_offsets
        self._targets = SubstepTargets(positions, quats, self.schedule.forces(times))
        self._plan_knock_off(physics, times, self._timestep)
        self._previous_command, self._command = self._command, action.copy()

    @property
    def targets(self) -> SubstepTargets | None:
        """The inputs of the last control step's substeps (``None`` before the first step)."""
        return self._targets

    def advance(self, physics: Physics) -> None:
        """Run the substeps planned by :meth:`before_step`, recording the measured poses."""
        physics.run_substeps(self._targets, self._pose_stream)

    def _plan_knock_off(self, physics: Physics, times: np.ndarray, timestep: float) -> None:
        """Start the knock-off once due, and plan the rod's path over this step's ``times``.

        The rod is driven from its stroke's start through the first step that reaches the
        stroke's end (which parks it), and left alone after that.
        """
        knock_off, grasp_time = self.settings.knock_off, self.schedule.grasp_time
        due = knock_off.enabled and grasp_time is not None
        if self._stroke is None and due and times[0] >= grasp_time + knock_off.onset:
            pose = physics.object_pose()
            self._stroke = plan_stroke(
                times[0],
                pose[:3],
                pose[3:],
                physics.object_lift(),
                physics.object_radius(),
                KNOCKER_RADIUS,
                KNOCKER_HALF_LENGTH,
                knock_off.speed,
                knock_off.clearance,
            )
        if self._stroke is not None and times[0] - timestep < self._stroke.end:
            self._targets.knocker = self._stroke.positions(times)
            self._targets.knocker_quat = self._stroke.quat

    def _pending(self, time: float) -> bool:
        """Whether a push or the knock-off is under way or still to come."""
        if self.settings.knock_off.enabled and (self._stroke is None or time < self._stroke.end):
            return True
        return self.schedule.pending(time)

    def after_step(self, physics: Physics) -> None:
        """Convert the substeps' poses, update the hold timer and decide the outcome."""
        self._proprio_stream = self._measured(self._pose_stream)
        self._evaluate(physics)

    def abort_step(self, physics: Physics) -> None:
        """End the episode as diverged, once the environment restored the last good state.

        The last command and the streams are reset to finite values, so the final
        observation is that of the restored state.
        """
        self.outcome = Outcome.PHYSICS_DIVERGED
        self._command = self._previous_command
        self._command_stream = np.tile(self._command, (self.settings.n_sub_steps, 1))
        self._proprio_stream = np.tile(
            self._measured(physics.ee_poses()), (self.settings.n_sub_steps, 1)
        )

    def divergence(self, physics: Physics) -> str | None:
        """Why the state is unphysical (non-finite, or faster than ``divergence_speed``)."""
        data = physics.data.ptr
        if not (np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()):
            return "non-finite state"
        speed = physics.max_speed()
        if speed > self.settings.divergence_speed:
            return f"a body moves at {speed:.3g} m/s"
        return None

    # --- evaluation ---------------------------------------------------------------------

    def is_held(self, physics: Physics) -> bool:
        """Lifted by ``lift_height`` and touched by both tips."""
        return self._held(physics.object_lift(), physics.object_contacts())

    def _held(self, lift: float, contacts: np.ndarray) -> bool:
        """Held, from the lift and :meth:`Physics.object_contacts`."""
        return lift >= self.settings.lift_height and bool(contacts[:2].all())  # counts >= 0

    def _out_of_workspace(self, physics: Physics) -> bool:
        x, y, z = physics.object_position().tolist()
        hx, hy, hz = self.settings.workspace_half_extent
        return abs(x) > hx or abs(y) > hy or not -0.02 < z < hz

    def _evaluate(self, physics: Physics) -> None:
        """Update the hold timer and decide the outcome, if the episode is over."""
        time = physics.data.time
        self._touch = physics.object_lift(), physics.object_contacts()
        held = self._held(*self._touch)
        self._was_held = self._was_held or held
        if held and self.schedule.grasp_time is None:
            self.schedule.grasp_time = time
        if held and not self._pending(time):
            self._held_since = time if self._held_since is None else self._held_since
        else:
            self._held_since = None
        fault = physics.arms.fault(physics.data.ptr) if physics.arms is not None else None
        if fault is not None:
            self.outcome = Outcome(fault)
        elif self._out_of_workspace(physics):
            self.outcome = Outcome.OUT_OF_WORKSPACE
        elif (
            self._held_since is not None
            and time - self._held_since >= self.settings.hold_duration - 1e-9
        ):
            self.outcome = Outcome.SUCCESS
        elif self.settings.terminate_on_drop and self._dropped(held):
            self.outcome = Outcome.DROPPED

    def _dropped(self, held: bool) -> bool:
        return self._was_held and not held and bool(self._touch[1][2] > 0)  # on the table

    def end_by_time_limit(self, physics: Physics) -> None:
        """Set the outcome of an episode cut by the time limit."""
        held = self.is_held(physics)
        self.outcome = Outcome.DROPPED if self._was_held and not held else Outcome.TIMEOUT

    def get_termination(self, physics: Physics) -> float | None:
        """1 on success, 0 on failure, ``None`` while the episode runs."""
        if self.outcome is None:
            return None
        return 1.0 if self.outcome == Outcome.SUCCESS else 0.0

    def get_reward(self, physics: Physics) -> float:
        """1 while held, else ``0.25 c (1 + h)`` (module docstring), after :meth:`after_step`.

        Of the lift and contacts that :meth:`after_step` evaluated (the physics has not moved
        since; before the first step, of the physics now).
        """
        lift, contacts = self._touch or (physics.object_lift(), physics.object_contacts())
        if self._held(lift, contacts):
            return 1.0
        touching = int(np.count_nonzero(contacts[:2])) / len(SIDES)
        lift = min(max(lift / self.settings.lift_height, 0.0), 1.0)  # np.clip's, on floats
        return float(0.25 * touching * (1.0 + lift))

    # --- observations -------------------------------------------------------------------

    def observation_spec(self, physics: Physics) -> collections.OrderedDict[str, specs.Array]:
        """Specs named ``modality/key``, ordered by :data:`MODALITIES`."""
        n = self.settings.n_sub_steps
        shapes: dict[str, tuple[tuple[int, ...], type]] = {
            "proprio": ((ACTION_DIM,), np.float64),
            "proprio_stream": ((n, ACTION_DIM), np.float64),
            "command_stream": ((n, ACTION_DIM), np.float64),
            "object_pose": ((7,), np.float64),
        }
        for side in SIDES:
            shapes[f"taxel_depth_{side}"] = ((self._num_pins,), np.float64)
            if self.settings.render_tactile:
                shapes[f"tactile_{side}"] = (self._frame_shape, np.uint8)
        return collections.OrderedDict(
            (key, specs.Array(shapes[key][0], shapes[key][1], name=f"{modality}/{key}"))
            for modality, keys in MODALITIES.items()
            for key in keys
            if key in shapes
        )

    def read_taxels(self, physics: Physics) -> dict[str, TaxelState]:
        """Both sensors' taxel states, by side."""
        model, data = physics.model.ptr, physics.data.ptr
        if self._reader is None or self._reader_model is not model:
            bindings = tuple(sensor.binding(model) for sensor in self.sensors.values())
            self._reader, self._reader_model = TaxelReader(bindings, model), model
        return dict(zip(self.sensors, self._reader.read(model, data), strict=True))

    def get_observation(self, physics: Physics) -> collections.OrderedDict[str, np.ndarray]:
        """Observations in the order of :meth:`observation_spec`."""
        taxels = self.last_taxels = self.read_taxels(physics)
        values = {
            "proprio": self._measured_now(physics),
            "proprio_stream": self._proprio_stream.copy(),
            "command_stream": self._command_stream.copy(),
            "object_pose": physics.object_pose(),
        }
        for side in SIDES:
            values[f"taxel_depth_{side}"] = taxels[side].depth
            if self.settings.render_tactile:
                values[f"tactile_{side}"] = self.sensors[side].render(taxels[side])
        return collections.OrderedDict(
            (key, values[key]) for keys in MODALITIES.values() for key in keys if key in values
        )
