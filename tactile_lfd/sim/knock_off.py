"""The re-grasp trials' knock-off: a rod that pushes the held object down out of the pinch.

The paper's knock-off "severely pushed the object away to break its static equilibrium, and
the object dropped down between two end-effectors again". A force on the object cannot do
that here: the pinch of two soft domes holds the 8 g vial against a push ramped up to
10 N (``docs/TASK.md``), and a harder impact throws it out of reach. A hand does not push
with a set force; it moves until the object gives. So the knock-off is a kinematic
(mocap) rod, ``scene.KNOCKER_RADIUS`` thick, that touches only the object (one contact
pair):

1. ``onset`` seconds after the first hold it appears ``APPROACH`` above the object's top,
   parallel to the object's axis;
2. it moves straight down at ``speed`` until its underside is ``clearance`` above the
   object's resting top: the object, pushed out of the pinch below the tips, lies on the
   desk between them. A rod parallel to a held object that is tilted in the pinch drops
   its lower end ``rod_half_length * sin(tilt)`` below its centre; it stops early enough
   that its lowest point stays at least ``clearance / 2`` above the resting top (above a
   tilt of 2.3 degrees, for the 5 cm rod), so it does not strike the object lying on the
   desk (at 16 degrees, traced on the arms, the lower end reached 5 mm into the resting
   vial and sent it rolling out of the workspace at 0.37 m/s; ``docs/TASK.md``);
3. it goes back up at the same speed and is parked out of the scene (``PARK``).

Success on a re-grasp trial needs a hold of ``hold_duration`` after the rod has gone.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tactile_lfd.sim.rotations import quat_multiply

APPROACH = 0.004
"""Gap (m) between the rod's underside and the object's top when the rod appears."""
PARK = np.array([0.0, 0.0, 1.0])
"""Where the rod waits (m, world frame): far above the scene and out of every camera."""
CYLINDER_AXIS = np.array([np.sqrt(0.5), np.sqrt(0.5), 0.0, 0.0])
"""The object geom's orientation in its body (``pinch_grasp.xml``): the rod's, in the object's."""


@dataclass(frozen=True)
class Stroke:
    """One knock-off's path: down from ``top`` to ``bottom`` and back (world frame, m).

    Attributes:
        start: Episode time (s) at which the rod appears at ``top``.
        top: ``(3,)`` the rod's centre when it appears.
        depth: How far it goes down, m.
        speed: m/s, down and up.
        quat: ``(4,)`` the rod's orientation (its axis along the object's).
    """

    start: float
    top: np.ndarray
    depth: float
    speed: float
    quat: np.ndarray

    @property
    def end(self) -> float:
        """Episode time at which the rod is back at ``top`` (and parked)."""
        return self.start + 2.0 * self.depth / self.speed

    def positions(self, times: np.ndarray) -> np.ndarray:
        """The rod's centre ``(n, 3)`` at ``times`` ``(n,)``; :data:`PARK` outside the stroke."""
        travel = np.clip((np.asarray(times) - self.start) * self.speed, 0.0, 2.0 * self.depth)
        down = np.minimum(travel, 2.0 * self.depth - travel)
        out = self.top - down[:, None] * np.array([0.0, 0.0, 1.0])
        outside = (times < self.start) | (times >= self.end)
        out[outside] = PARK
        return out


def plan_stroke(
    start: float,
    object_position: np.ndarray,
    object_quat: np.ndarray,
    lift: float,
    radius: float,
    rod_radius: float,
    rod_half_length: float,
    speed: float,
    clearance: float,
) -> Stroke:
    """The stroke of a knock-off that starts now, above the held object.

    Args:
        start: Episode time, s.
        object_position: ``(3,)`` the object's centre.
        object_quat: ``(4,)`` its body's orientation (wxyz).
        lift: Its centre's height above its resting height, m.
        radius: Its radius, m.
        rod_radius: The rod's radius, m.
        rod_half_length: Half the length of the rod's cylinder (between its caps), m.
        speed: m/s.
        clearance: Gap (m) left between the rod and the resting object's top at the bottom.

    Returns:
        The stroke.
    """
    top = np.asarray(object_position, dtype=float) + [0.0, 0.0, radius + rod_radius + APPROACH]
    quat = quat_multiply(np.asarray(object_quat, dtype=float), CYLINDER_AXIS)
    _, x, y, _ = quat / np.linalg.norm(quat)
    drop = rod_half_length * abs(1.0 - 2.0 * (x * x + y * y))  # its ends lie this far lower
    depth = max(lift + APPROACH - clearance - max(drop - clearance / 2, 0.0), 0.0)
    return Stroke(start=start, top=top, depth=depth, speed=speed, quat=quat)
