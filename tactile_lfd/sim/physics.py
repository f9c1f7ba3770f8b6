"""The pinch-grasp scene's physics: named accessors of the tips, the object and the rod.

Poses are world-frame (metres); an end-effector's frame is its TacTip's sensor frame.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import mujoco as mj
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


def _evenly_spaced(ids: np.ndarray, what: str) -> slice:
    """``ids`` as a slice (a view of the arrays, cheaper than fancy indexing).

    The two tips' ids are consecutive on the floating rig and apart on the arms (each tip
    ends its arm's chain of bodies); any two distinct ids, in order, make a slice.
    """
    first, step = int(ids[0]), int(ids[1]) - int(ids[0])
    if step == 0 or not np.array_equal(ids, first + step * np.arange(len(ids))):
        raise ValueError(f"the scene's {what} must be evenly spaced (left, right), got ids {ids}")
    stop = first + step * len(ids)
    return slice(first, stop if stop >= 0 else None, step)


@dataclass
class SubstepTargets:
    """What drives the substeps of one control step (``n`` substeps).

    Attributes:
        positions: ``(n, 2, 3)`` left and right target positions.
        quats: ``(n, 2, 4)`` left and right target quaternions (wxyz).
        pushes: ``(n, 3)`` force on the object's centre of mass, newtons.
        knocker: ``(n, 3)`` positions of the knock-off rod, or ``None`` to leave it alone.
        knocker_quat: ``(4,)`` the rod's orientation (with ``knocker``).
    """

    positions: np.ndarray
    quats: np.ndarray
    pushes: np.ndarray
    knocker: np.ndarray | None = None
    knocker_quat: np.ndarray | None = None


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

    @functools.cached_property
    def _ee_index(self) -> slice:
        return _evenly_spaced(self._ee_bodies, "end-effector bodies")

    @functools.cached_property
    def _mocap_index(self) -> slice:
        return _evenly_spaced(self._mocap_ids, "mocap targets")

    @functools.cached_property
    def _substep_views(self) -> tuple[np.ndarray, ...]:
        """Views of what a substep writes and reads in ``MjData``.

        The tips' mocap targets ``(2, 3)`` and ``(2, 4)``, the force on the object ``(3,)``,
        the tips' ``xpos`` ``(2, 3)`` and ``xquat`` ``(2, 4)``.
        """
        data, mocap, ee = self._raw, self._mocap_index, self._ee_index
        return (
            data.mocap_pos[mocap],
            data.mocap_quat[mocap],
            data.xfrc_applied[self._object_body, :3],
            data.xpos[ee],
            data.xquat[ee],
        )

    def run_substeps(self, targets: SubstepTargets, poses: np.ndarray) -> None:
        """Step the physics once per row of ``targets``, recording the end-effector poses.

        Sensors (the two tactile sensors, half the cost of a step) are evaluated only in the
        last substep, the one an observation reads.

        Args:
            targets: The substeps' targets, pushes and rod positions.
            poses: ``(n, 2, 7)`` output: :meth:`ee_poses` after each substep's ``mj_step``
                (the kinematics of the state it started from, as ``xpos``/``xquat`` are).
        """
        model, data = self.model.ptr, self._raw
        target_pos, target_quat, push, tip_pos, tip_quat = self._substep_views
        n = len(targets.positions)
        positions, quats = np.empty((n, 2, 3)), np.empty((n, 2, 4))
        pushing = bool(targets.pushes.any() or push.any())  # else every write would be 0
        knocker, rod, arms = targets.knocker, self._knocker_mocap, self.arms
        rows = zip(targets.positions, targets.quats, targets.pushes, positions, quats, strict=True)
        opt = model.opt
        flags = opt.disableflags
        opt.disableflags = flags | mj.mjtDisableBit.mjDSBL_SENSOR
        try:
            for index, (position, quat, force, position_out, quat_out) in enumerate(rows):
                if index == n - 1:
                    opt.disableflags = flags
                target_pos[...] = position
                target_quat[...] = quat
                if pushing:
                    push[...] = force
                if knocker is not None:
                    data.mocap_pos[rod] = knocker[index]
                    data.mocap_quat[rod] = targets.knocker_quat
                if arms is None:
                    mj.mj_step(model, data)
                else:  # the controller reads the kinematics and bias force of mj_step1
                    mj.mj_step1(model, data)
                    arms.apply(model, data)
                    mj.mj_step2(model, data)
                position_out[...] = tip_pos
                quat_out[...] = tip_quat
        finally:
            opt.disableflags = flags
        poses[..., :3] = positions
        poses[..., 3:] = quats

    def ee_poses(self) -> np.ndarray:
        """Both end-effectors' (sensor frames') poses, ``(2, 7)`` position + quat (wxyz)."""
        out = np.empty((2, 7))
        self.read_ee_poses(out)
        return out

    def read_ee_poses(self, out: np.ndarray) -> None:
        """Write :meth:`ee_poses` into ``out`` ``(2, 7)`` (the 1 kHz stream's fast path)."""
        out[:, :3] = self._raw.xpos[self._ee_index]
        out[:, 3:] = self._raw.xquat[self._ee_index]

    def drive(self, positions: np.ndarray, quats: np.ndarray, push: np.ndarray) -> None:
        """Set the targets and the push of one substep.

        Args:
            positions: ``(2, 3)`` left and right target positions.
            quats: ``(2, 4)`` left and right target quaternions (wxyz).
            push: ``(3,)`` force on the object's centre of mass, newtons.
        """
        raw = self._raw
        raw.mocap_pos[self._mocap_index] = positions
        raw.mocap_quat[self._mocap_index] = quats
        raw.xfrc_applied[self._object_body, :3] = push

    @functools.cached_property
    def _knocker_mocap(self) -> int:
        return int(self.model.body_mocapid[self.model.name2id("knocker", "body")])

    def camera(self, name: str, width: int, height: int) -> mujoco.Camera:
        """A scene camera for ``width`` x ``height`` images, made once and kept.

        ``render`` makes a new camera (and allocates its ``mjvScene``) every call; a video
        renders two images a frame (the scene and its segmentation), and a kept camera makes
        it faster with the same pixels (``benchmarks/bench_video.py``). A camera is remade
        if the model changed (a reload).

        Args:
            name: The camera's name in the scene.
            width: Image width, pixels.
            height: Image height, pixels.

        Returns:
            The camera: ``render()`` gives ``(height, width, 3)`` uint8,
            ``render(segmentation=True)`` ``(height, width, 2)`` int32.
        """
        key = (name, width, height)
        model, camera = self._cameras.get(key, (None, None))
        if model is not self.model.ptr:
            camera = mujoco.Camera(self, height=height, width=width, camera_id=name)
            self._cameras[key] = (self.model.ptr, camera)
        return camera

    @functools.cached_property
    def _cameras(self) -> dict[tuple[str, int, int], tuple[Any, mujoco.Camera]]:
        """The cameras of :meth:`camera`, with the model each was made for."""
        return {}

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

    def object_position(self) -> np.ndarray:
        """The object's centre, ``(3,)`` (a view of ``xpos``: read, do not keep)."""
        return self._raw.xpos[self._object_body]

    def object_pose(self) -> np.ndarray:
        """The object's pose, ``(7,)`` position + quaternion (wxyz)."""
        body = self._object_body
        return np.concatenate([self._raw.xpos[body], self._raw.xquat[body]])

    @functools.cached_property
    def _object_geom(self) -> int:
        return self.model.name2id("object", "geom")

    @functools.cached_property
    def _object_size(self) -> np.ndarray:
        """A view of the object's ``geom_size`` (the rig's draws change it in place)."""
        return self.model.ptr.geom_size[self._object_geom]

    def object_radius(self) -> float:
        """The cylinder's radius."""
        return float(self._object_size[0])

    table: RigSample | None = None
    """The episode's moved table (``task.uncertainty``), or ``None``: its top is z = 0."""

    arms: Any = None
    """The Panda arms' controller (``robot=panda``: a
    :class:`tactile_lfd.sim.panda.controller.PandaArms`), run in every substep of
    :meth:`run_substeps`, between ``mj_step1`` and ``mj_step2`` (the substep's ``mj_step`` in two);
    ``None``: the floating end-effectors on their welds."""

    def object_lift(self) -> float:
        """Height of the object's centre above its resting height on the table."""
        if self.table is not None:
            return self.table.lift(self._raw.xpos[self._object_body], self.object_radius())
        return float(self._raw.xpos[self._object_body, 2]) - self.object_radius()

    def set_object_pose(self, position: np.ndarray, quat: np.ndarray) -> None:
        """Place the object at rest."""
        self.named.data.qpos["object"] = np.concatenate([position, quat])
        self.named.data.qvel["object"] = 0.0

    def object_contacts(self) -> np.ndarray:
        """Active contacts of the object with the left tip, the right tip and the table.

        Returns:
            ``(3,)`` int counts: left tip's geoms, right tip's geoms, the world body's (the
            table).
        """
        data = self._raw
        if data.ncon == 0:
            return np.zeros(3, dtype=np.intp)
        geom_body, nbody = self._geom_bodies
        bodies = geom_body[data.contact.geom[: data.ncon]]  # (ncon, 2)
        touched = bodies[:, ::-1][bodies == self._object_body]  # the object's partners
        return np.bincount(touched, minlength=nbody)[self._contact_bodies]

    @functools.cached_property
    def _geom_bodies(self) -> tuple[np.ndarray, int]:
        """Every geom's body id ``(ngeom,)``, and the number of bodies."""
        return self.model.ptr.geom_bodyid, self.model.nbody

    @functools.cached_property
    def _contact_bodies(self) -> np.ndarray:
        """Body ids of the left tip, the right tip and the world (the table), ``(3,)``."""
        return np.append(self._ee_bodies, 0)

    def tip_contacts(self, side: str) -> int:
        """Number of contacts between a tip's geoms and the object."""
        return int(self.object_contacts()[SIDES.index(side)])

    def object_on_table(self) -> bool:
        """Whether the object touches the table (a geom of the world body)."""
        return bool(self.object_contacts()[2] > 0)

    @functools.cached_property
    def _linear_velocities(self) -> np.ndarray:
        """A view of every free joint's linear velocity in ``qvel``, ``(bodies, 3)``."""
        return self._raw.qvel.reshape(-1, 6)[:, :3]

    def max_speed(self) -> float:
        """The largest linear speed of any body, m/s (of the object and the tips with arms)."""
        if self.arms is not None:
            tips = self.arms.max_speed(self.model.ptr, self._raw)
            return max(tips, float(np.linalg.norm(self.named.data.qvel["object"][:3])))
        velocities = self._linear_velocities
        # the largest norm: sqrt is monotonic, so taken once, of the largest square
        return float(np.sqrt(np.add.reduce(velocities * velocities, axis=1).max()))
