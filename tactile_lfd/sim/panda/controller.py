"""The Panda arms' Cartesian impedance controller, inverse kinematics and faults.

Control law, per arm and physics step (as ``franka_example_controllers``'
``cartesian_impedance_example_controller``, on the TacTip's sensor frame)::

    e   = [p_d - p, log(R_d R^T)]          (world frame, clipped to max_*_error)
    F   = K e - D J dq                     (K, D: diag(translational, rotational))
    tau = J^T F + (I - J^T J^T+) (k_n (q_rest - q) - d_n dq) + c(q, dq) + g(q)

``c + g`` is MuJoCo's bias force (Coriolis, centrifugal and gravity, ``qfrc_bias`` of the
step's state, as ``mj_step1`` left it): the real arm compensates gravity itself and the
example adds Coriolis.
Torques go to one motor per joint whose ``ctrlrange`` is FCI's torque limit.

Faults (:meth:`PandaArms.fault`), checked every control step: a joint within
``joint_limit_margin`` of a position limit or faster than its velocity limit is
``joint_limit`` (the real arm's reflexes stop it); the Jacobian's smallest singular value
below ``min_singular_value`` is ``singularity``.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np

from tactile_lfd.sim.panda import spec
from tactile_lfd.sim.scene import SIDES

ROTATION_LENGTH = 0.1
"""Metres per radian of the Jacobian's rotation rows in the singular-value test."""
HOMES_KEPT = 8
"""Home poses whose joint solutions :meth:`PandaArms.place` keeps (each episode of a rig
with arm errors draws its own)."""
STABILITY_BOUND = 2.0
"""The largest allowed ``eig(M^-1 (h^2 K_q + 2 h D_q))``; the semi-implicit Euler step of
a damped spring is stable below 4 (:func:`check_stability`), half of it leaves a margin."""


