"""The real rig's uncertainties, drawn once per episode and applied with real physics.

What is drawn (ranges: ``task.uncertainty``, :class:`UncertaintyConfig`; sources in
``docs/TASK.md``), from the task's random state after the initial pose and the pushes, and
only for the components whose range is not zero (so ``task/uncertainty=none`` draws
nothing and gives the nominal task bit for bit):

* the table: its top moved by a height offset and tilted about a horizontal axis through
  ``(0, 0, offset)``; gravity turns with it (a level table under tilted robot frames, so
  a lying cylinder does not roll away); the object is placed on the moved top, and its
  lift (success) is measured along the table's normal from the top
  (:meth:`RigSample.lift`);
* each arm's base-frame calibration error ``E_i`` (a rotation about the arm's base, at
  ``-+arm_base_distance`` on x, and a translation) and its TacTip's mounting offset ``o_i``
  (in the sensor frame): a commanded sensor pose ``c`` is executed at ``E_i(c . o_i)`` in
  the world, and the measured pose is reported back through the inverse, in the arm's
  own believed frame, so each arm is self-consistent while the two disagree in the world;
* the object's diameter, mass and friction and the table's friction, scaled about their
  nominal values: geom size, bounding sphere and box, body mass and inertia, and the
  contact pairs' frictions and time constants are recomputed by the scene's rules
  (:mod:`tactile_lfd.sim.scene`).

No observation carries a drawn value: only the sensors (tactile frames, the measured poses
in each arm's frame) reveal them. ``env.task.rig`` holds the episode's draw for analysis.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from tactile_lfd.sim.objects import ObjectSpec
from tactile_lfd.sim.rotations import quat_multiply, rotvec_to_quat
from tactile_lfd.sim.uncertainty_schema import UncertaintyConfig

LIMITS: dict[str, tuple[float, float]] = {
    "table_height": (0.0, 0.006),
    "table_tilt_deg": (0.0, 2.0),
    "arm_position": (0.0, 0.004),
    "arm_angle_deg": (0.0, 0.4),
    "arm_base_distance": (0.1, 1.0),
    "tip_mount": (0.0, 0.002),
    "object_diameter": (0.0, 0.2),
    "object_mass": (0.0, 0.5),
    "object_friction": (0.0, 0.3),
    "table_friction": (0.0, 0.5),
}
"""The valid range of every scalar key: beyond the upper bounds the expert (which finds the
desk by touch from 12 mm above to 13 mm below its nominal height, and the object within
its opening) or the physics (frictions, masses) cannot be relied on."""


def _rotate(quats: np.ndarray, vectors: np.ndarray) -> np.ndarray:
    """``vectors`` ``(..., 3)`` rotated by unit quaternions ``quats`` ``(..., 4)`` (wxyz)."""
    w, q = quats[..., :1], quats[..., 1:]
    return vectors + 2.0 * np.cross(q, np.cross(q, vectors) + w * vectors)


def _left_product(quat: np.ndarray) -> np.ndarray:
    """``(4, 4)`` matrix ``L`` with ``L @ q == quat * q`` (Hamilton product)."""
    w, x, y, z = quat
    return np.array([[w, -x, -y, -z], [x, w, -z, y], [y, z, w, -x], [z, -y, x, w]])


def _conjugate(quats: np.ndarray) -> np.ndarray:
    return quats * np.array([1.0, -1.0, -1.0, -1.0])


def _rotation_matrix(quat: np.ndarray) -> np.ndarray:
    return np.stack([_rotate(quat, e) for e in np.eye(3)], axis=-1)


def check(cfg: UncertaintyConfig) -> None:
    """Fail on a range outside :data:`LIMITS`, naming the key and its valid range.

    Raises:
        ValueError: ``task.uncertainty.<key>=<value> is out of range; valid: [low, high]``.
    """
    for key, (low, high) in LIMITS.items():
        value = float(getattr(cfg, key))
        if not low <= value <= high:
            raise ValueError(
                f"task.uncertainty.{key}={value:g} is out of range; valid: [{low:g}, {high:g}]"
            )


def as_config(value: Any) -> UncertaintyConfig:
    """``value`` (``None``, a config, a mapping or a config node) as a checked config."""
    if value is None:
        value = UncertaintyConfig()
    elif not isinstance(value, UncertaintyConfig):
        fields = dict(value.items())
        known = {f.name for f in dataclasses.fields(UncertaintyConfig)}
        unknown = set(fields) - known
        if unknown:
            raise ValueError(
                f"task.uncertainty has no keys {sorted(unknown)}; keys: {sorted(known)}"
            )
        value = UncertaintyConfig(**fields)
    check(value)
    return value


@dataclass
class RigSample:
    """One episode's draw (module docstring); every field at its nominal value if not drawn.

    Attributes:
        table_height: The table top's offset, m.
        table_normal: ``(3,)`` its unit normal.
        table_quat: ``(4,)`` the tilt (wxyz).
        arm_quats: ``(2, 4)`` left and right base rotation errors, or ``None``.
        arm_pivots: ``(2, 3)`` the arms' bases (rotation pivots).
        arm_offsets: ``(2, 3)`` their translation errors.
        mounts: ``(2, 3)`` the tips' mounting offsets in the sensor frames.
        object_diameter: Factor on the object's diameter (likewise mass, friction).
        object_mass: Factor on its mass.
        object_friction: Factor on its friction.
        table_friction: Factor on the table's friction.
    """

    table_height: float = 0.0
    table_normal: np.ndarray = dataclasses.field(default_factory=lambda: np.array([0.0, 0, 1]))
    table_quat: np.ndarray = dataclasses.field(default_factory=lambda: np.array([1.0, 0, 0, 0]))
    arm_quats: np.ndarray | None = None
    arm_pivots: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((2, 3)))
    arm_offsets: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((2, 3)))
    mounts: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((2, 3)))
    object_diameter: float = 1.0
    object_mass: float = 1.0
    object_friction: float = 1.0
    table_friction: float = 1.0

    def __post_init__(self) -> None:
        if self.arm_quats is not None:  # row-vector forms: v @ M
            self._matrices = np.stack([_rotation_matrix(q) for q in self.arm_quats])
            self._to_world_rot = self._matrices.transpose(0, 2, 1)
            self._to_world_quat = np.stack([_left_product(q).T for q in self.arm_quats])
            self._to_arm_quat = np.stack(
                [_left_product(_conjugate(q)).T for q in self.arm_quats]
            )
            self._mounted = bool(np.any(self.mounts))
            self._mount_offsets = np.zeros((2, 3))  # the mounts, in the arms' frames

    def _turn_mounts(self, quats: np.ndarray) -> None:
        """The mounting offsets turned by the tips' latest orientation ``quats`` ``(2, 4)``.

        Once per control step: within one the tips turn by at most about 0.01 rad, which
        moves a 0.5 mm offset by 5 um, so every substep uses the step's last orientation.
        """
        for side in range(2):
            mujoco.mju_rotVecQuat(self._mount_offsets[side], self.mounts[side], quats[side])

    # --- the arms -----------------------------------------------------------------------

    @property
    def moves_arms(self) -> bool:
        """Whether commands and measurements pass through the arms' errors."""
        return self.arm_quats is not None

    def to_world(self, positions: np.ndarray, quats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Commanded sensor poses, ``(..., 2, 3)`` and ``(..., 2, 4)``, as executed in the world."""
        if self._mounted:
            self._turn_mounts(quats.reshape(-1, 2, 4)[-1])
            positions = positions + self._mount_offsets
        local = positions - self.arm_pivots
        out = np.empty(positions.shape)
        turned = np.empty(quats.shape)
        for side in range(2):
            out[..., side, :] = local[..., side, :] @ self._to_world_rot[side]
            turned[..., side, :] = quats[..., side, :] @ self._to_world_quat[side]
        out += self.arm_pivots + self.arm_offsets
        return out, turned

    def to_believed(self, poses: np.ndarray) -> np.ndarray:
        """World sensor poses ``(..., 2, 7)`` as each arm measures them (its own frame)."""
        out = np.empty(poses.shape)
        local = poses[..., :3] - self.arm_pivots - self.arm_offsets
        for side in range(2):
            out[..., side, :3] = local[..., side, :] @ self._matrices[side]
            out[..., side, 3:] = poses[..., side, 3:] @ self._to_arm_quat[side]
        out[..., :3] += self.arm_pivots - self._mount_offsets
        return out

    # --- the table ----------------------------------------------------------------------

    def table_top(self, x: float, y: float) -> np.ndarray:
        """The point of the table top above (or below) ``(x, y)``, ``(3,)``."""
        n = self.table_normal
        return np.array([x, y, self.table_height - (n[0] * x + n[1] * y) / n[2]])

    def lift(self, position: np.ndarray, radius: float) -> float:
        """Height of a lying cylinder's centre above its resting height, along the normal."""
        offset = position - np.array([0.0, 0.0, self.table_height])
        return float(np.dot(self.table_normal, offset)) - radius

    def summary(self) -> dict[str, Any]:
        """The draw as JSON-ready numbers (mm, degrees, factors), for traces."""
        tilt = np.degrees(2 * np.arccos(np.clip(self.table_quat[0], -1, 1)))
        out: dict[str, Any] = {
            "table_height_mm": round(self.table_height * 1e3, 2),
            "table_tilt_deg": round(float(tilt), 2),
            "object": [round(v, 3) for v in
                       (self.object_diameter, self.object_mass, self.object_friction)],
            "table_friction": round(self.table_friction, 3),
        }
        if self.arm_quats is not None:
            out["arm_offsets_mm"] = np.round(self.arm_offsets * 1e3, 2).tolist()
            out["mounts_mm"] = np.round(self.mounts * 1e3, 2).tolist()
        return out


class Rig:
    """Draws :class:`RigSample` from a config and applies them to a task's physics.

    Args:
        cfg: The ranges (``None``: no uncertainty).
        obj: The object's nominal spec.
    """

    def __init__(self, cfg: UncertaintyConfig | Any, obj: ObjectSpec) -> None:
        self.cfg = as_config(cfg)
        self.object = obj
        c = self.cfg
        self.enabled = any(getattr(c, key) > 0 for key in LIMITS if key != "arm_base_distance")
        self._nominal: dict[str, Any] | None = None

    def sample(self, random: np.random.RandomState) -> RigSample:
        """One episode's draw; only components with a non-zero range draw numbers."""
        c = self.cfg
        out = RigSample()
        if c.table_height > 0:
            out.table_height = float(random.uniform(-c.table_height, c.table_height))
        if c.table_tilt_deg > 0:
            tilt = np.radians(random.uniform(0.0, c.table_tilt_deg))
            azimuth = random.uniform(-np.pi, np.pi)
            axis = np.array([np.cos(azimuth), np.sin(azimuth), 0.0])
            out.table_quat = rotvec_to_quat(tilt * axis)
            out.table_normal = _rotate(out.table_quat, np.array([0.0, 0.0, 1.0]))
        if c.arm_position > 0 or c.arm_angle_deg > 0 or c.tip_mount > 0:
            angles = np.radians(c.arm_angle_deg) * random.uniform(-1, 1, size=(2, 3))
            out.arm_quats = rotvec_to_quat(angles)
            out.arm_offsets = c.arm_position * random.uniform(-1, 1, size=(2, 3))
            out.mounts = c.tip_mount * random.uniform(-1, 1, size=(2, 3))
            out.arm_pivots = np.array([[-c.arm_base_distance, 0, 0], [c.arm_base_distance, 0, 0]])
            out.__post_init__()
        for key in ("object_diameter", "object_mass", "object_friction", "table_friction"):
            spread = getattr(c, key)
            if spread > 0:
                setattr(out, key, float(1.0 + random.uniform(-spread, spread)))
        return out

    # --- the model ----------------------------------------------------------------------

    def _remember(self, model: Any) -> dict[str, Any]:
        """The compiled model's nominal values of everything :meth:`apply` changes."""
        if self._nominal is None:
            table = model.geom("table").id
            obj = model.geom("object").id
            self._nominal = {
                "table_pos": model.geom_pos[table].copy(),
                "table_quat": model.geom_quat[table].copy(),
                "gravity": model.opt.gravity.copy(),
                "sameframe": int(model.geom_sameframe[table]),
                "object_size": model.geom_size[obj].copy(),
                "object_friction": model.geom_friction[obj].copy(),
                "table_friction": float(model.geom_friction[table][0]),
                "pair_friction": model.pair_friction.copy(),
                "pair_solref": model.pair_solref.copy(),
            }
        return self._nominal

    def apply(self, physics: Any, sample: RigSample) -> None:
        """Set the table, gravity, object and contact pairs of ``physics`` for ``sample``."""
        model = physics.model.ptr
        nominal = self._remember(model)
        table, obj = model.geom("table").id, model.geom("object").id
        half = float(model.geom_size[table][2])
        top = np.array([0.0, 0.0, sample.table_height])
        model.geom_pos[table] = top + _rotate(sample.table_quat, np.array([0.0, 0.0, -half]))
        model.geom_quat[table] = sample.table_quat
        # the compiler marks the level table as sharing the world's orientation, which
        # would make MuJoCo ignore geom_quat: a tilted table needs its own frame
        model.geom_sameframe[table] = 0 if self.cfg.table_tilt_deg > 0 else nominal["sameframe"]
        model.opt.gravity[:] = _rotate(sample.table_quat, nominal["gravity"])
        # the object: size, bounding volumes, mass and inertia (a uniform solid cylinder)
        radius = float(nominal["object_size"][0]) * sample.object_diameter
        half_length = float(nominal["object_size"][1])
        mass = self.object.mass * sample.object_mass
        model.geom_size[obj][0] = radius
        model.geom_rbound[obj] = np.hypot(radius, half_length)
        model.geom_aabb[obj] = [0.0, 0.0, 0.0, radius, radius, half_length]
        body = model.geom_bodyid[obj]
        model.body_mass[body] = mass
        across = mass * (3 * radius**2 + (2 * half_length) ** 2) / 12
        model.body_inertia[body] = [across, across, mass * radius**2 / 2]
        model.body_subtreemass[body] = mass
        friction = self.object.friction * sample.object_friction
        model.geom_friction[obj][0] = friction
        desk = nominal["table_friction"] * sample.table_friction
        model.geom_friction[table][0] = desk
        # the contact pairs, by the scene's rules
        for i in range(model.npair):
            name = model.pair(i).name
            f = nominal["pair_friction"][i].copy()
            tau = float(nominal["pair_solref"][i][0])
            if name.startswith("table_"):
                other = model.pair_geom2[i]
                own = friction if other == obj else float(model.geom_friction[other][0])
                f[:2] = max(desk, own)
                if other == obj and self.object.soft:
                    tau *= np.sqrt(sample.object_mass)
            elif name.endswith("_object"):
                f[:2] *= np.sqrt(sample.object_friction)
                tip = float(model.body_mass[model.geom_bodyid[model.pair_geom1[i]]])
                nominal_reduced = tip * self.object.mass / (tip + self.object.mass)
                tau *= np.sqrt(tip * mass / (tip + mass) / nominal_reduced)
            model.pair_friction[i] = f
            model.pair_solref[i][0] = tau

    def place(self, sample: RigSample, x: float, y: float, yaw_quat: np.ndarray,
              radius: float) -> tuple[np.ndarray, np.ndarray]:
        """The resting pose of the lying object at ``(x, y)``: on the moved, tilted top."""
        position = sample.table_top(x, y) + radius * sample.table_normal
        return position, quat_multiply(sample.table_quat, yaw_quat)

