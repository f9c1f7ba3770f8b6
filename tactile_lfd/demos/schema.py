"""Typed schemas of the ``demonstrator`` config group and the ``collect`` node.

Defaults live here; ``conf/demonstrator/*.yaml`` hold each option's deltas and name its
schema first, so a misspelt key or ``profile`` fails at compose time. ``conf/config.yaml``
selects the group twice: the grasp demonstrator at ``demonstrator`` and the CAE trials'
explorer at ``collect.explorer`` (``demonstrator@collect.explorer: random_contact``). Every
option is built with
:func:`tactile_lfd.demos.build_demonstrator` (Hydra ``instantiate`` with ``_convert_:
object``, so ``params`` arrive as the dataclasses below).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from hydra.core.config_store import ConfigStore

from tactile_lfd.demos.contact import DEPTH_PER_INTENSITY


class MoveProfile(StrEnum):
    """How a planned move runs in time (:data:`tactile_lfd.demos.scripted.PROFILES`)."""

    linear = "linear"
    min_jerk = "min_jerk"


@dataclass
class VariabilityConfig:
    """How much one episode differs from the next (seconds, metres, radians).

    Attributes:
        tempo: ``[low, high]`` of the episode's speed factor (durations divide by it).
        pause_probability: Chance of a pause at each phase change.
        pause: ``[low, high]`` of a pause's length.
        tremor_position: Std of the smooth positional wobble of the hands.
        tremor_angle: Std of the smooth angular wobble (roll).
        tremor_time: Correlation time of the wobble.
        sight_position: Std of the error of a seen position.
        sight_yaw: Std of the error of a seen yaw.
    """

    tempo: list[float] = field(default_factory=lambda: [0.8, 1.25])
    pause_probability: float = 0.5
    pause: list[float] = field(default_factory=lambda: [0.05, 0.3])
    tremor_position: float = 2e-4
    tremor_angle: float = 0.01
    tremor_time: float = 0.25
    sight_position: float = 1.5e-3
    sight_yaw: float = 0.052


@dataclass
class ExecutionNoiseConfig:
    """DART-style noise on the executed command (Laskey et al., 2017).

    The demonstrator executes its command plus a smooth random perturbation (an
    Ornstein-Uhlenbeck process per tip and component), while the episode records the
    command it meant (the ``expert_command`` stream), so the demonstrations show the
    expert's corrections from states just off its own path. Zero stds: no noise.

    Attributes:
        position: Std of each tip's position perturbation, metres.
        angle: Std of each rotation-vector component's perturbation, radians.
        time: Correlation time, seconds.
    """

    position: float = 0.0
    angle: float = 0.0
    time: float = 0.2


@dataclass
class ScriptedParams:
    """The scripted expert's technique (metres, radians, seconds; durations at tempo 1).

    Attributes:
        desk_search: Find the desk by touch in the first lowering, each tip on its own
            (``true``, the default: the desk's height in each arm's frame is unknown, as
            with ``task/uncertainty=rig``); ``false``: the operator knows it (exact only
            on the nominal rig, ``task/uncertainty=none``).
        sight: Approach where the object is seen (``true``: a person's first look, at its
            initial pose, once), or
            ``false``: blind, at the nominal grasp centre (the home pose's centre, yaw 0)
            with the tips ``blind_margin`` wider apart, so that touch alone finds the object
            -- what a policy without vision can learn to imitate.
        blind_margin: Extra opening of each tip for a blind approach (the initial-pose
            range).
        profile: How each planned move (approach, lower, roll, lift, open) runs in time:
            ``linear`` (constant speed: the command at a pose does not depend on how long
            the hand has been there, so a policy that sees only the current pose can
            imitate it) or ``min_jerk`` (starts and stops at rest, like a reaching arm; a
            pose-only policy stalls at every rest).
        approach_time: Home to above the desk beside the object.
        lower_time: Down to the desk (also after ``open``).
        wide: Distance of each tip's centre from the grasp centre before closing (fits
            objects up to 28.6 mm).
        desk_press: How far the tips are lowered into the desk.
        close_speed: Closing speed of a tip that feels nothing yet.
        touch_depth: Estimated depth that counts as a contact while closing: above what a
            tip sliding over the desk reads (up to 0.34 mm with the rig's desk errors, whose
            presses range over about +-0.35 mm; ``docs/TASK.md``).
        touch_steepest: Steepest angle below the horizontal (rad, in ``(0, pi/2]``) of a
            closing tip's contact that counts as the object's; a touch from further below
            is the desk (``null``, the default: every touch counts, as before). At 0.785
            (45 deg) the expert with 1 mm of execution noise grasps 19, 16, 17 and 16 of 20
            instead of 8, 8, 11 and 1 (``docs/RESULTS.md``, "The precision budget").
        min_gap: Closest the two tips' centres come while searching (their skins touch
            below twice the tip radius).
        squeeze_depth: Depth pressed into the object before rolling.
        squeeze_time: Longest time spent squeezing (and aligning).
        squeeze_gain: Rate (1/s) at which a tip corrects its depth error.
        yaw_gain: Rate (1/s) at which the grasp frame turns towards the contacts' normals.
        yaw_tolerance: Alignment error (rad) below which the squeeze may end: it squeezes
            until the tips face the contact patches (or ``squeeze_time``).
        roll: Opposite turn of the tips in ``roll`` (the feasibility probe's, rad).
        arm_pitch: On an arm (``robot=panda``; ignored on the floating rig): turn of the
            tips with their fronts down (rad) from the approach until the roll, which ends
            at ``roll - arm_pitch``. A level tip's roll presses its housing's rear rim into
            the desk and levers the compliant arm up off the object; a pitched one meets
            the desk with its skin, which finds it (``docs/ROBOT.md``, "Pitched tips"; 0:
            level tips, the arms' expert before 2026-12-24).
        arm_pitch_clearance: How far above the height at which each pitched tip felt the
            desk it stands on the desk (m).
        roll_close: Extra closing of each tip while rolling.
        roll_time: Duration of the roll.
        arm_slim_roll_time: On an arm: the roll's duration when the felt radius
            (``radius_estimate``, at the squeeze's end) is below ``arm_slim_radius``
            (``null``: ``roll_time`` always). A slow roll's rise slides the tips up off a
            slim object before it rolls up between them (the 11.7 mm marker,
            ``docs/ROBOT.md``); bigger objects need the slow one.
        arm_slim_radius: Felt radius (m) below which ``arm_slim_roll_time`` applies (the
            vial, 7.8 mm, reads 6.8-8.2 mm; the marker, 5.85 mm, 5.9-7.5).
        lift: Rise of the tips.
        lift_time: Duration of the lift.
        arm_big_lift_time: On an arm: the lift's duration when the felt radius is above
            ``arm_big_radius`` (``null``: ``lift_time`` always). The arm lags a fast lift by
            up to 15 mm and catches up at its top, where a big object slides out of the
            pinch along its axis.
        arm_big_radius: Felt radius (m) above which ``arm_big_lift_time`` applies (the five
            big catalogue objects read 8.8 mm and above, the vial at most 8.2).
        arm_lift_ease: On an arm, with the ``linear`` profile: the fraction of the lift,
            in ``[0, 1)``, over which its speed falls linearly to rest (the lift lengthened
            to keep its top speed; 0: a lift that stops at once, as before 2026-12-25).
            Stopped at once, the lagging arm overshoots the lift's top, the tips' gap
            opens and a heavy object slides out (the AA cell, ``docs/ROBOT.md``).
        arm_big_roll_ease: On an arm, with the ``linear`` profile: the same for the roll
            when the felt radius is above ``arm_big_radius``. A big object rolled above the
            tips' centres springs out upwards when the roll stops at once (the glue stick).
        hold_squeeze: Planned skin indentation of the pinch at the object's equator.
        hold_depth: Depth each tip keeps while holding.
        depth_band: ``[low, high]`` depths a tip keeps while rolling and lifting.
        band_speed: Correction speed of a tip outside ``depth_band`` (and the fastest
            depth correction).
        release_depth: Below it a tip has lost its contact.
        lost_time: A contact lost this long (both lost: a quarter of it) means a drop.
        open_time: Unroll and open after a drop.
        depth_per_intensity: Calibration of the tactile depth estimate (m per unit).
        variability: Human-like variability.
        execution_noise: DART: perturbations of the executed command (the episode records
            the command meant as the label).
    """

    sight: bool = False
    desk_search: bool = True
    blind_margin: float = 0.02
    profile: MoveProfile = MoveProfile.linear
    approach_time: float = 0.7
    lower_time: float = 0.4
    wide: float = 0.045
    desk_press: float = 0.001
    close_speed: float = 0.03
    touch_depth: float = 4.5e-4
    touch_steepest: float | None = None
    min_gap: float = 0.037
    squeeze_depth: float = 0.003
    squeeze_time: float = 0.8
    squeeze_gain: float = 8.0
    yaw_gain: float = 5.0
    yaw_tolerance: float = 0.035
    roll: float = 0.8
    arm_pitch: float = 0.15
    arm_pitch_clearance: float = 0.0015
    roll_close: float = 0.0005
    roll_time: float = 1.0
    arm_slim_roll_time: float | None = 0.6
    arm_slim_radius: float = 0.0073
    lift: float = 0.06
    lift_time: float = 1.0
    arm_big_lift_time: float | None = 1.5
    arm_big_radius: float = 0.0085
    arm_lift_ease: float = 0.4
    arm_big_roll_ease: float = 0.4
    hold_squeeze: float = 0.0025
    hold_depth: float = 0.003
    depth_band: list[float] = field(default_factory=lambda: [0.0015, 0.005])
    band_speed: float = 0.01
    release_depth: float = 2e-4
    lost_time: float = 0.4
    open_time: float = 0.5
    depth_per_intensity: float = DEPTH_PER_INTENSITY
    variability: VariabilityConfig = field(default_factory=VariabilityConfig)
    execution_noise: ExecutionNoiseConfig = field(default_factory=ExecutionNoiseConfig)


@dataclass
class ScriptedConfig:
    """``demonstrator=scripted``: the tactile-reactive expert (the teleoperator)."""

    _target_: str = "tactile_lfd.demos.scripted.ScriptedDemonstrator"
    _convert_: str = "object"
    params: ScriptedParams = field(default_factory=ScriptedParams)


@dataclass
class RandomContactParams:
    """The explorer's random primitives (metres, radians, seconds).

    Attributes:
        moves: ``[low, high]`` primitives per trial.
        move_time: ``[low, high]`` duration of one primitive.
        depth: ``[low, high]`` commanded indentation of a press or poke.
        roll: Largest roll or tilt of a tip.
        slide: Largest slide along the object's axis.
        reach: Largest offset of a target from the object's centre, horizontally.
        one_sided: Chance that a primitive moves one tip only.
        release: Chance of going back to the neutral pose after a primitive.
        variability: Tempo, pauses and tremor (sight errors unused).
    """

    moves: list[int] = field(default_factory=lambda: [3, 6])
    move_time: list[float] = field(default_factory=lambda: [0.4, 0.9])
    depth: list[float] = field(default_factory=lambda: [0.0005, 0.004])
    roll: float = 0.6
    slide: float = 0.015
    reach: float = 0.01
    one_sided: float = 0.3
    release: float = 0.5
    variability: VariabilityConfig = field(default_factory=VariabilityConfig)


@dataclass
class RandomContactConfig:
    """``demonstrator=random_contact``: random pokes, presses, rolls and slides (CAE data)."""

    _target_: str = "tactile_lfd.demos.random_contact.RandomContactDemonstrator"
    _convert_: str = "object"
    params: RandomContactParams = field(default_factory=RandomContactParams)


@dataclass
class ReplayConfig:
    """``demonstrator=replay``: the command stream of a recorded episode, played back.

    ``episode`` is the episode file (``<dataset>/<name>.h5``) to replay.
    """

    _target_: str = "tactile_lfd.demos.replay.ReplayDemonstrator"
    episode: str | None = None


@dataclass
class CollectConfig:
    """The ``collect`` stage: demonstrations and CAE trials recorded in simulation.

    How many, and where, come from the ``data`` group (``num_demos``, ``num_cae_trials``,
    ``demos_dir``, ``cae_trials_dir``, ``compression``).

    Attributes:
        explorer: The CAE trials' demonstrator (``demonstrator@collect.explorer``).
        demo_attempts: Tries per demonstration; a failed try is kept on disk as
            ``failure`` only if every try fails.
        cae_trial_time: Length of one CAE trial, seconds.
        cae_objects: Objects the CAE trials draw from (empty: the whole catalogue).
        record_privileged: Also record ``object_pose`` and the taxel depths (analysis).
        wall_time_limit: Wall-clock seconds one try may run (checked between control
            steps); one that runs longer ends as a failed try (``task_outcome:
            wall_time_limit`` in its episode's ``extra``) and collection goes on; ``null``:
            no limit. Not part of the datasets' fingerprint.
        workers: Episodes recorded in parallel processes.
        progress: Show progress bars (collection, and the preprocessing of its datasets).
    """

    explorer: Any = None
    demo_attempts: int = 3
    cae_trial_time: float = 6.0
    cae_objects: list[str] = field(default_factory=list)
    record_privileged: bool = True
    wall_time_limit: float | None = 600.0
    workers: int = 1
    progress: bool = True


def register_demo_configs(cs: ConfigStore) -> None:
    """Store the ``demonstrator`` option schemas (``<option>_schema``)."""
    cs.store(group="demonstrator", name="scripted_schema", node=ScriptedConfig)
    cs.store(group="demonstrator", name="random_contact_schema", node=RandomContactConfig)
    cs.store(group="demonstrator", name="replay_schema", node=ReplayConfig)
