"""The target's local frame and its rotational symmetry about its own z axis.

A target with symmetry order ``n`` looks the same in the ``n`` frames
``R_target @ Rz(2 pi k / n)``, ``k = 0..n-1``. telecam expresses the model's
inputs in one canonical frame among these: the one in which the current view's
local azimuth falls in ``[-pi/n, pi/n)``. Equivalent states then give the same
inputs, so a prediction needs one evaluation, not ``n``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError
from telecam.geometry.rotations import quat_to_matrix, rot_z

__all__ = ["canonical_frame", "equivalent_frames"]


def equivalent_frames(quaternion: ArrayLike, symmetry: int) -> NDArray[np.float64]:
    """The ``symmetry`` rotation matrices ``(n, 3, 3)`` (local to world) equivalent to the target's."""
    if symmetry < 1:
        raise ConfigError(f"symmetry order must be >= 1, got {symmetry}")
    r = quat_to_matrix(quaternion)
    k = 2 * np.pi * np.arange(symmetry) / symmetry
    return np.einsum("ij,kjl->kil", r, rot_z(k))


def canonical_frame(quaternion: ArrayLike, symmetry: int, view_direction: ArrayLike) -> NDArray[np.float64]:
    """The equivalent frame ``(3, 3)`` (local to world) that puts ``view_direction``'s
    local azimuth in ``[-pi/n, pi/n)``.

    ``view_direction`` (shape ``(3,)``) points from the target to the camera, world frame.

    >>> f = canonical_frame([1.0, 0.0, 0.0, 0.0], 4, [0.0, 1.0, 0.5])
    >>> (f.T @ np.array([0.0, 1.0, 0.5])).round(6).tolist()
    [1.0, 0.0, 0.5]
    """
    if symmetry < 1:
        raise ConfigError(f"symmetry order must be >= 1, got {symmetry}")
    r = quat_to_matrix(quaternion)
    local = r.T @ np.asarray(view_direction, dtype=np.float64)
    sector = 2 * np.pi / symmetry
    k = int(np.floor((np.arctan2(local[1], local[0]) + sector / 2) / sector)) % symmetry
    return r if k == 0 else r @ rot_z(k * sector)
