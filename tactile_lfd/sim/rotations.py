"""Rotation vectors (axis-angle) and MuJoCo quaternions (``w, x, y, z``)."""

from __future__ import annotations

import numpy as np

_SMALL_ANGLE = 1e-8


def norm(vectors: np.ndarray) -> np.ndarray:
    """Euclidean norms ``(..., 1)`` of ``vectors`` ``(..., k)`` (float).

    ``np.linalg.norm(vectors, axis=-1, keepdims=True)``, the same arithmetic bit for bit,
    without its argument handling (a few microseconds a call, several calls a control step).
    """
    return np.sqrt(np.add.reduce(vectors * vectors, axis=-1, keepdims=True))


def rotvec_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """Quaternion of a rotation vector.

    Args:
        rotvec: ``(..., 3)`` axis times angle (radians).

    Returns:
        ``(..., 4)`` unit quaternions ``w, x, y, z``.
    """
    rotvec = np.asarray(rotvec, dtype=float)
    angle = norm(rotvec)
    half = angle / 2
    if np.all(angle > _SMALL_ANGLE):  # the usual case, the same numbers with fewer operations
        scale = np.sin(half) / angle
    else:  # sin(a/2)/a, with its Taylor expansion near 0
        scale = np.where(
            angle > _SMALL_ANGLE,
            np.sin(half) / np.maximum(angle, _SMALL_ANGLE),
            0.5 - angle**2 / 48,
        )
    return np.concatenate([np.cos(half), rotvec * scale], axis=-1)


def quat_to_rotvec(quat: np.ndarray) -> np.ndarray:
    """Rotation vector of a quaternion, with angle in ``[0, pi]``.

    Args:
        quat: ``(..., 4)`` quaternions ``w, x, y, z`` (normalised here).

    Returns:
        ``(..., 3)`` axis times angle (radians).
    """
    quat = np.asarray(quat, dtype=float)
    quat = quat / norm(quat)
    quat = np.where(quat[..., :1] < 0, -quat, quat)  # the shorter way round: angle <= pi
    vector = quat[..., 1:]
    sin_half = norm(vector)
    angle = 2 * np.arctan2(sin_half, quat[..., :1])
    large = sin_half > _SMALL_ANGLE
    if large.all():  # the usual case, the same numbers with fewer operations
        return vector * (angle / sin_half)
    return vector * np.where(large, angle / np.maximum(sin_half, _SMALL_ANGLE), 2.0)


def quat_multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Hamilton product ``q1 * q2`` (rotate by ``q2``, then by ``q1``), ``(..., 4)``."""
    w1, v1 = q1[..., :1], q1[..., 1:]
    w2, v2 = q2[..., :1], q2[..., 1:]
    w = w1 * w2 - np.sum(v1 * v2, axis=-1, keepdims=True)
    return np.concatenate([w, w1 * v2 + w2 * v1 + np.cross(v1, v2)], axis=-1)
