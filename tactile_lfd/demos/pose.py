"""The two tips' command in grasp coordinates, and the world-frame geometry around it.

A pinch is described about a *grasp frame*: a centre on the desk and a yaw; the tips sit
on its closing axis ``e = (cos yaw, sin yaw, 0)``, the left one ``left`` metres behind the
centre, the right one ``right`` metres ahead, both at height ``z``, each turned by ``roll``
about the grasp axis ``a = (-sin yaw, cos yaw, 0)`` in opposite senses (left by ``-roll``,
right by ``+roll``: both contacts move up, the paper's roll-and-lift).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from tactile_lfd.sim.physics import POSE_DIM, poses_to_vector
from tactile_lfd.sim.rotations import quat_multiply, rotvec_to_quat

SIDES = ("left", "right")


def rotate(quat: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``vector`` ``(3,)`` rotated by the unit quaternion ``quat`` ``(4,)`` (wxyz)."""
    w, q = quat[0], quat[1:]
    return vector + 2.0 * np.cross(q, np.cross(q, vector) + w * vector)


def side_poses(action: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(2, 3)`` and quaternions ``(2, 4)`` of a ``(12,)`` pose vector."""
    poses = np.asarray(action, dtype=float).reshape(2, POSE_DIM)
    return poses[:, :3], rotvec_to_quat(poses[:, 3:])


@dataclass(frozen=True)
class GraspCommand:
    """Both tips' command in grasp coordinates (metres, radians).

    Attributes:
        centre: ``(2,)`` x, y of the grasp frame's centre.
        yaw: The closing axis' angle from world +x.
        left: Distance of the left tip's centre behind the centre along the closing axis.
        right: Distance of the right tip's centre ahead of the centre.
        z: Height of both tip centres.
        roll: Opposite turn of the tips about the grasp axis.
    """

    centre: np.ndarray
    yaw: float
    left: float
    right: float
    z: float
    roll: float = 0.0

    @property
    def closing_axis(self) -> np.ndarray:
        """``(3,)`` unit vector from the left tip towards the right one."""
        return np.array([np.cos(self.yaw), np.sin(self.yaw), 0.0])

    @property
    def grasp_axis(self) -> np.ndarray:
        """``(3,)`` unit vector of the pinched cylinder's axis (horizontal, across ``e``)."""
        return np.array([-np.sin(self.yaw), np.cos(self.yaw), 0.0])

    def with_offset(self, side: str, distance: float) -> GraspCommand:
        """This command with one side's distance from the centre replaced."""
        return replace(self, **{side: distance})

    def to_action(self, home_quats: np.ndarray) -> np.ndarray:
        """The ``(12,)`` action: ``[p_l, r_l, p_r, r_r]`` in the world frame.

        Args:
            home_quats: ``(2, 4)`` the tips' orientations at yaw 0 and roll 0 (wxyz).
        """
        centre = np.array([*self.centre, self.z])
        positions = centre + np.outer([-self.left, self.right], self.closing_axis)
        yaw = rotvec_to_quat(np.array([0.0, 0.0, self.yaw]))
        turns = rotvec_to_quat(np.outer([-self.roll, self.roll], self.grasp_axis))
        quats = quat_multiply(turns, quat_multiply(np.broadcast_to(yaw, (2, 4)), home_quats))
        return poses_to_vector(np.concatenate([positions, quats], axis=1))
