"""The Franka Emika Panda's published kinematics, limits and inertial parameters.

Sources (``docs/ROBOT.md`` gives the full references):

* kinematics and limits: Franka Emika, *Franka Control Interface (FCI) documentation*,
  "Robot and interface specifications" (https://frankaemika.github.io/docs/control_parameters.html):
  the modified (Craig) Denavit-Hartenberg table, the joint position, velocity and torque
  limits;
* inertial parameters: C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca,
  "Dynamic identification of the Franka Emika Panda robot with retrieval of feasible
  parameters using penalty-based optimization", IEEE Robotics and Automation Letters
  4(4):4147-4154, 2019: masses, centres of mass and inertia tensors (about the centre of
  mass, in the DH link frames), as the authors publish them.

Link ``i``'s frame is DH frame ``i``: joint ``i`` turns about its z axis, and frame ``i`` is
frame ``i - 1`` moved by ``Rx(alpha) Tx(a) Rz(theta) Tz(d)`` (row ``i`` of :data:`DH`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

DH: tuple[tuple[float, float, float], ...] = (
    # (a, d, alpha) of joints 1..7, then the flange (a fixed frame, theta = 0)
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -np.pi / 2),
    (0.0, 0.316, np.pi / 2),
    (0.0825, 0.0, np.pi / 2),
    (-0.0825, 0.384, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.088, 0.0, np.pi / 2),
    (0.0, 0.107, 0.0),
)
"""FCI's DH table: ``(a, d, alpha)`` per row, metres and radians; the last row is the flange."""

Q_MIN = np.array([-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973])
Q_MAX = np.array([2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
"""Joint position limits (rad), FCI."""
DQ_MAX = np.array([2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100])
"""Joint velocity limits (rad/s), FCI."""
TAU_MAX = np.array([87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0])
"""Joint torque limits (N m), FCI."""


@dataclass(frozen=True)
class Inertial:
    """One link's inertial parameters in its DH frame (Gaz et al. 2019).

    Attributes:
        mass: kg.
        com: ``(3,)`` centre of mass, m.
        inertia: ``(6,)`` ``ixx, iyy, izz, ixy, ixz, iyz`` about the centre of mass, kg m^2
            (MuJoCo's ``fullinertia`` order).
    """

    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, float, float, float, float, float]


LINKS: tuple[Inertial, ...] = (
    Inertial(4.970684, (3.875e-3, 2.081e-3, -4.762e-2),
             (7.0337e-1, 7.0661e-1, 9.117e-3, -1.39e-4, 6.772e-3, 1.9169e-2)),
    Inertial(0.646926, (-3.141e-3, -2.872e-2, 3.495e-3),
             (7.962e-3, 2.811e-2, 2.5995e-2, -3.925e-3, 1.0254e-2, 7.04e-4)),
    Inertial(3.228604, (2.7518e-2, 3.9252e-2, -6.6502e-2),
             (3.7242e-2, 3.6155e-2, 1.083e-2, -4.761e-3, -1.1396e-2, -1.2805e-2)),
    Inertial(3.587895, (-5.317e-2, 1.04419e-1, 2.7454e-2),
             (2.5853e-2, 1.9552e-2, 2.8323e-2, 7.796e-3, -1.332e-3, 8.641e-3)),
    Inertial(1.225946, (-1.1953e-2, 4.1065e-2, -3.8437e-2),
             (3.5549e-2, 2.9474e-2, 8.627e-3, -2.117e-3, -4.037e-3, 2.29e-4)),
    Inertial(1.666555, (6.0149e-2, -1.4117e-2, -1.0517e-2),
             (1.964e-3, 4.354e-3, 5.433e-3, 1.09e-4, -1.158e-3, 3.41e-4)),
    Inertial(0.735522, (1.0517e-2, -4.252e-3, 6.1597e-2),
             (1.2516e-2, 1.0027e-2, 4.815e-3, -4.28e-4, -1.196e-3, -7.41e-4)),
)
"""Links 1..7 (Gaz et al. 2019, the identified feasible set)."""

ARMATURE = 0.1
"""Reflected rotor inertia of every joint (kg m^2): a judgement (not published by Franka),
of the order of a ~1e-5 kg m^2 rotor behind a ~100:1 gear."""

CAPSULES: tuple[tuple[tuple[float, ...], float], ...] = (
    # (fromto in the link's frame, radius) of the links' collision primitives, links 1..7
    ((0.0, 0.0, -0.19, 0.0, 0.0, -0.05), 0.06),
    ((0.0, 0.0, 0.0, 0.0, -0.2, 0.0), 0.06),
    ((0.0, 0.0, -0.12, 0.0825, 0.0, 0.0), 0.055),
    ((0.0, 0.0, -0.05, -0.0825, 0.12, 0.0), 0.055),
    ((0.0, 0.0, -0.28, 0.0, 0.06, -0.1), 0.05),
    ((0.0, 0.0, -0.04, 0.088, 0.0, 0.0), 0.05),
    ((0.0, 0.0, -0.02, 0.0, 0.0, 0.09), 0.045),
)
"""A judgement: capsules that cover the links' published outline (FCI's dimension drawing)
to about a centimetre; the base (link 0) is a cylinder of :data:`BASE_RADIUS`."""
BASE_RADIUS = 0.07
BASE_HEIGHT = 0.14
BRACKET_MASS = 0.05
"""The TacTip's mounting bracket on the flange (kg): a judgement (a 3 mm aluminium plate)."""


def link_placement(a: float, d: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and quaternion (wxyz) of frame ``i`` in frame ``i - 1`` at ``theta = 0``."""
    position = np.array([a, -d * np.sin(alpha), d * np.cos(alpha)])
    quat = np.array([np.cos(alpha / 2), np.sin(alpha / 2), 0.0, 0.0])
    return position, quat
