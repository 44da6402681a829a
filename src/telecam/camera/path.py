"""A planned camera motion: positions and velocities at knots, interpolated as a C1 cubic.

Coordinates are the viewpoint's own, ``(theta, phi, r)`` about the look-at point (radians,
radians, metres; see :mod:`telecam.geometry.spherical`). Between knots the path is the cubic
Hermite curve through the knots' positions and velocities
(:class:`scipy.interpolate.CubicHermiteSpline`), so position and velocity are continuous
everywhere; every sample is clamped into the feasible region (a no-op up to rounding, since the
planner keeps the knots and the curve inside).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicHermiteSpline

from telecam.errors import ConfigError
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import Viewpoint, spherical_to_directions

__all__ = ["CameraPath", "angular_speed"]

FloatArray = NDArray[np.float64]


def angular_speed(points: ArrayLike, velocities: ArrayLike) -> FloatArray:
    """True angular speed (rad/s) of the view direction, shape ``(...)``.

    ``points`` ``(..., 3)`` are ``(theta, phi, r)``, ``velocities`` their time derivatives; the
    speed is ``sqrt(theta'^2 + (sin(theta) phi')^2)``, the rate at which the direction from the
    look-at point to the camera turns.

    >>> round(float(angular_speed([np.pi / 6, 0.0, 0.6], [0.0, 2.0, 0.0])), 6)  # phi' at theta = 30 deg
    1.0
    """
    p = np.asarray(points, dtype=np.float64)
    v = np.asarray(velocities, dtype=np.float64)
    return np.hypot(v[..., 0], np.sin(p[..., 0]) * v[..., 1])


@dataclass(frozen=True, eq=False)
class CameraPath:
    """A camera motion from ``start`` (``t = 0``) to ``goal`` (``t = duration``), at rest at the end.

    ``times`` ``(N,)`` seconds, increasing from 0; ``points`` ``(N, 3)`` rows ``(theta, phi, r)``;
    ``velocities`` ``(N, 3)`` their time derivatives (rad/s, rad/s, m/s), zero at the last knot.
    Before ``t = 0`` the path is at its start, after ``duration`` at its goal, with zero velocity.
    """

    times: FloatArray
    points: FloatArray
    velocities: FloatArray
    region: FeasibleRegion = DEFAULT_REGION
    _curve: CubicHermiteSpline | None = field(init=False, repr=False, default=None)

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=np.float64).reshape(-1)
        p = np.asarray(self.points, dtype=np.float64)
        v = np.asarray(self.velocities, dtype=np.float64)
        if t.size < 1 or p.shape != (t.size, 3) or v.shape != (t.size, 3):
            shapes = f"{t.shape}, {p.shape}, {v.shape}"
            raise ConfigError(f"camera path: need times (N,), points and velocities (N, 3); got {shapes}")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(p)) and np.all(np.isfinite(v))):
            raise ConfigError("camera path: times, points and velocities must be finite")
        if t[0] != 0.0 or np.any(np.diff(t) <= 0.0):
            raise ConfigError(f"camera path: times must start at 0 and increase, got {t[:3]}...")
        v = v.copy()
        v[-1] = 0.0
        for name, value in (("times", t), ("points", p), ("velocities", v)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if t.size > 1:
            object.__setattr__(self, "_curve", CubicHermiteSpline(t, p, v, axis=0))

    @classmethod
    def hold(cls, point: ArrayLike, region: FeasibleRegion = DEFAULT_REGION) -> CameraPath:
        """A path of zero duration that stays at ``point`` ``(theta, phi, r)``."""
        return cls(np.zeros(1), np.asarray(point, dtype=np.float64).reshape(1, 3), np.zeros((1, 3)), region)

    @property
    def duration(self) -> float:
        """Seconds from the start to the arrival at the goal."""
        return float(self.times[-1])

    @property
    def start(self) -> Viewpoint:
        return self.sample(0.0)

    @property
    def goal(self) -> Viewpoint:
        return self.sample(self.duration)

    def state(self, t: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Positions ``(..., 3)`` and velocities ``(..., 3)`` at times ``t`` (seconds, any shape)."""
        tq = np.asarray(t, dtype=np.float64)
        if not np.all(np.isfinite(tq)):
            raise ConfigError("camera path: sample times must be finite")
        if self._curve is None:
            shape = (*tq.shape, 3)
            return np.broadcast_to(self.points[0], shape).copy(), np.zeros(shape)
        tc = np.clip(tq, 0.0, self.duration)
        arrived = (tc >= self.duration)[..., None]  # exactly the goal, at rest (not the curve's rounding of it)
        pos = np.where(arrived, self.points[-1], self._curve(tc))
        theta, phi = self.region.clamp(pos[..., 0], pos[..., 1])
        pos = np.stack([theta, phi, self.region.clamp_radius(pos[..., 2])], axis=-1)
        outside = (tq < 0.0)[..., None] | arrived
        return pos, np.where(outside, 0.0, self._curve(tc, 1))

    def sample(self, t: float) -> Viewpoint:
        """The viewpoint at ``t`` seconds after the start."""
        pos, _ = self.state(float(t))
        return Viewpoint(float(pos[0]), float(pos[1]), float(pos[2]))

    def waypoints(self, step: float) -> list[Viewpoint]:
        """The views along the path every ``step`` radians of its arc (from the knots), after the
        start, the goal last: what a robot's reach is tested on (:func:`~telecam.geometry.reach.reachable_prefix`).

        >>> from telecam.camera.planner import PathPlanner
        >>> path = PathPlanner().plan(Viewpoint.from_degrees(50, 0), Viewpoint.from_degrees(50, 30))
        >>> [round(v.degrees[1]) for v in path.waypoints(np.radians(10))]  # a 23 deg arc of the great circle
        [13, 26, 30]
        """
        if self.times.size < 2:
            return [self.goal]
        d = spherical_to_directions(self.points[:, 0], self.points[:, 1])
        arc = np.concatenate([[0.0], np.cumsum(np.arccos(np.clip(np.sum(d[1:] * d[:-1], axis=1), -1.0, 1.0)))])
        marks = np.arange(step, arc[-1], step)
        idx = [*np.searchsorted(arc, marks).tolist(), self.times.size - 1]
        out = [Viewpoint(*(float(x) for x in self.points[i])) for i in dict.fromkeys(idx)]
        out[-1] = self.goal
        return out

    def speed(self, t: ArrayLike) -> FloatArray:
        """Angular speed of the view direction (rad/s) at times ``t``."""
        return angular_speed(*self.state(t))

    def is_moving(self, t: float) -> bool:
        """Whether the camera has not yet arrived at ``t`` seconds."""
        return bool(t < self.duration)