class PandaArms:
    """Both arms' controller, on a compiled :mod:`.mjcf` scene.

    Args:
        model: The compiled ``mujoco.MjModel``.
        arm: ``robot.arm`` (:class:`tactile_lfd.sim.schema.ArmConfig`).

    Attributes:
        rest: ``(2, 7)`` the nullspace's rest posture (the home pose's joints, once placed).
        detail: What the last fault was, in words (``None``: none).
    """

    def __init__(self, model: Any, arm: Any) -> None:
        self.cfg = arm
        joints = [[model.joint(f"{s}_joint{i}").id for i in range(1, 8)] for s in SIDES]
        # each arm's joints are a chain: its dofs are consecutive (a slice of the Jacobian)
        self.qadr = np.array([[model.jnt_qposadr[j] for j in row] for row in joints])
        self.dadr = np.array([[model.jnt_dofadr[j] for j in row] for row in joints])
        self.actuators = np.array([[model.actuator(f"{s}_joint{i}").id for i in range(1, 8)]
                                   for s in SIDES])
        self._q = _span(self.qadr)
        self._dq = _span(self.dadr)
        self._ctrl = _span(self.actuators)
        self.bodies = [model.body(f"{s}_ee").id for s in SIDES]
        self.mocap = [model.body_mocapid[model.body(f"{s}_target").id] for s in SIDES]
        gains = [[arm.translational_stiffness, arm.rotational_stiffness],
                 [arm.translational_damping, arm.rotational_damping]]
        # (6, 1) each: they multiply the pose error and the twist as columns
        self.stiffness, self.damping = np.repeat(gains, 3, axis=1)[..., None]
        seed = np.asarray(arm.rest_posture, dtype=float)
        self.seed = np.stack([seed, seed])
        self.rest = self.seed.copy()
        self.detail: str | None = None
        # preallocated, vectors as columns (2, n, 1): apply runs at the physics rate, where
        # numpy's temporaries and Python's indexing, not the arithmetic, are the cost
        self._jac = np.zeros((2, 6, model.nv))
        self._jac_rows = [(side[:3], side[3:]) for side in self._jac]
        # flat indices of each arm's 6 x 7 block of its full Jacobian (one ndarray.take)
        rows = np.arange(2)[:, None, None] * 6 + np.arange(6)[None, :, None]
        self._arm_index = rows * model.nv + self.dadr[:, None, :]
        self._arm_jac = np.zeros((2, 6, 7))
        self._arm_jac_t = self._arm_jac.transpose(0, 2, 1)
        self._error = np.zeros((2, 6))
        self._rotation_errors = list(self._error[:, 3:])
        limits = (arm.max_position_error, arm.max_rotation_error)
        self._clipped = list(zip(self._error.reshape(4, 3), limits * 2, strict=True))
        self._conjugate = np.zeros(4)
        self._turn = np.zeros(4)
        self._regulariser = 1e-6 * np.eye(6)
        self._gram = np.zeros((2, 6, 6))
        self._twist = np.zeros((2, 6, 1))
        self._wrench = np.zeros((2, 6, 1))
        self._posture = np.zeros((2, 7, 1))
        self._moment = np.zeros((2, 6, 1))
        self._solved = np.zeros((2, 6, 1))
        # per arm: (J J^T + eps I, J posture, their solution), 6 x 6, (6,), (6,)
        self._cholesky = list(zip(self._gram, self._moment[..., 0], self._solved[..., 0],
                                  strict=True))
        self._tau = np.zeros((2, 7, 1))
        self._data: Any = None
        self._homes: dict[bytes, np.ndarray] = {}

    # --- kinematics ---------------------------------------------------------------------

    def _kinematics(self, model: Any, data: Any) -> None:
        """Positions and Jacobians at the current joints (not the last step's)."""
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        self._jacobians(model, data)

    def _jacobians(self, model: Any, data: Any) -> None:
        """The sensor frames' Jacobians, of the kinematics in ``data``."""
        for body, (jacp, jacr) in zip(self.bodies, self._jac_rows, strict=True):
            mujoco.mj_jacBody(model, data, jacp, jacr, body)
        self._jac.take(self._arm_index, out=self._arm_jac)

    def _bind(self, data: Any) -> None:
        """Views of what :meth:`apply` reads and writes in ``data`` (once per ``MjData``)."""
        self._data = data
        self._views = (
            data.qpos[self._q].reshape(2, 7, 1),
            data.qvel[self._dq].reshape(2, 7, 1),
            data.qfrc_bias[self._dq].reshape(2, 7, 1),
            data.ctrl[self._ctrl].reshape(2, 7, 1),
            data.mocap_pos[_pair(self.mocap)],
            data.mocap_quat[_pair(self.mocap)],
            data.xpos[_pair(self.bodies)],
            data.xquat[_pair(self.bodies)],
        )

    def jacobians(self) -> np.ndarray:
        """``(2, 6, 7)`` the arms' sensor-frame Jacobians of the last :meth:`apply`."""
        return self._arm_jac

    def _errors(self, positions: np.ndarray, quats: np.ndarray, tip_positions: np.ndarray,
                tip_quats: np.ndarray) -> np.ndarray:
        """``(2, 6)`` pose errors towards the targets, world frame (rotation vectors).

        Args:
            positions: ``(2, 3)`` target positions.
            quats: ``(2, 4)`` target quaternions (wxyz).
            tip_positions: ``(2, 3)`` the sensor frames' positions (``xpos``).
            tip_quats: ``(2, 4)`` the sensor frames' quaternions (``xquat``).
        """
        error, conjugate, turn = self._error, self._conjugate, self._turn
        np.subtract(positions, tip_positions, out=error[:, :3])
        for tip, quat, rotation in zip(tip_quats, quats, self._rotation_errors, strict=True):
            mujoco.mju_negQuat(conjugate, tip)
            mujoco.mju_mulQuat(turn, quat, conjugate)
            if turn[0] < 0:  # the shorter way round
                turn *= -1.0
            mujoco.mju_quat2Vel(rotation, turn, 1.0)
        return error

    # --- control ------------------------------------------------------------------------

    def apply(self, model: Any, data: Any) -> None:
        """Set the motors' torques for the step about to run, towards the mocap targets.

        Call it between ``mujoco.mj_step1`` and ``mujoco.mj_step2``: it reads the kinematics
        and the bias force (``qfrc_bias``) of the state the step starts from.
        """
        if data is not self._data:
            self._bind(data)
        q, dq, bias, ctrl, *poses = self._views
        self._jacobians(model, data)
        self._errors(*poses)
        for row, limit in self._clipped:  # each error's position and rotation part
            if (norm := mujoco.mju_norm3(row)) > limit:
                row *= limit / norm
        jac, jac_t, cfg = self._arm_jac, self._arm_jac_t, self.cfg
        twist, wrench, posture, tau = self._twist, self._wrench, self._posture, self._tau
        np.matmul(jac, dq, out=twist)
        np.multiply(self.stiffness, self._error[..., None], out=wrench)  # K e - D J dq
        wrench -= np.multiply(self.damping, twist, out=twist)
        np.subtract(self.rest[..., None], q, out=posture)  # k_n (q_rest - q) - d_n dq
        posture *= cfg.nullspace_stiffness
        posture -= np.multiply(cfg.nullspace_damping, dq, out=tau)  # tau: scratch
        np.matmul(jac, jac_t, out=self._gram)
        self._gram += self._regulariser
        np.matmul(jac, posture, out=self._moment)
        for gram, moment, solved in self._cholesky:  # (J J^T)^-1 J posture: 6 x 6, pos. def.
            mujoco.mju_cholFactor(gram, 0.0)
            mujoco.mju_cholSolve(solved, gram, moment)
        wrench -= self._solved
        np.matmul(jac_t, wrench, out=tau)
        tau += posture
        np.add(tau, bias, out=ctrl)

    # --- placement ----------------------------------------------------------------------

    def place(self, model: Any, data: Any, positions: np.ndarray, quats: np.ndarray) -> None:
        """Put both arms at rest with their sensor frames at ``positions``/``quats`` ``(2, .)``.

        Raises:
            ValueError: If a pose is out of the arms' reach (no joint solution within the
                limits).
        """
        key = np.concatenate([positions, quats], axis=-1).tobytes()
        if key not in self._homes:
            if len(self._homes) >= HOMES_KEPT:  # drawn homes (task.uncertainty) come and go
                self._homes.clear()
            self._homes[key] = self.solve(model, data, positions, quats)
        q = self._homes[key]
        data.qpos[self.qadr] = q
        data.qvel[self.dadr] = 0.0
        data.ctrl[self.actuators] = 0.0
        self.rest = q.copy()
        self._kinematics(model, data)

    def solve(self, model: Any, data: Any, positions: np.ndarray, quats: np.ndarray,
              iterations: int = 1000, tolerance: float = 1e-9) -> np.ndarray:
        """Joints ``(2, 7)`` that put the sensor frames at the poses.

        Damped least squares from :attr:`seed`, steps of at most 0.2 rad, within the limits.
        """
        q = self.seed.copy()
        for _ in range(iterations):
            data.qpos[self.qadr] = q
            self._kinematics(model, data)
            error = self._errors(positions, quats, data.xpos[self.bodies],
                                 data.xquat[self.bodies])
            if np.max(np.abs(error)) < tolerance:
                return q
            jac = self.jacobians()
            gram = jac @ jac.transpose(0, 2, 1) + 1e-4 * np.eye(6)
            step = np.einsum("sji,sj->si", jac, np.linalg.solve(gram, error[..., None])[..., 0])
            step *= np.minimum(1.0, 0.2 / np.abs(step).max(axis=1, keepdims=True))
            q = np.clip(q + step, spec.Q_MIN, spec.Q_MAX)
        worst = float(np.max(np.linalg.norm(error[:, :3], axis=1)))
        raise ValueError(
            f"robot.home_pose is out of the Panda arms' reach (the inverse kinematics ends "
            f"{worst * 1e3:.1f} mm away); move it, or robot.arm.base_distance/base_height"
        )

    # --- faults -------------------------------------------------------------------------

    def fault(self, data: Any) -> str | None:
        """``joint_limit``, ``singularity`` or ``None`` (module docstring); sets :attr:`detail`."""
        q, dq = data.qpos[self.qadr], data.qvel[self.dadr]
        margin = self.cfg.joint_limit_margin
        near = (q < spec.Q_MIN + margin) | (q > spec.Q_MAX - margin)
        fast = np.abs(dq) > spec.DQ_MAX
        if np.any(near | fast):
            side, joint = np.argwhere(near | fast)[0]
            what = "position" if near[side, joint] else "velocity"
            self.detail = f"{SIDES[side]} joint {joint + 1} at its {what} limit"
            return "joint_limit"
        smallest = self.singular_values().min(axis=1)
        if np.any(smallest < self.cfg.min_singular_value):
            side = int(np.argmin(smallest))
            self.detail = f"{SIDES[side]} arm singular (sigma_min {smallest[side]:.3g})"
            return "singularity"
        self.detail = None
        return None

    def singular_values(self) -> np.ndarray:
        """``(2, 6)`` the Jacobians' singular values (rotation rows in metres, module constant)."""
        jac = self.jacobians().copy()
        jac[:, 3:] *= ROTATION_LENGTH
        return np.linalg.svd(jac, compute_uv=False)

    def max_speed(self, model: Any, data: Any) -> float:
        """The sensor frames' largest linear speed, m/s."""
        velocity = np.zeros(6)
        speeds = []
        for body in self.bodies:
            mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_BODY, body, velocity, 0)
            speeds.append(np.linalg.norm(velocity[3:]))
        return float(max(speeds))


