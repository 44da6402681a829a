"""Angular distances between viewpoints, and from viewpoints to a camera path."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.geometry.spherical import unit

__all__ = ["angle_between", "angle_to_path"]


def angle_between(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Angle (radians) between direction vectors, broadcasting over ``(..., 3)``.

    Uses ``atan2(|a x b|, a . b)``, accurate for small and large angles.

    >>> round(float(np.degrees(angle_between([1, 0, 0], [0, 1, 0]))), 6)
    90.0
    """
    a = unit(a)
    b = unit(b)
    cross = np.linalg.norm(np.cross(a, b), axis=-1)
    dot = np.sum(a * b, axis=-1)
    return np.arctan2(cross, dot)


def angle_to_path(points: ArrayLike, path: ArrayLike) -> NDArray[np.float64]:
    """Angle (radians) from each of ``points`` ``(N, 3)`` to a path of directions ``(K, 3)``.

    The path is the chain of great-circle arcs between consecutive rows, so a
    point between two samples is measured to the arc, not only to its ends.

    >>> path = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    >>> d = np.array([[1.0, 1.0, 0.2]])
    >>> round(float(np.degrees(angle_to_path(d, path)[0])), 3)
    8.049
    """
    p = unit(np.atleast_2d(np.asarray(points, dtype=np.float64)))
    c = unit(np.atleast_2d(np.asarray(path, dtype=np.float64)))
    # to the samples: the chord's angle, 2 asin(|p - c| / 2), accurate for small and large angles
    chord = np.linalg.norm(p[:, None, :] - c[None, :, :], axis=-1)
    best = 2.0 * np.arcsin(np.clip(chord / 2.0, 0.0, 1.0)).min(axis=1)
    if len(c) < 2:
        return best
    a, b = c[:-1], c[1:]
    normal = np.cross(a, b)  # (S, 3)
    nn = np.linalg.norm(normal, axis=1)
    ok = nn > 1e-12
    if not ok.any():
        return best
    a, b, n = a[ok], b[ok], normal[ok] / nn[ok, None]
    # A point's projection onto an arc's great circle, p - (p.n) n, falls between a and b when it
    # is on the inner side of both planes through n and an end: (n x a).p >= 0 and (b x n).p >= 0
    # (the projection's n-component drops out, as both normals are orthogonal to n).
    s = p @ n.T  # (N, S): sine of the angle off the great circle
    between = (p @ np.cross(n, a).T >= 0) & (p @ np.cross(b, n).T >= 0)
    off = np.arcsin(np.clip(np.abs(s), 0.0, 1.0))
    off = np.where(between, off, np.inf)
    return np.minimum(best, off.min(axis=1))
