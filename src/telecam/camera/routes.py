"""The geometry of a flight from rest: which curve on the sphere joins two feasible views.

- :class:`GreatCircle`: the shortest way, used when it stays inside the feasible region. Its
  azimuth is monotone between the ends, so only its zenith can leave the region: towards the
  pole, where the arc bulges. The zenith extremes are found exactly, not by sampling.
- :class:`ChartLine`: otherwise, the straight line in ``(theta, phi)``. The region is a box in
  that chart, so the line stays inside; it is at most a few percent longer (measured by
  ``telecam camera-bench``).

A route is parameterised by ``u`` in ``[0, 1]``; :meth:`Route.at` gives ``(theta, phi)`` and
their derivatives in ``u``, :meth:`Route.u_at` the ``u`` at an arc length (radians) from the start.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.region import FeasibleRegion
from telecam.geometry.spherical import spherical_to_directions, unit

__all__ = ["ChartLine", "GreatCircle", "Route", "route_between"]

FloatArray = NDArray[np.float64]

ARC_TABLE_SIZE = 513
"""Samples of a chart line used to tabulate its arc length."""
MIN_GREAT_CIRCLE_RAD = 1e-6
"""Shorter moves take the chart line (the great circle's plane is ill-defined)."""


class Route(Protocol):
    """A curve from one view to another, in the ``(theta, phi)`` chart."""

    @property
    def length(self) -> float:
        """Arc length on the unit sphere, radians."""
        ...

    def at(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        """``(theta, phi)`` ``(n, 2)`` and their derivatives in ``u`` ``(n, 2)`` at parameters ``u`` ``(n,)``."""
        ...

    def u_at(self, arc: FloatArray) -> FloatArray:
        """The parameter ``u`` at arc lengths ``arc`` (radians from the start)."""
        ...


class ChartLine:
    """The straight line from ``a`` to ``b`` (``(theta, phi)``, radians) in the chart."""

    def __init__(self, a: FloatArray, b: FloatArray) -> None:
        self.a, self.d = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64) - a
        u = np.linspace(0.0, 1.0, ARC_TABLE_SIZE)
        stretch = np.hypot(self.d[0], np.sin(self.a[0] + u * self.d[0]) * self.d[1])
        self._u = u
        self._arc = np.concatenate([[0.0], np.cumsum(0.5 * (stretch[1:] + stretch[:-1]) * np.diff(u))])

    @property
    def length(self) -> float:
        return float(self._arc[-1])

    def at(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        u = np.asarray(u, dtype=np.float64)
        return self.a + u[:, None] * self.d, np.broadcast_to(self.d, (u.size, 2)).copy()

    def u_at(self, arc: FloatArray) -> FloatArray:
        if self.length == 0.0:
            return np.zeros_like(np.asarray(arc, dtype=np.float64))
        return np.interp(arc, self._arc, self._u)


class GreatCircle:
    """The minor great-circle arc from ``a`` to ``b`` (``(theta, phi)``, radians), at constant speed in ``u``."""

    def __init__(self, a: FloatArray, b: FloatArray) -> None:
        self.p, self.q = spherical_to_directions(a[0], a[1]), spherical_to_directions(b[0], b[1])
        self.angle = float(np.arctan2(np.linalg.norm(np.cross(self.p, self.q)), np.dot(self.p, self.q)))

    @property
    def length(self) -> float:
        return self.angle

    def zenith_range(self) -> tuple[float, float]:
        """Least and greatest zenith (radians) along the arc."""
        ends = [float(np.arccos(np.clip(v[2], -1.0, 1.0))) for v in (self.p, self.q)]
        n = unit(np.cross(self.p, self.q))
        lo, hi = min(ends), max(ends)
        for pole in (np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, -1.0])):
            c = unit(pole - np.dot(pole, n) * n)  # the circle's point nearest this pole
            on_arc = np.dot(np.cross(self.p, c), n) >= 0.0 and np.dot(np.cross(c, self.q), n) >= 0.0
            if on_arc and np.linalg.norm(c) > 0:
                z = float(np.arccos(np.clip(c[2], -1.0, 1.0)))
                lo, hi = min(lo, z), max(hi, z)
        return lo, hi

    def at(self, u: FloatArray) -> tuple[FloatArray, FloatArray]:
        u = np.asarray(u, dtype=np.float64)[:, None]
        w, s = self.angle, np.sin(self.angle)
        d = (np.sin((1.0 - u) * w) * self.p + np.sin(u * w) * self.q) / s
        dd = w * (-np.cos((1.0 - u) * w) * self.p + np.cos(u * w) * self.q) / s
        rho2 = d[:, 0] ** 2 + d[:, 1] ** 2
        theta = np.arccos(np.clip(d[:, 2], -1.0, 1.0))
        phi = np.arctan2(d[:, 1], d[:, 0])
        theta_u = -dd[:, 2] / np.sqrt(rho2)
        phi_u = (d[:, 0] * dd[:, 1] - d[:, 1] * dd[:, 0]) / rho2
        return np.stack([theta, phi], axis=1), np.stack([theta_u, phi_u], axis=1)

    def u_at(self, arc: FloatArray) -> FloatArray:
        return np.asarray(arc, dtype=np.float64) / self.angle


def route_between(a: FloatArray, b: FloatArray, region: FeasibleRegion) -> Route:
    """The great circle from ``a`` to ``b`` (``(theta, phi)`` in ``region``) if it stays in the region,
    else the chart line.

    >>> r = FeasibleRegion()
    >>> type(route_between(np.radians([60, -20]), np.radians([50, 40]), r)).__name__
    'GreatCircle'
    >>> type(route_between(np.radians([35, -50]), np.radians([35, 90]), r)).__name__  # would cross 30 deg
    'ChartLine'
    """
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    arc = GreatCircle(a, b)
    if arc.angle < MIN_GREAT_CIRCLE_RAD or arc.angle > np.pi - MIN_GREAT_CIRCLE_RAD:
        return ChartLine(a, b)
    t0, t1, _, _ = region.bounds_rad
    lo, hi = arc.zenith_range()
    poles = min(lo, np.pi - hi) < 1e-6  # the arc passes (near) a pole: its azimuth jumps
    if lo < t0 or hi > t1 or poles or abs(b[1] - a[1]) >= np.pi:
        return ChartLine(a, b)
    return arc