def _span(indices: np.ndarray) -> slice:
    """``indices`` ``(2, 7)`` as the one slice they are (both arms' joints are consecutive)."""
    start = int(indices[0, 0])
    if not np.array_equal(indices.ravel(), np.arange(start, start + indices.size)):
        raise ValueError(f"the arms' joints are not consecutive: {indices.tolist()}")
    return slice(start, start + indices.size)


def _pair(ids: list[int]) -> slice:
    """The two distinct ids ``[first, second]`` as a slice (a view, where a list copies)."""
    first, second = ids
    stop = 2 * second - first
    return slice(first, stop if stop >= 0 else None, second - first)


GAINS = ("translational_stiffness", "rotational_stiffness", "translational_damping",
         "rotational_damping", "nullspace_stiffness", "nullspace_damping")
POSITIVE = ("max_position_error", "max_rotation_error", "min_singular_value")


def check_signs(arm: Any) -> None:
    """Fail on a negative gain or a non-positive bound of ``robot.arm``, naming the key.

    Raises:
        ValueError: ``robot.arm.<key>=<value> is invalid: ...``.
    """
    for key in GAINS:
        if (value := float(getattr(arm, key))) < 0:
            raise ValueError(f"robot.arm.{key}={value:g} is invalid: it must be 0 or above")
    for key in (*POSITIVE, "joint_limit_margin"):
        value = float(getattr(arm, key))
        if value < 0 or (value == 0 and key in POSITIVE):
            rule = "above 0" if key in POSITIVE else "0 or above"
            raise ValueError(f"robot.arm.{key}={value:g} is invalid: it must be {rule}")


