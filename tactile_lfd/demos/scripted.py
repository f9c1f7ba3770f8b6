"""The scripted expert: a tactile-reactive roll-and-lift standing in for the teleoperator.

Phases (the paper's demonstrations, and the grasp feasibility probe of ``DESIGN.md``):

1. ``approach`` / ``lower``: the tips go beside the object, wide enough for the largest
   catalogued cylinder, and are lowered until they press the desk (whose height the
   operator knows);
2. ``close``: each tip closes until it feels a contact, then waits for the other;
3. ``squeeze``: both tips press to ``squeeze_depth``, turning the grasp frame to align with
   the contact patches (a yawed object), and the object's radius is estimated from the
   tips' separation and heights;
4. ``roll``: the tips turn in opposite senses about the object's axis while closing a little,
   so their skins roll it up off the desk between them;
5. ``lift``: the tips rise and open to a pinch at the object's equator;
6. ``hold``: each tip keeps ``hold_depth``, so the pair follows the object when it is pushed
   towards one side (re-centring); losing contact sends it to ``open`` and back to
   ``lower``, ``close``, ... (a re-grasp after a knock-off).

What it reacts to. Only what a learned policy observes: the measured poses (``proprio``)
and the raw tactile frames, from which :mod:`tactile_lfd.demos.contact` derives contact
depth, contact location (hence direction on the dome) and patch orientation. The object's
initial pose (privileged ``object_pose``) is read once, at :meth:`reset`, as a human uses
sight for the first approach; its size is never read (it is felt). After the first
observation the demonstrator never reads a privileged key (:func:`~tactile_lfd.demos.base.rollout`
hides them).

Variability (:mod:`tactile_lfd.demos.variability`): from the episode's seed, a tempo, short
hesitations between phases, a smooth tremor of the hands and the eye's errors in the
seen pose. With ``execution_noise`` (DART), the command executed is perturbed while
:attr:`ScriptedDemonstrator.label` keeps the one meant, which the recording stores as the
training label.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from tactile_lfd.demos.base import Observation
from tactile_lfd.demos.contact import Contact, ContactEstimator
from tactile_lfd.demos.pose import SIDES, GraspCommand, rotate, side_poses
from tactile_lfd.demos.schema import MoveProfile, ScriptedParams
from tactile_lfd.demos.variability import ExecutionNoise, Variability
from tactile_lfd.sim.rotations import quat_multiply, quat_to_rotvec, rotvec_to_quat
from tactile_lfd.sim.schema import ArmConfig
from tactile_lfd.structured import to_dataclass

HOVER = 0.006  # height above the desk contact at the end of the approach (m)
DESK_SEARCH = (0.010, -0.012)
"""The first lowering searches the desk by touch from this far above the nominal desk press
to this far below it (m): the desk's height in each arm's frame is not known (a table
offset, its tilt and the arms' calibration errors, ``task.uncertainty``)."""
DESK_SEARCH_SPEED = 0.025  # m/s, not scaled by the tempo (the touch offset depends on it)
DESK_TOUCH_DEPTH = 1e-4  # estimated depth (m) at which a tip has found the desk
DESK_DEPTH_SLOPE = 0.3  # estimated depth per metre of press, past the sensor's dead zone
DESK_TOUCH_OFFSET = 1.45e-3
"""How far above the command at which the desk was felt the nominal press lies (m):
calibrated once on the nominal task (a 1 mm press reads no depth; the estimate crosses
:data:`DESK_TOUCH_DEPTH` about 0.8 mm deeper at the search speed)."""
ARM_DESK_FORCE = 6.0
"""On an arm (``arm`` given): the push (N) at which a lowering tip has found the desk, read
from its deflection ``K (z - z_command)`` (a Franka's external-force estimate). The housing's
rim meets the desk together with the skin's rim and takes the load, so the skin shows too
little to tell (the floating rig's stiff weld shows it by pressing the housing 1.3 mm in);
the free lag of the search, ``D v / K``, is about 2 N, tremor included up to 4 N at 2000 N/m.
The nominal press is then commanded where the tip felt the desk."""


class Phase(str, enum.Enum):
    """The expert's phases, in their usual order."""

    APPROACH = "approach"
    LOWER = "lower"
    CLOSE = "close"
    SQUEEZE = "squeeze"
    ROLL = "roll"
    LIFT = "lift"
    HOLD = "hold"
    OPEN = "open"


def _min_jerk(progress: float) -> float:
    """Minimum-jerk profile on [0, 1]: at rest at both ends."""
    s = float(np.clip(progress, 0.0, 1.0))
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def _linear(progress: float) -> float:
    """Constant-speed profile on [0, 1]."""
    return float(np.clip(progress, 0.0, 1.0))


def _ease_out(progress: float, tail: float) -> float:
    """Constant speed, then a linear slow-down to rest over the last ``tail`` of [0, 1].

    Until ``1 - tail`` the speed is ``1 / (1 - tail / 2)`` times the linear profile's, so
    a move lengthened by that factor keeps the linear move's top speed.
    """
    s = float(np.clip(progress, 0.0, 1.0))
    if tail <= 0.0:
        return s
    speed = 1.0 / (1.0 - tail / 2.0)
    if s <= 1.0 - tail:
        return speed * s
    return 1.0 - speed * (1.0 - s) ** 2 / (2.0 * tail)


PROFILES = {"linear": _linear, "min_jerk": _min_jerk}
"""Progress of a planned move against elapsed fraction (``params.profile``)."""


PLANNED_FIELDS = ("centre", "yaw", "left", "right", "z", "roll")
"""The :class:`GraspCommand` fields a planned move changes."""
ARRIVED = {"centre": 1e-3, "yaw": 0.03, "left": 1e-3, "right": 1e-3, "z": 1e-3, "roll": 0.03}
"""How close (m, rad) an anchored move must come to its plan's end to end its phase: about
three times the hands' tremor (``variability.tremor_position``, ``tremor_angle``), which the
other agent's commands, taken as the expert's own, carry."""


def _blend(start: GraspCommand, end: GraspCommand, s: float) -> GraspCommand:
    """Interpolate two commands (``s`` in [0, 1])."""
    return GraspCommand(
        **{f: getattr(start, f) + s * (getattr(end, f) - getattr(start, f))
           for f in PLANNED_FIELDS}
    )


class ScriptedDemonstrator:
    """The tactile-reactive scripted expert (module docstring).

    Args:
        tactile: The ``tactile`` config (``radius`` and ``window_fraction`` are used: the
            operator knows the sensors).
        control_dt: Control period, seconds.
        params: The technique; defaults if ``None``.
        arm: The arms' settings (``robot.arm``) when the tips ride on compliant arms
            (``robot=panda``), ``None`` on the floating rig (whose behaviour does not
            change): the operator knows the arm's stiffness, finds the desk by the arm's
            deflection (:data:`ARM_DESK_FORCE`), closes to the measured gap
            (:meth:`_gap`), turns the tips ``arm_pitch`` fronts-down until the roll and
            finds the desk with their skins then, rolls with the housings kept on the desk
            (:meth:`_rise`, :meth:`_slope`), rolls a slim object faster and lifts a big one
            slower (``arm_slim_roll_time``, ``arm_big_lift_time``, by the felt radius),
            lifts through the arm's deflection, slows the lift and a big object's roll
            down to rest at their ends (``arm_lift_ease``, ``arm_big_roll_ease``), and,
            re-lowering after a drop, stops ``HOVER`` above the desk first
            (``docs/ROBOT.md``).

    Attributes:
        pitch: The tips' fronts-down turn until the roll (rad): ``arm_pitch`` on an arm,
            0 on the floating rig.
        label: ``(12,)`` the last command meant, before execution noise (``None`` before the
            first command, or without execution noise: then the command executed is it).
    """

    name = "scripted"

    def __init__(
        self,
        tactile: Any,
        control_dt: float,
        params: ScriptedParams | Mapping[str, Any] | None = None,
        arm: ArmConfig | None = None,
    ):
        self.params = to_dataclass(params, ScriptedParams)
        for key in ("arm_lift_ease", "arm_big_roll_ease"):
            if not 0.0 <= getattr(self.params, key) < 1.0:
                raise ValueError(f"demonstrator.params.{key}={getattr(self.params, key)} is "
                                 "out of range; valid: [0, 1) (a fraction of the move)")
        self.stiffness = None if arm is None else float(arm.translational_stiffness)
        self.pitch = 0.0 if arm is None else self.params.arm_pitch
        self.housing_length = float(tactile.housing_length)
        self.tip_radius = float(tactile.radius)
        self.window_fraction = float(tactile.window_fraction)
        self.dt = control_dt
        self.phase = Phase.APPROACH
        self.radius_estimate: float | None = None
        self.label: np.ndarray | None = None
        self._anchored = False

    # --- episode ------------------------------------------------------------------------

    def reset(self, observation: Observation, seed: int) -> None:
        """Look at the scene (the only use of ``object_pose``) and plan the approach."""
        p = self.params
        self._vary = Variability(p.variability, np.random.default_rng(seed), self.dt)
        # its own stream: turning the noise on leaves the episode's variability as it was
        self._noise = ExecutionNoise(p.execution_noise, np.random.default_rng([seed, 1]), self.dt)
        self.label = None
        self._anchored = False
        self._risen = 0.0  # how far the roll has raised the tips (m)
        self._estimators = {
            side: ContactEstimator(
                observation[f"tactile_{side}"], self.window_fraction, p.depth_per_intensity
            )
            for side in SIDES
        }
        positions, quats = side_poses(observation["proprio"])
        self._home_quats = quats
        centre = positions.mean(axis=0)
        half = float(np.linalg.norm(positions[1, :2] - positions[0, :2])) / 2
        self._cmd = GraspCommand(centre[:2], 0.0, half, half, float(centre[2]))
        if p.sight:
            seen_xy, seen_yaw = self._vary.sight(
                np.asarray(observation["object_pose"][:2], dtype=float),
                _yaw_of(np.asarray(observation["object_pose"][3:], dtype=float)),
            )
            wide = p.wide
        else:
            seen_xy, seen_yaw, wide = centre[:2], 0.0, p.wide + p.blind_margin
        self._wide = wide
        # each tip's desk offset (m): felt by the first lowering, or known (zero)
        self._desk = dict.fromkeys(SIDES, None if p.desk_search else 0.0)
        self._z_offsets = dict.fromkeys(SIDES, 0.0)
        above = DESK_SEARCH[0] if p.desk_search else HOVER
        beside = GraspCommand(seen_xy, seen_yaw, wide, wide, self._desk_z() + above, -self.pitch)
        self.radius_estimate = None
        self._lost = dict.fromkeys(SIDES, 0.0)
        self._plan(self._cmd, beside)
        self._enter(Phase.APPROACH, self._vary.duration(p.approach_time), pause=False)

    def __call__(self, observation: Observation) -> np.ndarray:
        """The next ``(12,)`` command from the measured poses and the tactile frames.

        With execution noise, the perturbed command; :attr:`label` is the one meant.
        """
        contacts = {side: self._estimators[side](observation[f"tactile_{side}"]) for side in SIDES}
        positions, quats = side_poses(observation["proprio"])
        if self._pause > 0:
            self._pause -= self.dt
        else:
            self._time += self.dt
            getattr(self, f"_{self.phase.value}")(contacts, positions, quats)
        command = self._output()
        if not self._noise.enabled:
            return command
        self.label = command
        return command + self._noise()

    def anchor(self, action: np.ndarray) -> None:
        """Take ``action`` ``(12,)``, another agent's last command, as its own last command.

        The grasp frame's yaw becomes the line through that agent's tips, its centre the
        expert's own moved onto that line, and the tips' distances along it, their height
        (less each tip's felt desk offset) and their roll (about the grasp axis) become the
        action's; the phase and its plan stay the expert's. So its next command is the
        correction it would make from where that agent put the tips (DAgger's anchored
        oracle, :class:`~tactile_lfd.evaluation.oracle.ShadowedAgent`). From the first call
        on, a planned phase (approach, lowering, roll, lift, opening) moves from there
        towards its plan's end at the plan's speed and ends once there, instead of
        following its plan by the clock (which labels the expert's own timing, not a
        correction of the other agent's state).
        """
        self._anchored = True
        positions, quats = side_poses(action)
        along = positions[1, :2] - positions[0, :2]
        cmd = replace(self._cmd, yaw=float(np.arctan2(along[1], along[0])))
        axis = cmd.closing_axis[:2]
        centre = positions[0, :2] + np.dot(self._cmd.centre - positions[0, :2], axis) * axis
        self._cmd = replace(
            cmd,
            centre=centre,
            left=float(np.dot(centre - positions[0, :2], axis)),
            right=float(np.dot(positions[1, :2] - centre, axis)),
            z=float(np.mean([positions[0, 2] - self._z_offsets["left"],
                             positions[1, 2] - self._z_offsets["right"]])),
            roll=self._turn(quats, cmd),
        )

    def _turn(self, quats: np.ndarray, cmd: GraspCommand) -> float:
        """The tips' opposite turn about ``cmd``'s grasp axis, from orientations ``(2, 4)``."""
        yawed = quat_multiply(rotvec_to_quat(np.array([0.0, 0.0, cmd.yaw]))[None],
                              self._home_quats)
        turns = quat_to_rotvec(quat_multiply(quats, yawed * np.array([1.0, -1.0, -1.0, -1.0])))
        return float(np.mean([-turns[0] @ cmd.grasp_axis, turns[1] @ cmd.grasp_axis]))

    # --- phases -------------------------------------------------------------------------

    def _approach(self, contacts: dict[str, Contact], *_: np.ndarray) -> None:
        self._follow_plan()
        if self._done():
            self._start_lower()

    def _lower(
        self, contacts: dict[str, Contact], positions: np.ndarray, quats: np.ndarray
    ) -> None:
        self._follow_plan()
        searching = any(desk is None for desk in self._desk.values())
        if searching and self.stiffness is not None:
            for i, side in enumerate(SIDES):
                if self._felt_at[side] is None and self._arm_felt_desk(
                        contacts[side], positions[i, 2] - self._cmd.z - self._z_offsets[side]):
                    self._felt_at[side] = positions[i, 2] - self._z_offsets[side]
                if self._felt_at[side] is not None:
                    self._z_offsets[side] = self._felt_at[side] - self._cmd.z
        elif searching:
            for side in SIDES:
                depth = contacts[side].depth
                if self._felt_at[side] is None and depth > DESK_TOUCH_DEPTH:
                    # where the estimate crossed the threshold, between two frames
                    beyond = (depth - DESK_TOUCH_DEPTH) / DESK_DEPTH_SLOPE
                    self._felt_at[side] = self._cmd.z + min(beyond, DESK_SEARCH_SPEED * self.dt)
                if self._felt_at[side] is not None:  # this tip stays where it felt the desk
                    self._z_offsets[side] = self._felt_at[side] - self._cmd.z
        if searching and (all(z is not None for z in self._felt_at.values()) or self._done()):
            for side in SIDES:
                felt = self._felt_at[side] if self._felt_at[side] is not None else self._cmd.z
                offset = DESK_TOUCH_OFFSET if self.stiffness is None else 0.0
                self._desk[side] = felt + offset - self._desk_z()
            self._z_offsets = dict(self._desk)
            self._cmd = replace(self._cmd, z=self._press_z())
            self._duration = 0.0
        if self._done():
            self._touched = dict.fromkeys(SIDES, False)
            self._enter(Phase.CLOSE, np.inf)

    def _arm_felt_desk(self, contact: Contact, lag: float) -> bool:
        """Whether a lowering tip on an arm, ``lag`` (m) above its command, has met the desk.

        Level tips rest on their housings, so the arm's push ``K lag`` tells
        (:data:`ARM_DESK_FORCE`); pitched tips (``arm_pitch`` > 0) meet it with the skin, which
        reads it (:data:`DESK_TOUCH_DEPTH`) before the soft skin takes that push.
        """
        if self.pitch > 0:
            return contact.depth > DESK_TOUCH_DEPTH
        return self.stiffness * lag > ARM_DESK_FORCE

    def _close(
        self, contacts: dict[str, Contact], positions: np.ndarray, quats: np.ndarray
    ) -> None:
        p = self.params
        speed = p.close_speed * self._vary.tempo
        closed = self._gap(positions) <= p.min_gap
        for i, side in enumerate(SIDES):
            if self._object_touch(contacts[side], quats[i]):
                self._touched[side] = True
            if not (self._touched[side] or closed):
                distance = getattr(self._cmd, side) - speed * self.dt
                self._cmd = self._cmd.with_offset(side, distance)
        if all(self._touched.values()):
            self._enter(Phase.SQUEEZE, self._vary.duration(p.squeeze_time))
        elif closed:
            self._start_open()  # nothing between the tips: open and try again

    def _squeeze(
        self, contacts: dict[str, Contact], positions: np.ndarray, quats: np.ndarray
    ) -> None:
        p = self.params
        for side in SIDES:
            self._track_depth(side, contacts[side].depth, p.squeeze_depth)
        yaw_error = self._align_yaw(contacts, quats)
        settled = abs(yaw_error) < p.yaw_tolerance and all(
            abs(c.depth - p.squeeze_depth) < 3e-4 for c in contacts.values()
        )
        if self._done() or (settled and self._time > 0.25):
            self.radius_estimate = self._estimate_radius(contacts, positions)
            start = self._cmd
            end = replace(
                start,
                left=start.left - p.roll_close,
                right=start.right - p.roll_close,
                roll=p.roll - self.pitch,
            )
            self._risen = 0.0
            self._plan(start, end)
            roll_time = self._arm_duration(p.roll_time, p.arm_slim_roll_time,
                                           self.radius_estimate < p.arm_slim_radius)
            self._enter(Phase.ROLL, self._vary.duration(self._eased(Phase.ROLL, roll_time)))

    def _roll(self, contacts: dict[str, Contact], positions: np.ndarray, quats: np.ndarray) -> None:
        if self.stiffness is not None:  # on an arm: the rise follows the tips' measured turn
            self._cmd = replace(self._cmd, z=self._cmd.z - self._risen)
        self._follow_plan(contacts)
        if self.stiffness is not None:
            before = self._risen
            self._risen = self._rise(self._turn(quats, self._cmd))
            self._cmd = replace(self._cmd, z=self._cmd.z + self._risen)
            for i, side in enumerate(SIDES):  # keep each contact pressed as the tip rises
                if contacts[side].touching(self.params.release_depth):
                    slope = self._slope(contacts[side], quats[i])
                    self._close_by(side, (self._risen - before) * slope)
        if self._done():
            p = self.params
            hold = self.tip_radius + (self.radius_estimate or 0.0) - p.hold_squeeze
            start = self._cmd  # the roll's rise is part of the lift
            lift = p.lift - self._risen
            if self.stiffness is None:
                end = replace(start, left=hold, right=hold, z=start.z + lift)
            else:  # the tips measured at the pinch, the command through the arm's deflection
                pushed = self._measured_offsets(positions) - [start.left, start.right]
                end = replace(start, left=hold - pushed[0], right=hold - pushed[1],
                              z=start.z + lift)
            self._plan(start, end)
            lift_time = self._arm_duration(p.lift_time, p.arm_big_lift_time, self._felt_big())
            self._enter(Phase.LIFT, self._vary.duration(self._eased(Phase.LIFT, lift_time)))

    def _lift(self, contacts: dict[str, Contact], *_: np.ndarray) -> None:
        self._follow_plan(contacts, self.params.hold_depth)
        if self._dropped(contacts):
            self._start_open()
        elif self._done():
            self._enter(Phase.HOLD, np.inf)

    def _hold(self, contacts: dict[str, Contact], *_: np.ndarray) -> None:
        p = self.params
        for side in SIDES:
            self._track_depth(side, contacts[side].depth, p.hold_depth)
        if self._dropped(contacts):
            self._start_open()

    def _open(self, contacts: dict[str, Contact], *_: np.ndarray) -> None:
        self._follow_plan()
        if self._done():
            self._start_lower()

    # --- transitions --------------------------------------------------------------------

    def _enter(self, phase: Phase, duration: float, pause: bool = True) -> None:
        self.phase = phase
        self._time = 0.0
        self._duration = duration
        self._pause = self._vary.pause() if pause else 0.0

    def _done(self) -> bool:
        return self._time >= self._duration

    def _plan(self, start: GraspCommand, end: GraspCommand) -> None:
        self._from, self._to = start, end
        self._offsets = dict.fromkeys(SIDES, 0.0)

    def _start_lower(self) -> None:
        start = self._cmd
        if all(desk is not None for desk in self._desk.values()):  # felt before: go there
            if self.stiffness is not None and start.z > self._desk_z() + 2 * HOVER:
                # an arm dropped fast onto the desk overshoots into it: stop above it first
                self._plan(start, replace(start, z=self._desk_z() + HOVER))
                self._enter(Phase.APPROACH, self._vary.duration(self.params.approach_time))
                return
            self._plan(start, replace(start, z=self._press_z()))
            self._enter(Phase.LOWER, self._vary.duration(self.params.lower_time))
            return
        bottom = self._desk_z() + DESK_SEARCH[1]
        self._felt_at = dict.fromkeys(SIDES, None)
        self._plan(start, replace(start, z=bottom))
        self._enter(Phase.LOWER, (start.z - bottom) / DESK_SEARCH_SPEED)

    def _start_open(self) -> None:
        """Unroll and open about the tips' midpoint, where a dropped object lies.

        As wide as the first approach: a knocked-off object may lie against either tip.
        """
        p = self.params
        start = self._cmd
        midpoint = start.centre + (start.right - start.left) / 2 * start.closing_axis[:2]
        width = max(self._wide, (start.left + start.right) / 2)
        self._plan(start, replace(start, centre=midpoint, left=width, right=width,
                                  roll=-self.pitch))
        self._lost = dict.fromkeys(SIDES, 0.0)
        self._enter(Phase.OPEN, self._vary.duration(p.open_time))

    # --- control laws -------------------------------------------------------------------

    def _rise(self, turn: float) -> float:
        """How far tips turned by ``turn`` (rad) rise to keep their housings on the desk (m).

        The housing, a cylinder of the tip's radius ``r`` and length ``L`` behind the dome's
        centre, lies on the desk; turning the tip about the centre by ``turn`` lowers its
        rear rim by ``L sin(turn) - r (1 - cos(turn))``. On an arm the roll rises by as
        much, as far as the tips have turned (they lag the command): the housing would
        otherwise lever the compliant arm up and back off the object about that rim. The
        floating rig's stiff weld holds the tip down instead and presses the rim into the
        desk (its roll stays at the desk).
        """
        turn = max(turn, 0.0)
        return self.housing_length * np.sin(turn) - self.tip_radius * (1.0 - np.cos(turn))

    def _arm_duration(self, nominal: float, on_arm: float | None, felt: bool) -> float:
        """A phase's nominal duration, or ``on_arm`` on an arm when the felt radius passes.

        Args:
            nominal: The duration on the floating rig, and on an arm otherwise (s).
            on_arm: The arm's duration for that felt radius (``None``: always ``nominal``).
            felt: Whether the felt radius passes the phase's threshold
                (``arm_slim_radius``, ``arm_big_radius``).
        """
        return on_arm if self.stiffness is not None and on_arm is not None and felt else nominal

    def _felt_big(self) -> bool:
        """Whether the felt radius is above ``arm_big_radius`` (a big object's roll and lift)."""
        return (self.radius_estimate or 0.0) > self.params.arm_big_radius

    def _ease(self, phase: Phase) -> float:
        """The tail of ``phase`` over which it slows down to rest (:func:`_ease_out`; 0: none).

        On an arm, with the linear profile: the lift (``arm_lift_ease``) and a big object's
        roll (``arm_big_roll_ease``, above ``arm_big_radius``). The arm lags a linear move
        and, stopped at once, overshoots its end: at the lift's top by about 2 mm, the tips'
        gap opening on the way, and a heavy object (the AA cell) slides out of the loosened
        pinch; at a big object's roll's end, rolled above the tips' centres, it springs out
        upwards as the lift begins (the glue stick; ``docs/ROBOT.md``).
        """
        p = self.params
        if self.stiffness is None or p.profile != MoveProfile.linear:
            return 0.0
        if phase is Phase.LIFT:
            return p.arm_lift_ease
        return p.arm_big_roll_ease if phase is Phase.ROLL and self._felt_big() else 0.0

    def _eased(self, phase: Phase, duration: float) -> float:
        """``duration`` (s) of ``phase`` lengthened by its slow-down, at the same top speed."""
        return duration / (1.0 - self._ease(phase) / 2.0)

    def _close_by(self, side: str, distance: float) -> None:
        """Close a tip by ``distance`` (m) on top of its plan."""
        if not self._anchored:
            self._offsets[side] += distance
        self._cmd = self._cmd.with_offset(side, getattr(self._cmd, side) - distance)

    def _object_touch(self, contact: Contact, quat: np.ndarray) -> bool:
        """Whether a closing tip has met the object: a touch not from below (the desk)."""
        if not contact.touching(self.params.touch_depth):
            return False
        steepest = self.params.touch_steepest
        return steepest is None or _below(contact, quat) < np.sin(steepest)

    @staticmethod
    def _slope(contact: Contact, quat: np.ndarray) -> float:
        """``tan`` of how far below the tip's centre its contact lies (0 to 1).

        A tip rising by ``dz`` moves away from a contact that far below by ``dz`` times
        it along the closing axis (a slim object is pinched well below the tips' centres).
        """
        below = float(np.clip(_below(contact, quat), 0.0, np.sqrt(0.5)))
        return below / np.sqrt(1.0 - below**2)

    def _measured_offsets(self, positions: np.ndarray) -> np.ndarray:
        """``(2,)`` the tips' measured distances from the grasp centre along the closing axis."""
        axis, centre = self._cmd.closing_axis[:2], self._cmd.centre
        return np.array([np.dot(centre - positions[0, :2], axis),
                         np.dot(positions[1, :2] - centre, axis)])

    def _gap(self, positions: np.ndarray) -> float:
        """The tips' separation along the closing axis (m): commanded, or measured on an arm.

        An arm's tips lag their commands while they close dragging on the desk (about
        2.5 mm each, the desk's friction and the damping over the stiffness): a commanded
        ``min_gap`` leaves them 5 mm wider, apart from the slimmest objects (the marker).
        """
        if self.stiffness is None:
            return self._cmd.left + self._cmd.right
        return float(np.dot(positions[1] - positions[0], self._cmd.closing_axis))

    def _desk_z(self) -> float:
        return self.tip_radius - self.params.desk_press

    def _press_z(self) -> float:
        """The tips' height on the desk, before each tip's felt offset (pitched: higher)."""
        return self._desk_z() + (self.params.arm_pitch_clearance if self.pitch > 0 else 0.0)

    def _follow_plan(
        self, contacts: dict[str, Contact] | None = None, target: float | None = None
    ) -> None:
        """Follow the planned blend; with contacts, correct each tip's depth on top of it.

        Args:
            contacts: The tips' contacts (``None``: pure plan).
            target: Depth to track (``None``: only keep each depth inside ``depth_band``).
        """
        if self._anchored:
            planned = self._toward_plan_end(hold=contacts is not None)
        else:
            elapsed = self._time / self._duration if np.isfinite(self._duration) else 1.0
            tail = self._ease(self.phase)
            s = _ease_out(elapsed, tail) if tail > 0 else PROFILES[self.params.profile](elapsed)
            planned = _blend(self._from, self._to, s)
        if contacts is not None:
            for side in SIDES:
                offset = self._closing_speed(contacts[side].depth, target) * self.dt
                if not self._anchored:  # on the plan: the corrections so far, else this one
                    self._offsets[side] += offset
                    offset = self._offsets[side]
                planned = planned.with_offset(side, getattr(planned, side) - offset)
        self._cmd = planned

    def _toward_plan_end(self, hold: bool) -> GraspCommand:
        """Anchored: one step from the last command towards the plan's end, at the plan's speed.

        Each coordinate moves at most as far as the plan moves it in a step, and the
        phase's clock waits until the command has arrived (the tips' distances too, unless
        ``hold``: then depth tracking moves them, and they do not gate the arrival).
        """
        fraction = self.dt / self._duration if self._duration > 0 else np.inf
        moved = {}
        for f in PLANNED_FIELDS:
            now, end = getattr(self._cmd, f), getattr(self._to, f)
            reach = np.abs(end - getattr(self._from, f)) * fraction
            moved[f] = now + np.clip(end - now, -reach, reach)
        step = replace(self._cmd, **moved)
        gating = [f for f in PLANNED_FIELDS if not (hold and f in SIDES)]
        if not all(np.all(np.abs(getattr(step, f) - getattr(self._to, f)) <= ARRIVED[f])
                   for f in gating):
            self._time = min(self._time, self._duration - self.dt)
        return step

    def _closing_speed(self, depth: float, target: float | None) -> float:
        """Closing speed of a tip (negative: opening) that corrects its depth.

        Proportional to the error to ``target``, or, without a target, ``band_speed``
        towards ``depth_band`` when outside it; never faster than ``band_speed``.
        """
        p = self.params
        if target is None:
            low, high = p.depth_band
            return p.band_speed if depth < low else -p.band_speed if depth > high else 0.0
        return float(np.clip(p.squeeze_gain * (target - depth), -p.band_speed, p.band_speed))

    def _track_depth(self, side: str, depth: float, target: float) -> None:
        """Move a tip along the closing axis to bring its depth to ``target``."""
        speed = self._closing_speed(depth, target)
        self._cmd = self._cmd.with_offset(side, getattr(self._cmd, side) - speed * self.dt)

    def _align_yaw(self, contacts: dict[str, Contact], quats: np.ndarray) -> float:
        """Turn the grasp frame towards the horizontal contact normals; return the error."""
        normals = [rotate(quats[i], contacts[s].direction()) for i, s in enumerate(SIDES)]
        towards = normals[0][:2] - normals[1][:2]  # left's normal and right's reversed
        error = float(np.angle(np.exp(1j * (np.arctan2(towards[1], towards[0]) - self._cmd.yaw))))
        self._cmd = replace(self._cmd, yaw=self._cmd.yaw + self.params.yaw_gain * error * self.dt)
        return error

    def _estimate_radius(self, contacts: dict[str, Contact], positions: np.ndarray) -> float:
        """The object's radius felt from the tips' separation, height and depth.

        Each tip centre lies ``R + r - d`` from the cylinder's axis, which is ``r`` above
        the desk: with half-separation ``h`` and tip height ``z``,
        ``h^2 = (R + r - d)^2 - (z - r)^2`` is linear in ``r``.
        """
        half = float(np.dot(positions[1] - positions[0], self._cmd.closing_axis)) / 2
        depth = float(np.mean([c.depth for c in contacts.values()]))
        z = float(np.mean([positions[i, 2] - (self._desk[s] or 0.0) for i, s in enumerate(SIDES)]))
        core = self.tip_radius - depth
        return max((half**2 - core**2 + z**2) / (2.0 * (core + z)), 0.0)

    def _dropped(self, contacts: dict[str, Contact]) -> bool:
        """Update the loss timers; whether the object has left the pinch."""
        for side in SIDES:
            lost = contacts[side].depth < self.params.release_depth
            self._lost[side] = self._lost[side] + self.dt if lost else 0.0
        limit = self.params.lost_time
        both = min(self._lost.values()) >= limit / 4
        return both or max(self._lost.values()) >= limit

    def _output(self) -> np.ndarray:
        wobble = self._vary.tremor()
        cmd = self._cmd
        shaken = replace(
            cmd, centre=cmd.centre + wobble[:2], z=cmd.z + wobble[2], roll=cmd.roll + wobble[3]
        )
        action = shaken.to_action(self._home_quats)
        action[2] += self._z_offsets["left"]  # each tip at its own felt desk height
        action[8] += self._z_offsets["right"]
        return action


def _below(contact: Contact, quat: np.ndarray) -> float:
    """The sine of how far below the horizontal a contact lies, seen from the dome's centre.

    Args:
        contact: The tip's contact (its direction in the sensor frame).
        quat: ``(4,)`` the tip's measured orientation.
    """
    return float(-rotate(quat, contact.direction())[2])


def _yaw_of(quat: np.ndarray) -> float:
    """Yaw of a horizontal cylinder lying along y when unturned: its axis' angle from +y."""
    axis = rotate(quat / np.linalg.norm(quat), np.array([0.0, 1.0, 0.0]))
    yaw = float(np.arctan2(-axis[0], axis[1]))
    return float(np.angle(np.exp(2j * yaw))) / 2  # an axis, not a direction: |yaw| <= pi/2
