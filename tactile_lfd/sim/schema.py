"""Typed schemas of the ``task`` and ``robot`` config groups, and their defaults.

``conf/task`` and ``conf/robot`` hold only what makes each option that option; a push's
``direction`` and ``reference`` are enums, so a misspelt one fails at compose time.
Units: metres, kilograms, newtons, seconds, radians unless a name says ``_deg`` or ``_hz``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from hydra.core.config_store import ConfigStore

from tactile_lfd.sim.uncertainty_schema import UncertaintyConfig


class PushDirection(StrEnum):
    """Where a push on the object points (:data:`tactile_lfd.sim.perturbations.DIRECTIONS`)."""

    left = "left"
    right = "right"
    up = "up"
    down = "down"


class PushReference(StrEnum):
    """What a push's ``onset`` counts from: the first grasp, or the episode's start."""

    grasp = "grasp"
    start = "start"



@dataclass
class ObjectConfig:
    """The object on the table: a catalogue entry, optionally overridden field by field.

    ``name`` picks an entry of :data:`tactile_lfd.sim.objects.OBJECTS`; every other field is
    ``None`` (keep the catalogue's value) or a value that replaces it, so
    ``task.object.name=marker task.object.mass=0.02`` is a heavier marker and
    ``task.object.diameter=0.02`` a vial of another diameter; ``task.object.stiffness=200``
    (N/m) makes an object soft.
    """

    name: str = "vial"
    diameter: float | None = None
    length: float | None = None
    mass: float | None = None
    friction: float | None = None
    stiffness: float | None = None
    rgba: list[float] | None = None


@dataclass
class InitialPoseConfig:
    """Uniform randomisation of the object's initial pose about the nominal one.

    The object's centre is drawn within ``+-position_range`` in x and y around the midpoint
    of the two tips and its yaw within ``+-yaw_range_deg`` about its nominal axis (y).
    """

    position_range: float = 0.02
    yaw_range_deg: float = 20.0


@dataclass
class PushConfig:
    """An external force on the object's centre of mass.

    ``direction`` is ``left`` (-x), ``right`` (+x), ``up`` (+z) or ``down`` (-z); a short
    hard push down knocks the object out of the grasp (re-grasp trials). ``onset`` is in
    seconds after ``reference``: ``grasp`` (the first moment the object is held) or
    ``start`` (the start of the episode).
    """

    direction: PushDirection = PushDirection.left
    force: float = 0.3
    onset: float = 1.0
    duration: float = 0.15
    reference: PushReference = PushReference.grasp


@dataclass
class RandomPushConfig:
    """Pushes drawn anew every episode from the task's random state.

    ``count`` pushes, each from a uniformly drawn entry of ``directions``, with a force
    uniform in ``force`` (N, ``[low, high]``) and an onset uniform in ``onset`` (s after the
    grasp, ``[low, high]``).
    """

    count: int = 0
    directions: list[PushDirection] = field(default_factory=lambda: list(PushDirection))
    force: list[float] = field(default_factory=lambda: [0.2, 0.5])
    onset: list[float] = field(default_factory=lambda: [0.5, 2.5])
    duration: float = 0.15


@dataclass
class KnockOffConfig:
    """The re-grasp trials' knock-off: a rod pushes the held object down out of the pinch.

    See :mod:`tactile_lfd.sim.knock_off`.

    Attributes:
        enabled: Whether the task knocks the object off (``pinch_grasp_regrasp`` does; the
            ``regrasp`` protocol turns it on with these settings).
        onset: Seconds after the first hold.
        speed: The rod's speed down and back up, m/s.
        clearance: Gap (m) between the rod and the resting object's top where it turns.
    """

    enabled: bool = False
    onset: float = 1.0
    speed: float = 0.2
    clearance: float = 0.002


@dataclass
class TaskConfig:
    """The bimanual pinch-grasp task (``name`` picks a task of ``tactile_lfd.sim.ALL_TASKS``).

    Attributes:
        name: The registered task.
        object: A catalogue entry (:mod:`tactile_lfd.sim.objects`: the vial + 10 unseen
            objects); any field set overrides the entry, e.g. ``task.object.name=marker
            task.object.mass=0.02``; ``stiffness`` (N/m) makes the object soft.
        initial_pose: The paper's evaluation range: +-2 cm, +-20 deg about the nominal pose.
        pushes: ``null``: the task's own schedule (none for ``pinch_grasp``); or a list of
            :class:`PushConfig`.
        random_pushes: ``null``: the task's own (none for ``pinch_grasp``); or a
            :class:`RandomPushConfig`.
        knock_off: The knock-off rod (:class:`KnockOffConfig`; off but in re-grasp trials).
        time_limit: Episode length, s.
        physics_rate_hz: MuJoCo's step rate.
        n_sub_steps: Physics steps per control step: one control step is one tactile frame
            at 60 Hz.
        lift_height: Lift (m) that counts as lifted.
        hold_duration: Success needs the object held this long (s) after the last push.
        terminate_on_drop: End the episode on a drop; ``false``: the paper's policy may
            re-try after a failed attempt.
        render_tactile: Render the tactile camera frames (off: taxel depths only).
        workspace_half_extent: Bounds of the object's centre (x, y about the origin, z
            above the table), m.
        table_friction: The desk's sliding friction.
        impratio: MuJoCo's frictional-to-normal impedance ratio (elliptic cones).
        divergence_speed: Object speed (m/s) above which the physics counts as runaway
            (random actions within the bounds peak at ~20).
        uncertainty: The rig's per-episode errors (:mod:`tactile_lfd.sim.uncertainty`;
            zeros: none; ``conf/task/uncertainty/``).
        kwargs: Forwarded verbatim to the task's factory.
    """

    name: str = "pinch_grasp"
    object: ObjectConfig = field(default_factory=ObjectConfig)
    initial_pose: InitialPoseConfig = field(default_factory=InitialPoseConfig)
    pushes: list[PushConfig] | None = None
    random_pushes: RandomPushConfig | None = None
    knock_off: KnockOffConfig = field(default_factory=KnockOffConfig)
    time_limit: float = 15.0
    physics_rate_hz: float = 960.0
    n_sub_steps: int = 16
    lift_height: float = 0.03
    hold_duration: float = 2.0
    terminate_on_drop: bool = False
    render_tactile: bool = True
    workspace_half_extent: list[float] = field(default_factory=lambda: [0.15, 0.15, 0.3])
    table_friction: float = 1.0
    impratio: float = 100.0
    divergence_speed: float = 100.0
    uncertainty: UncertaintyConfig = field(default_factory=UncertaintyConfig)
    kwargs: dict[str, Any] = field(default_factory=dict)


@dataclass
class ArmConfig:
    """Two Franka Panda arms under Cartesian impedance control (``robot=panda``).

    Sources of the defaults: ``docs/ROBOT.md``. Stiffness and damping act on the TacTip's
    sensor frame (the commanded pose), in the world frame; the build checks they are stable
    at the physics rate (:func:`tactile_lfd.sim.panda.controller.check_stability`).

    Attributes:
        base_distance: Each base's distance from the table's centre along x, m.
        base_height: The bases' height above the table top, m.
        tip_mount: The TacTip's sensor frame's origin in the flange frame, m: the bracket
            holds the tip ``z`` below the flange, its axis along the flange's x
            (:data:`tactile_lfd.sim.panda.mjcf.MOUNT_QUATS`).
        tip_pitch_deg: The bracket's tilt of the TacTip about its own y axis, degrees: at
            the home pose the flange leans by as much, which moves joint 6 away from its
            upper limit that the expert's roll approaches.
        rest_posture: The seed of the home pose's inverse kinematics, rad (each arm in its
            own base frame, where the two home poses are the same); the nullspace term
            pulls towards the home solution.
        translational_stiffness: N/m.
        rotational_stiffness: N m/rad.
        translational_damping: N s/m.
        rotational_damping: N m s/rad.
        nullspace_stiffness: N m/rad, towards the home joint posture.
        nullspace_damping: N m s/rad.
        max_position_error: The pose error is clipped to this length, m (an unreachable
            command pulls with a bounded force instead of a runaway one).
        max_rotation_error: Likewise for the orientation error, rad.
        joint_limit_margin: A joint this close to a position limit (rad) ends the episode
            (``joint_limit``); as does one faster than FCI's velocity limit.
        min_singular_value: The flange Jacobian's smallest singular value (m, rotation rows
            times :data:`tactile_lfd.sim.panda.controller.ROTATION_LENGTH`) below which the
            episode ends (``singularity``).
    """

    base_distance: float = 0.55
    base_height: float = 0.0
    tip_mount: list[float] = field(default_factory=lambda: [0.03, 0.0, 0.07])
    tip_pitch_deg: float = -40.0
    rest_posture: list[float] = field(
        default_factory=lambda: [0.0, 0.585, 0.0, -2.044, 0.0, 1.932, 0.0]
    )
    translational_stiffness: float = 2000.0
    rotational_stiffness: float = 100.0
    translational_damping: float = 90.0
    rotational_damping: float = 20.0
    nullspace_stiffness: float = 10.0
    nullspace_damping: float = 6.3
    max_position_error: float = 0.05
    max_rotation_error: float = 0.5
    joint_limit_margin: float = 0.01
    min_singular_value: float = 0.005


@dataclass
class RobotConfig:
    """How the two end-effectors are driven.

    ``floating``: each end-effector is a free, gravity-compensated body welded to a mocap
    target with a soft weld (``weld_solref``/``weld_solimp``), an impedance-like Cartesian
    controller whose tracking error grows with contact forces. ``panda``: two Franka Panda
    arms under Cartesian impedance control (``arm``, :mod:`tactile_lfd.sim.panda`).

    Attributes:
        name: The robot (``floating``, ``panda``).
        weld_solref: MuJoCo ``solref`` of the welds (``floating``).
        weld_solimp: MuJoCo ``solimp`` of the welds (``floating``).
        home_pose: The episode's initial pose, ``[p_left(3), r_left(3), p_right(3),
            r_right(3)]`` in the action's layout (world frame, metres, rotation vectors);
            the sensors face each other (left +z along +x, right +z along -x).
        arm: The arms and their controller (``panda``); ``None`` for ``floating``.
    """

    name: str = "floating"
    weld_solref: list[float] = field(default_factory=lambda: [0.005, 1.0])
    weld_solimp: list[float] = field(default_factory=lambda: [0.9, 0.95, 0.001, 0.5, 2.0])
    home_pose: list[float] = field(
        default_factory=lambda: (
            [-0.07, 0.0, 0.045, 0.0, 1.5707963, 0.0] + [0.07, 0.0, 0.045, 0.0, -1.5707963, 0.0]
        )
    )
    arm: ArmConfig | None = None


def register_sim_configs(cs: ConfigStore) -> None:
    """Store the ``task`` and ``robot`` schemas (``<group>_schema``) in ``cs``."""
    cs.store(group="task", name="task_schema", node=TaskConfig)
    cs.store(group="task/uncertainty", name="uncertainty_schema", node=UncertaintyConfig)
    cs.store(group="robot", name="robot_schema", node=RobotConfig)