def _step_matrices(model: Any, data: Any, arms: PandaArms, side: int) -> dict[str, np.ndarray]:
    """Per gain, the joint-space matrix it multiplies in the step's ``h^2 K_q + 2 h D_q``."""
    h = model.opt.timestep
    jac = arms.jacobians()[side]
    rows = {"translational": jac[:3], "rotational": jac[3:]}
    null = np.eye(7) - jac.T @ np.linalg.solve(jac @ jac.T + 1e-6 * np.eye(6), jac)
    out = {}
    for part, block in rows.items():
        out[f"{part}_stiffness"] = h**2 * block.T @ block
        out[f"{part}_damping"] = 2 * h * block.T @ block
    out["nullspace_stiffness"] = h**2 * null
    out["nullspace_damping"] = 2 * h * null
    return out


def _largest(matrix: np.ndarray, mass: np.ndarray) -> float:
    """The largest eigenvalue of ``mass^-1 matrix`` (both symmetric, ``mass`` positive)."""
    inverse = np.linalg.inv(np.linalg.cholesky(mass))
    return float(np.max(np.linalg.eigvalsh(inverse @ matrix @ inverse.T)))


def check_stability(model: Any, data: Any, arms: PandaArms) -> None:
    """Fail if the gains are unstable at the physics rate, at the home posture.

    MuJoCo's semi-implicit Euler step of ``M ddq = -K_q q - D_q dq`` is stable while every
    eigenvalue of ``M^-1 (h^2 K_q + 2 h D_q)`` stays below 4 (``K_q = J^T K J + N k_n``,
    likewise ``D_q``; ``N`` the nullspace projector); the check asks for
    :data:`STABILITY_BOUND`. Call it with the arms placed at home (the mass matrix and Jacobians
    of that state).

    Raises:
        ValueError: Naming the key, the physics rate and the stable range of that key with
            the other gains as set.
    """
    check_signs(arms.cfg)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    for side in range(2):
        dofs = arms.dadr[side]
        mass = full[np.ix_(dofs, dofs)]
        parts = _step_matrices(model, data, arms, side)
        gains = {key: float(getattr(arms.cfg, key)) for key in GAINS}
        total = sum(gains[key] * parts[key] for key in GAINS)
        if _largest(total, mass) < STABILITY_BOUND:
            continue
        key = max(GAINS, key=lambda k: _largest(gains[k] * parts[k], mass))
        rest = total - gains[key] * parts[key]
        low, high = 0.0, gains[key]
        for _ in range(60):
            middle = (low + high) / 2
            low, high = (middle, high) if _largest(rest + middle * parts[key], mass) < \
                STABILITY_BOUND else (low, middle)
        raise ValueError(
            f"robot.arm.{key}={gains[key]:g} is unstable at the physics rate "
            f"({1 / model.opt.timestep:g} Hz, task.physics_rate_hz): its stable range is "
            f"[0, {low:.4g}] with the other gains as set"
        )
