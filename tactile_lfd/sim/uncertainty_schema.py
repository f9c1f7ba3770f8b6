"""Typed schema of ``task.uncertainty``: what the real rig does not know exactly.

Values live in ``conf/task/uncertainty/{rig,none}.yaml`` (``task/uncertainty=none`` on the
command line gives the task without them); the sources of the ``rig`` ranges are in
``docs/TASK.md``. Every range is a half-width about the nominal value (a draw is uniform
in ``[-a, a]``), except ``table_tilt_deg`` (the tilt is uniform in ``[0, a]`` about an
axis of uniformly drawn direction).
Relative ranges (``object_*``, ``table_friction``) are fractions of the nominal value.
A draw happens once per episode, from the task's random state, and is visible to no agent
except through the sensors (:mod:`tactile_lfd.sim.uncertainty`).

Units: metres, degrees where a name says ``_deg``.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class UncertaintyConfig:
    """Per-episode errors of the rig (module docstring); zeros: the nominal task.

    Attributes:
        name: The option's name (``rig``, ``none``).
        table_height: Half-range of the table top's height offset in the robots' frame.
        table_tilt_deg: Largest tilt of the table top against the robots' frame (gravity
            stays normal to the table: a level table under tilted robot frames).
        arm_position: Half-range of each arm's base-frame translation error, per axis.
        arm_angle_deg: Half-range of each arm's base-frame rotation error, per axis.
        arm_base_distance: Distance of each arm's base from the workspace centre along x
            (the pivot of its rotation error).
        tip_mount: Half-range of each TacTip's mounting offset on its flange, per axis of
            the sensor frame.
        object_diameter: Relative half-range of the object's diameter.
        object_mass: Relative half-range of the object's mass.
        object_friction: Relative half-range of the object's friction coefficient.
        table_friction: Relative half-range of the table's friction coefficient.
    """

    name: str = "none"
    table_height: float = 0.0
    table_tilt_deg: float = 0.0
    arm_position: float = 0.0
    arm_angle_deg: float = 0.0
    arm_base_distance: float = 0.4
    tip_mount: float = 0.0
    object_diameter: float = 0.0
    object_mass: float = 0.0
    object_friction: float = 0.0
    table_friction: float = 0.0
