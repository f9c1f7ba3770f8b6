"""The pinch-grasp scene's physics: named accessors of the tips, the object and the rod.

Poses are world-frame (metres); an end-effector's frame is its TacTip's sensor frame.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from dm_control import mujoco

from tactile_lfd.sim.rotations import quat_to_rotvec, rotvec_to_quat
from tactile_lfd.sim.scene import SIDES
from tactile_lfd.sim.uncertainty import RigSample

POSE_DIM = 6
"""One end-effector's pose in the action's layout: position (3) and rotation vector (3)."""


def poses_to_vector(poses: np.ndarray) -> np.ndarray:
    """Poses ``(..., 2, 7)`` (position + quaternion) in the action's layout ``(..., 12)``."""
    rotvecs = quat_to_rotvec(poses[..., 3:])
    return np.concatenate([poses[..., :3], rotvecs], axis=-1).reshape(*poses.shape[:-2], -1)


class Physics(mujoco.Physics):
    """The scene's physics with named accessors (world frame, metres).

    An end-effector's frame is its TacTip's sensor frame: origin at the dome's centre, +z
    through the apex.

    Poses are read from the kinematics of the last ``mj_step``/``mj_forward`` (``xpos``,
    ``xquat``), consistent with the contacts and the tactile sensors of the same instant.
    """

    @functools.cached_property
    def _ee_bodies(self) -> np.ndarray:
        """Body ids of the left and right end-effectors, ``(2,)``."""
        return np.array([self.model.name2id(f"{side}_ee", "body") for side in SIDES])

    @functools.cached_property
    def _mocap_ids(self) -> np.ndarray:
        """Mocap indices of the left and right targets, ``(2,)``."""
        bodies = [self.model.name2id(f"{side}_target", "body") for side in SIDES]
        return self.model.body_mocapid[bodies]

    @functools.cached_property
    def _object_body(self) -> int:
        return self.model.name2id("object", "body")

    @functools.cached_property
    def _raw(self) -> Any:
        """The ``mujoco.MjData`` behind ``self.data``: its arrays are cheaper to reach."""
        return self.data.ptr

    def ee_poses(self) -> np.ndarray:
        """Both end-effectors' (sensor frames') poses, ``(2, 7)`` position + quat (wxyz)."""
        out = np.empty((2, 7))
        self.read_ee_poses(out)
        return out

    def read_ee_poses(self, out: np.ndarray) -> None:
        """Write :meth:`ee_poses` into ``out`` ``(2, 7)`` (the 1 kHz stream's fast path)."""
        out[:, :3] = self._raw.xpos[self._ee_bodies]
        out[:, 3:] = self._raw.xquat[self._ee_bodies]

    def drive(self, positions: np.ndarray, quats: np.ndarray, push: np.ndarray) -> None:
        """Set the targets and the push of one substep.

        Args:
            positions: ``(2, 3)`` left and right target positions.
            quats: ``(2, 4)`` left and right target quaternions (wxyz).
            push: ``(3,)`` force on the object's centre of mass, newtons.
        """
        raw = self._raw
        raw.mocap_pos[self._mocap_ids] = positions
        raw.mocap_quat[self._mocap_ids] = quats
        raw.xfrc_applied[self._object_body, :3] = push
        if self.arms is not None:
            self.arms.apply(self.model.ptr, raw)

    @functools.cached_property
    def _knocker_mocap(self) -> int:
        return int(self.model.body_mocapid[self.model.name2id("knocker", "body")])

    def drive_knocker(self, position: np.ndarray, quat: np.ndarray) -> None:
        """Move the knock-off rod (:mod:`tactile_lfd.sim.knock_off`) to ``position`` ``(3,)``."""
        self._raw.mocap_pos[self._knocker_mocap] = position
        self._raw.mocap_quat[self._knocker_mocap] = quat

    def ee_pose(self, side: str) -> np.ndarray:
        """One end-effector's pose, ``(7,)`` position + quaternion (wxyz)."""
        return self.ee_poses()[SIDES.index(side)]

    def proprio(self) -> np.ndarray:
        """Measured poses in the action's layout, ``(12,)``: ``[p_l, r_l, p_r, r_r]``."""
        return poses_to_vector(self.ee_poses())

    def place_end_effectors(self, pose: np.ndarray) -> None:
        """Put both end-effectors and their targets at rest at ``pose`` ``(12,)``."""
        pose = np.asarray(pose, dtype=float).reshape(2, POSE_DIM)
        quats = rotvec_to_quat(pose[:, 3:])
        self.drive(pose[:, :3], quats, np.zeros(3))
        if self.arms is not None:
            self.arms.place(self.model.ptr, self._raw, pose[:, :3], quats)
            return
        for i, side in enumerate(SIDES):
            self.named.data.qpos[f"{side}_ee"] = np.concatenate([pose[i, :3], quats[i]])
            self.named.data.qvel[f"{side}_ee"] = 0.0

    def object_pose(self) -> np.ndarray:
        """The object's pose, ``(7,)`` position + quaternion (wxyz)."""
        body = self._object_body
        return np.concatenate([self.data.xpos[body], self.data.xquat[body]])

    def object_radius(self) -> float:
        """The cylinder's radius."""
        return float(self.named.model.geom_size["object"][0])

    table: RigSample | None = None
    """The episode's moved table (``task.uncertainty``), or ``None``: its top is z = 0."""

    arms: Any = None
    """The Panda arms' controller (``robot=panda``: a
    :class:`tactile_lfd.sim.panda.controller.PandaArms`), run at every :meth:`drive`;
    ``None``: the floating end-effectors on their welds."""

    def object_lift(self) -> float:
        """Height of the object's centre above its resting height on the table."""
        if self.table is not None:
            return self.table.lift(self.data.xpos[self._object_body], self.object_radius())
        return float(self.data.xpos[self._object_body, 2]) - self.object_radius()

    def set_object_pose(self, position: np.ndarray, quat: np.ndarray) -> None:
        """Place the object at rest."""
        self.named.data.qpos["object"] = np.concatenate([position, quat])
        self.named.data.qvel["object"] = 0.0

    def _object_contacts_with(self, body: int) -> int:
        """Number of active contacts between the object and ``body``."""
        bodies = self.model.geom_bodyid[self.data.contact.geom[: self.data.ncon]]
        pair = np.sort(bodies, axis=1) == sorted((body, self._object_body))
        return int(np.sum(np.all(pair, axis=1)))

    def tip_contacts(self, side: str) -> int:
        """Number of contacts between a tip's geoms and the object."""
        return self._object_contacts_with(int(self._ee_bodies[SIDES.index(side)]))

    def object_on_table(self) -> bool:
        """Whether the object touches the table (a geom of the world body)."""
        return self._object_contacts_with(0) > 0

    def max_speed(self) -> float:
        """The largest linear speed of any body, m/s (of the object and the tips with arms)."""
        if self.arms is not None:
            tips = self.arms.max_speed(self.model.ptr, self._raw)
            return max(tips, float(np.linalg.norm(self.named.data.qvel["object"][:3])))
        velocities = self.data.qvel.reshape(-1, 6)[:, :3]
        return float(np.max(np.linalg.norm(velocities, axis=1)))
