"""Viewpoints on a sphere about the target: the one definition of the convention.

Convention (used everywhere in telecam, written only here):

- World frame: z up, metres, seconds.
- A viewpoint is ``(theta, phi, r)`` about the target position, on world-aligned
  axes: ``theta`` is the zenith angle from +z, ``phi`` the azimuth from +x
  towards +y, ``r`` the distance in metres. The camera looks at the target.
- Angles are **degrees at the edges** (files, CLI, UI, configs) and **radians
  inside**; :func:`deg` and :func:`rad` are the only conversions.
- ``phi`` is wrapped into ``(-180, 180]`` degrees, i.e. ``(-pi, pi]`` radians.

Position of a viewpoint: ``target + r * (sin t cos p, sin t sin p, cos t)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError

__all__ = [
    "DEFAULT_RADIUS_M",
    "Viewpoint",
    "deg",
    "directions_to_spherical",
    "rad",
    "spherical_to_directions",
    "unit",
    "wrap_angle",
]

DEFAULT_RADIUS_M = 0.6
"""The camera's distance to the target, metres (paper Sec. 3.2)."""

FloatArray = NDArray[np.float64]


def deg(x: ArrayLike) -> FloatArray:
    """Radians to degrees.

    >>> float(deg(np.pi))
    180.0
    """
    return np.degrees(np.asarray(x, dtype=np.float64))


def rad(x: ArrayLike) -> FloatArray:
    """Degrees to radians.

    >>> float(rad(90.0)) == np.pi / 2
    True
    """
    return np.radians(np.asarray(x, dtype=np.float64))


def wrap_angle(a: ArrayLike) -> FloatArray:
    """Wrap radians into ``(-pi, pi]``.

    >>> float(wrap_angle(3 * np.pi / 2)) == -np.pi / 2
    True
    """
    a = np.asarray(a, dtype=np.float64)
    w = np.mod(a + np.pi, 2 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def unit(v: ArrayLike, axis: int = -1) -> FloatArray:
    """``v`` scaled to unit length along ``axis`` (zero vectors stay zero)."""
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v, axis=axis, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def spherical_to_directions(theta: ArrayLike, phi: ArrayLike) -> FloatArray:
    """Unit directions, shape ``(..., 3)``, from zenith/azimuth in radians.

    >>> spherical_to_directions(0.0, 0.0).round(6).tolist()
    [0.0, 0.0, 1.0]
    """
    t = np.asarray(theta, dtype=np.float64)
    p = np.asarray(phi, dtype=np.float64)
    st = np.sin(t)
    return np.stack([st * np.cos(p), st * np.sin(p), np.cos(t)], axis=-1)


def directions_to_spherical(d: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(theta, phi, r)`` in radians and metres from vectors of shape ``(..., 3)``.

    >>> [round(float(x), 6) for x in directions_to_spherical([0.0, 2.0, 0.0])]
    [1.570796, 1.570796, 2.0]
    """
    d = np.asarray(d, dtype=np.float64)
    r = np.linalg.norm(d, axis=-1)
    safe = np.where(r > 0, r, 1.0)
    theta = np.arccos(np.clip(d[..., 2] / safe, -1.0, 1.0))
    phi = np.arctan2(d[..., 1], d[..., 0])
    return theta, wrap_angle(phi), r


@dataclass(frozen=True)
class Viewpoint:
    """A camera viewpoint about the target: ``theta``, ``phi`` in radians, ``r`` in metres."""

    theta: float
    phi: float
    r: float = DEFAULT_RADIUS_M

    def __post_init__(self) -> None:
        vals = (self.theta, self.phi, self.r)
        if not all(math.isfinite(v) for v in vals):
            raise ConfigError(f"viewpoint must be finite, got {vals}")
        if not 0.0 <= self.theta <= np.pi:
            raise ConfigError(f"theta must be in [0, pi] rad, got {self.theta}")
        if self.r <= 0:
            raise ConfigError(f"r must be positive metres, got {self.r}")
        if not -math.pi < self.phi <= math.pi:
            object.__setattr__(self, "phi", float(wrap_angle(self.phi)))

    @classmethod
    def from_degrees(cls, theta_deg: float, phi_deg: float, r: float = DEFAULT_RADIUS_M) -> Viewpoint:
        """A viewpoint from degrees (the convention at the edges)."""
        return cls(float(rad(theta_deg)), float(rad(phi_deg)), float(r))

    @classmethod
    def from_offset(cls, offset: ArrayLike) -> Viewpoint:
        """The viewpoint of a camera at ``target + offset`` (offset, shape ``(3,)``, metres)."""
        t, p, r = directions_to_spherical(offset)
        return cls(float(t), float(p), float(r))

    @property
    def degrees(self) -> tuple[float, float]:
        """``(theta, phi)`` in degrees."""
        return float(deg(self.theta)), float(deg(self.phi))

    @property
    def direction(self) -> FloatArray:
        """Unit vector from the target towards the camera, shape ``(3,)``."""
        return spherical_to_directions(self.theta, self.phi)

    def position(self, target: ArrayLike) -> FloatArray:
        """Camera position in the world for a target at ``target`` (shape ``(3,)``, metres)."""
        return np.asarray(target, dtype=np.float64) + self.r * self.direction
