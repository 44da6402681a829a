"""The feasible region of the camera arm: world-aligned limits on (theta, phi, r)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError
from telecam.geometry.spherical import (
    DEFAULT_RADIUS_M,
    directions_to_spherical,
    rad,
    spherical_to_directions,
    wrap_angle,
)

__all__ = ["DEFAULT_REGION", "RADIUS_TOLERANCE_M", "FeasibleRegion"]

RADIUS_TOLERANCE_M = 0.1
"""The camera may be this far (metres) off the sphere's radius (paper Sec. 3.3)."""


@dataclass(frozen=True)
class FeasibleRegion:
    """Where the camera may be, in degrees (as given at the edges of the system).

    ``theta`` in ``[theta_min, theta_max]``, ``phi`` in ``[phi_min, phi_max]``
    (an interval that does not wrap through 180 deg), ``r`` within
    ``radius +- radius_tolerance`` metres. Defaults are the paper's (Sec. 4.1).
    """

    theta_min: float = 30.0
    theta_max: float = 80.0
    phi_min: float = -50.0
    phi_max: float = 90.0
    radius: float = DEFAULT_RADIUS_M
    radius_tolerance: float = RADIUS_TOLERANCE_M

    def __post_init__(self) -> None:
        vals = (self.theta_min, self.theta_max, self.phi_min, self.phi_max, self.radius, self.radius_tolerance)
        if not all(np.isfinite(v) for v in vals):
            raise ConfigError(f"feasible region must be finite, got {vals}")
        if not 0.0 <= self.theta_min < self.theta_max <= 180.0:
            raise ConfigError(f"need 0 <= theta_min < theta_max <= 180 deg, got [{self.theta_min}, {self.theta_max}]")
        if not -180.0 <= self.phi_min < self.phi_max <= 180.0:
            raise ConfigError(f"need -180 <= phi_min < phi_max <= 180 deg, got [{self.phi_min}, {self.phi_max}]")
        if not 0.0 <= self.radius_tolerance < self.radius:
            raise ConfigError(
                f"need 0 <= radius_tolerance < radius, got radius={self.radius}, tolerance={self.radius_tolerance}"
            )

    @property
    def bounds_rad(self) -> tuple[float, float, float, float]:
        """``(theta_min, theta_max, phi_min, phi_max)`` in radians."""
        b = rad([self.theta_min, self.theta_max, self.phi_min, self.phi_max])
        return float(b[0]), float(b[1]), float(b[2]), float(b[3])

    @property
    def band_radii(self) -> tuple[float, ...]:
        """The radius band's edges and centre, metres: where a robot's reach is tested.

        >>> FeasibleRegion().band_radii
        (0.5, 0.6, 0.7)
        """
        r, tol = self.radius, self.radius_tolerance
        return (r,) if tol == 0 else (round(r - tol, 12), r, round(r + tol, 12))

    def contains(self, theta: ArrayLike, phi: ArrayLike, tol: float = 1e-9) -> NDArray[np.bool_]:
        """Whether the angles (radians) lie in the region (radius not checked).

        >>> bool(FeasibleRegion().contains(np.radians(45), np.radians(0)))
        True
        """
        t0, t1, p0, p1 = self.bounds_rad
        t = np.asarray(theta, dtype=np.float64)
        p = wrap_angle(phi)
        return (t >= t0 - tol) & (t <= t1 + tol) & (p >= p0 - tol) & (p <= p1 + tol)

    def clamp(self, theta: ArrayLike, phi: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Nearest angles (radians) in the region, per coordinate.

        An azimuth outside the interval goes to the nearer end, measured around the circle.

        >>> [round(float(np.degrees(x)), 3) for x in FeasibleRegion().clamp(np.radians(10), np.radians(170))]
        [30.0, 90.0]
        """
        t0, t1, p0, p1 = self.bounds_rad
        t = np.clip(np.asarray(theta, dtype=np.float64), t0, t1)
        p = wrap_angle(phi)
        inside = (p >= p0) & (p <= p1)
        d0 = np.abs(wrap_angle(p - p0))
        d1 = np.abs(wrap_angle(p - p1))
        p = np.where(inside, p, np.where(d0 <= d1, p0, p1))
        return t, p

    def project(self, directions: ArrayLike) -> NDArray[np.float64]:
        """Unit directions ``(..., 3)`` clamped into the region (via :meth:`clamp`).

        >>> FeasibleRegion().project([0.0, 0.0, 1.0]).round(3).tolist()
        [0.5, 0.0, 0.866]
        """
        theta, phi, _ = directions_to_spherical(directions)
        return spherical_to_directions(*self.clamp(theta, phi))

    def clamp_radius(self, r: ArrayLike) -> NDArray[np.float64]:
        """Distances (metres) clamped into ``radius +- radius_tolerance``."""
        return np.clip(
            np.asarray(r, dtype=np.float64), self.radius - self.radius_tolerance, self.radius + self.radius_tolerance
        )

    def sample(self, rng: np.random.Generator, n: int | None = None) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Angles (radians) drawn uniformly in theta and in phi (the paper's Rand-Cam)."""
        t0, t1, p0, p1 = self.bounds_rad
        return rng.uniform(t0, t1, size=n), rng.uniform(p0, p1, size=n)


DEFAULT_REGION = FeasibleRegion()
