"""Camera flights with a trackpad: constant angular speed over (theta, phi), sampled at 10 Hz.

The trackpad moves the camera over the sphere in the direction pressed. With
``eight_way`` it knows 8 directions: a person presses the diagonal until one
coordinate is right, then goes straight (a two-piece path); otherwise any
direction (a straight path in (theta, phi)). Both stay inside the (theta, phi)
rectangle of the feasible region when their ends do, since each coordinate moves
monotonically between them.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.spherical import wrap_angle

__all__ = ["TRAJECTORY_HZ", "Flight", "segment"]

TRAJECTORY_HZ = 10
"""Camera trajectory rows per second."""
FINE = 16
"""Pieces per segment used to measure its length on the sphere."""


def _steps(a: NDArray[np.float64], b: NDArray[np.float64], step: float) -> NDArray[np.float64]:
    """Points from ``a`` (excluded) to ``b`` (included) along the straight (theta, phi) path,
    equally spaced in angle on the sphere (arc element ``sqrt(dtheta^2 + sin^2 theta dphi^2)``,
    integrated over :data:`FINE` pieces), at most ``step`` radians apart (to within 0.2 %)."""
    delta = np.array([b[0] - a[0], wrap_angle(b[1] - a[1])])
    s = np.linspace(0.0, 1.0, FINE + 1)
    rate = np.hypot(delta[0], np.sin(a[0] + s * delta[0]) * delta[1])  # d(arc)/ds
    arc = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1])) / FINE])
    n = max(1, int(np.ceil(arc[-1] / step - 1e-9)))
    at = np.interp(np.arange(1, n + 1) * (arc[-1] / n), arc, s) if arc[-1] > 0 else np.ones(n)
    return a[None, :] + at[:, None] * delta[None, :]


def segment(
    a: NDArray[np.float64], b: NDArray[np.float64], step: float, eight_way: bool = False
) -> NDArray[np.float64]:
    """The rows ``(n, 2)`` (theta, phi radians) a trackpad flight passes after ``a`` on its way
    to ``b``, one per sample, ``step`` radians (at most) apart; the last row is ``b``.

    20 deg of azimuth at theta = 60 deg is about 17.3 deg on the sphere, 4 steps of up to 5 deg:

    >>> rows = segment(np.radians([60.0, 0.0]), np.radians([60.0, 20.0]), np.radians(5.0))
    >>> len(rows), np.degrees(rows[-1]).round(6).tolist()
    (4, [60.0, 20.0])
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if not eight_way:
        return _steps(a, b, step)
    dt, dp = b[0] - a[0], float(wrap_angle(b[1] - a[1]))
    scale = max(np.sin(0.5 * (a[0] + b[0])), 1e-6)
    m = min(abs(dt), abs(dp) * scale)
    if m < 1e-9 or abs(abs(dt) - abs(dp) * scale) < 1e-9:
        return _steps(a, b, step)
    corner = np.array([a[0] + np.sign(dt) * m, a[1] + np.sign(dp) * m / scale])
    return np.concatenate([_steps(a, corner, step), _steps(corner, b, step)])


class Flight:
    """A trajectory being flown, from ``start`` (theta, phi radians) at ``t = 0``.

    ``speed`` is the angular speed in rad/s; each row is ``1 / TRAJECTORY_HZ`` s after the last.
    """

    def __init__(self, start: NDArray[np.float64], speed: float, eight_way: bool) -> None:
        self._rows: list[NDArray[np.float64]] = [np.asarray(start, dtype=np.float64)[None, :]]
        self.step = speed / TRAJECTORY_HZ
        self.eight_way = eight_way

    @property
    def here(self) -> NDArray[np.float64]:
        """The current (theta, phi)."""
        return self._rows[-1][-1]

    def path_to(self, goal: NDArray[np.float64]) -> NDArray[np.float64]:
        """The rows flying from here to ``goal`` would add (not added)."""
        return segment(self.here, goal, self.step, self.eight_way)

    def add(self, rows: NDArray[np.float64]) -> None:
        """Append flown rows ``(n, 2)``."""
        if len(rows):
            self._rows.append(np.asarray(rows, dtype=np.float64))

    def go(self, goal: NDArray[np.float64]) -> None:
        """Fly to ``goal``."""
        self.add(self.path_to(goal))

    def dwell(self, seconds: float) -> None:
        """Hold still (repeat the current row) for about ``seconds``."""
        n = round(seconds * TRAJECTORY_HZ)
        if n > 0:
            self.add(np.repeat(self.here[None, :], n, axis=0))

    def angles(self) -> NDArray[np.float64]:
        """All rows so far ``(K + 1, 2)``, row 0 the start."""
        return np.concatenate(self._rows)
