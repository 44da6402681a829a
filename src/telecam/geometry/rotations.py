"""Quaternions and frames.

Convention (the only definition): quaternions are ``(w, x, y, z)``, MuJoCo's
order, unit norm, active rotations mapping a body's local frame to the world:
``p_world = R(q) @ p_local + t``. Yaw is the rotation about world +z, radians.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "quat_from_yaw",
    "quat_multiply",
    "quat_to_matrix",
    "quat_to_yaw",
    "rot_z",
]

FloatArray = NDArray[np.float64]


def quat_to_matrix(q: ArrayLike) -> FloatArray:
    """Rotation matrices, shape ``(..., 3, 3)``, from quaternions ``(..., 4)`` (w, x, y, z).

    The quaternions are normalised first.

    >>> quat_to_matrix([1.0, 0.0, 0.0, 0.0]).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    """
    a = np.asarray(q, dtype=np.float64)
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    w, x, y, z = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    m = np.stack(
        [
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ],
        axis=-1,
    )  # fmt: skip
    return m.reshape((*a.shape[:-1], 3, 3))


def quat_from_yaw(yaw: ArrayLike) -> FloatArray:
    """Quaternions ``(..., 4)`` of rotations by ``yaw`` radians about +z.

    >>> quat_from_yaw(np.pi).round(6).tolist()
    [0.0, 0.0, 0.0, 1.0]
    """
    h = 0.5 * np.asarray(yaw, dtype=np.float64)
    zero = np.zeros_like(h)
    return np.stack([np.cos(h), zero, zero, np.sin(h)], axis=-1)


def quat_to_yaw(q: ArrayLike) -> FloatArray:
    """Yaw (rotation about world +z, radians in ``(-pi, pi]``) of the local x axis.

    >>> round(float(quat_to_yaw(quat_from_yaw(0.5))), 6)
    0.5
    """
    a = np.asarray(q, dtype=np.float64)
    w, x, y, z = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    return np.arctan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def quat_multiply(a: ArrayLike, b: ArrayLike) -> FloatArray:
    """Hamilton product ``a * b`` (apply ``b`` first, then ``a``), shape ``(..., 4)``."""
    aw, ax, ay, az = np.moveaxis(np.asarray(a, dtype=np.float64), -1, 0)
    bw, bx, by, bz = np.moveaxis(np.asarray(b, dtype=np.float64), -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def rot_z(angle: ArrayLike) -> FloatArray:
    """Rotation matrices ``(..., 3, 3)`` about +z by ``angle`` radians."""
    a = np.asarray(angle, dtype=np.float64)
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape((*a.shape, 3, 3))
