"""The camera path planner: smooth, speed-limited flights on the sphere, inside the feasible region.

Geometry: a flight from rest follows :func:`~telecam.camera.routes.route_between`: the great
circle when it stays inside the feasible region, else the straight line in the region's
``(theta, phi)`` chart (the region is a box there, hence convex, so every convex combination of
feasible points is feasible). The route is timed along its true arc length on the sphere, so
the angular speed is exactly the profile's.

Timing: a :class:`~telecam.camera.profiles.TimeProfile` (``smooth-trapezoid`` by default, or
``minimum-jerk``) at the top angular speed and acceleration of :class:`PlannerConfig`.

Re-planning while moving, from the path's position ``o`` *and velocity*: the new motion is
``q(tau) = (1 - m(tau)) o(t0 + tau) + m(tau) g``, the old motion handed over to the new goal ``g``
by a rest-to-rest profile ``m``. Since ``m(0) = m'(0) = m''(0) = 0``, position, velocity and
acceleration are continuous at the switch; ``q`` is a convex combination of feasible points,
so it stays in the region and the radius band; ``q`` ends at ``g``. A speed governor then
re-times ``q`` (``dt/dtau = max(1, speed / limit)``), keeping the geometry, so the angular speed
never exceeds the limit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from telecam.camera.path import CameraPath, angular_speed
from telecam.camera.profiles import PROFILES, ProfileName, TimeProfile, time_profile
from telecam.camera.routes import route_between
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import DEFAULT_RADIUS_M, Viewpoint, rad

__all__ = ["PathPlanner", "PlannerConfig"]

FloatArray = NDArray[np.float64]

KNOT_SPACING_S = 0.0025
"""Seconds between the knots of a planned path (before speed governing)."""
MIN_KNOTS = 9
MAX_KNOTS = 4001
SPEED_MARGIN = 2e-3
"""Paths are planned at ``(1 - SPEED_MARGIN)`` of each limit, so interpolation never crosses it."""
REST_SPEED = 1e-9
"""Below this speed (rad/s, m/s) a path counts as at rest when re-planned."""
GOVERNOR_PASSES = 4
"""How often a re-timed path is checked between its knots (and its fast intervals slowed) at most."""
HANDOVER_BRAKE_FACTOR = 3.0
"""A re-plan's hand-over lasts at least ``3 v / a``: twice the time a smoothstep ramp needs to
brake the old speed ``v`` at the top acceleration ``a`` (``1.5 v / a``)."""


@dataclass(frozen=True)
class PlannerConfig:
    """Limits and shape of the camera's flights (degrees at the edges, as in configs and the CLI).

    ``max_speed_deg_s``: top angular speed of the view direction, deg/s. ``max_accel_deg_s2``:
    top angular acceleration along the path, deg/s^2. ``profile``: the time profile, one of
    :data:`~telecam.camera.profiles.PROFILES`. ``radius``: the sphere radius of the views the
    modes choose without a model (random, dynamic), metres (the paper's 0.6 m); a flight ends at its
    goal's radius, clamped into the region's band. ``max_radial_speed``: m/s, for moves between radii (the radial
    ramp takes as long as the angular one). ``region``: where the camera may be.

    The defaults fly a 60 deg move in 0.98 s, no longer than flying it by hand with the trackpad
    at 45-60 deg/s (1.0-1.33 s at best), see ``docs/camera.md``.
    """

    max_speed_deg_s: float = 100.0
    max_accel_deg_s2: float = 400.0
    profile: ProfileName = "smooth-trapezoid"
    radius: float = DEFAULT_RADIUS_M
    max_radial_speed: float = 0.2
    region: FeasibleRegion = field(default=DEFAULT_REGION)

    def __post_init__(self) -> None:
        for name in ("max_speed_deg_s", "max_accel_deg_s2", "radius", "max_radial_speed"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value) or value <= 0:
                raise ConfigError(f"planner: {name} must be a finite number > 0, got {value!r}")
        if self.profile not in PROFILES:
            raise UnknownChoiceError("time profile", self.profile, PROFILES)
        if not isinstance(self.region, FeasibleRegion):
            raise ConfigError(f"planner: region must be a FeasibleRegion, got {self.region!r}")
        lo, hi = self.region.radius - self.region.radius_tolerance, self.region.radius + self.region.radius_tolerance
        if not lo <= self.radius <= hi:
            raise ConfigError(f"planner: radius {self.radius} m is outside the region's band [{lo:g}, {hi:g}] m")

    @property
    def max_speed(self) -> float:
        """Top angular speed, rad/s."""
        return float(rad(self.max_speed_deg_s))

    @property
    def max_accel(self) -> float:
        """Top angular acceleration, rad/s^2."""
        return float(rad(self.max_accel_deg_s2))

    @property
    def max_radial_accel(self) -> float:
        """Top radial acceleration, m/s^2 (same ramp time as the angular motion)."""
        return self.max_radial_speed * self.max_accel / self.max_speed


class PathPlanner:
    """Plans :class:`~telecam.camera.path.CameraPath` flights within a :class:`PlannerConfig`.

    >>> planner = PathPlanner()
    >>> path = planner.plan(Viewpoint.from_degrees(55, -30), Viewpoint.from_degrees(55, 45.235))
    >>> round(path.duration, 3)  # a 60 deg move: 0.6 s cruising at 100 deg/s, plus a 0.375 s ramp
    0.976
    >>> [round(x, 3) for x in path.sample(path.duration).degrees]
    [55.0, 45.235]
    """

    def __init__(self, config: PlannerConfig | None = None) -> None:
        self.config = config if config is not None else PlannerConfig()
        c = self.config
        self._limits = (c.max_speed * (1 - SPEED_MARGIN), c.max_accel * (1 - SPEED_MARGIN))
        self._radial_limits = (c.max_radial_speed * (1 - SPEED_MARGIN), c.max_radial_accel * (1 - SPEED_MARGIN))

    def __repr__(self) -> str:
        return f"PathPlanner({self.config!r})"

    @property
    def region(self) -> FeasibleRegion:
        return self.config.region

    # -- points --------------------------------------------------------------------------------
    def start_point(self, view: Viewpoint) -> FloatArray:
        """``(theta, phi, r)`` of a current view, clamped into the region and the radius band."""
        theta, phi = self.region.clamp(view.theta, view.phi)
        return np.array([float(theta), float(phi), float(self.region.clamp_radius(view.r))])

    def goal_point(self, view: Viewpoint) -> FloatArray:
        """``(theta, phi, r)`` of a goal view: clamped into the region and its radius band (a robot's
        camera may reach a direction only at another radius of the band than the usual one)."""
        return self.start_point(view)

    # -- planning ------------------------------------------------------------------------------
    def plan(self, current: Viewpoint, goal: Viewpoint) -> CameraPath:
        """A flight from rest at ``current`` to rest at ``goal`` (both clamped into the region)."""
        return self._from_rest(self.start_point(current), self.goal_point(goal))

    def move_time(self, current: Viewpoint, goal: Viewpoint) -> float:
        """Seconds a flight from rest at ``current`` to ``goal`` takes."""
        return self._rest_duration(self.start_point(current), self.goal_point(goal))

    def replan(self, path: CameraPath, t: float, goal: Viewpoint) -> CameraPath:
        """A new flight to ``goal`` that continues ``path`` from its state at ``t`` seconds.

        The new path's ``t = 0`` is the old path's ``t``; position and velocity are continuous
        there. A path that has arrived (or not started) is re-planned as a flight from rest.
        """
        t0 = float(np.clip(t, 0.0, path.duration))
        p0, v0 = path.state(t0)
        g = self.goal_point(goal)
        if t0 >= path.duration or float(np.max(np.abs(v0))) < REST_SPEED:
            return self._from_rest(p0, g)
        dist = (route_between(p0[:2], g[:2], self.region).length, abs(float(g[2] - p0[2])))
        speed = (float(angular_speed(p0, v0)), abs(float(v0[2])))
        lims = (self._limits, self._radial_limits)
        brake = max(HANDOVER_BRAKE_FACTOR * s / lim[1] for s, lim in zip(speed, lims, strict=True))
        duration = max(brake, self._rest_duration(p0, g))
        prof_a, prof_r = (self._profile(d, lim, duration) for d, lim in zip(dist, lims, strict=True))
        n = int(np.clip(np.ceil(duration / KNOT_SPACING_S) + 1, MIN_KNOTS, MAX_KNOTS))
        tau = np.linspace(0.0, duration, n)
        o, o_dot = path.state(t0 + tau)
        m = np.stack([prof_a.fraction(tau)] * 2 + [prof_r.fraction(tau)], axis=-1)
        m_dot = np.stack([prof_a.rate(tau)] * 2 + [prof_r.rate(tau)], axis=-1)
        q = (1.0 - m) * o + m * g
        q_dot = (1.0 - m) * o_dot + m_dot * (g - o)
        q[-1], q_dot[-1] = g, 0.0
        return self._governed(tau, q, q_dot)

    # -- internals -----------------------------------------------------------------------------
    def _profile(self, distance: float, limits: tuple[float, float], duration: float) -> TimeProfile:
        if distance == 0.0:
            return TimeProfile(self.config.profile, duration)
        return time_profile(self.config.profile, distance, *limits, min_duration=duration)

    def _profiles(self, angle: float, radial: float) -> tuple[TimeProfile, TimeProfile]:
        return (
            time_profile(self.config.profile, angle, *self._limits),
            time_profile(self.config.profile, radial, *self._radial_limits),
        )

    def _rest_duration(self, p0: FloatArray, g: FloatArray) -> float:
        """Seconds of a flight from rest at ``p0`` to ``g`` (``(theta, phi, r)``)."""
        angle, radial = route_between(p0[:2], g[:2], self.region).length, abs(float(g[2] - p0[2]))
        return max(p.duration for p in self._profiles(angle, radial))

    def _from_rest(self, p0: FloatArray, g: FloatArray) -> CameraPath:
        route = route_between(p0[:2], g[:2], self.region)
        total, radial = route.length, abs(float(g[2] - p0[2]))
        duration = max(p.duration for p in self._profiles(total, radial))
        if duration == 0.0:
            return CameraPath.hold(g, self.region)
        prof_a = self._profile(total, self._limits, duration)
        prof_r = self._profile(radial, self._radial_limits, duration)
        n = int(np.clip(np.ceil(duration / KNOT_SPACING_S) + 1, MIN_KNOTS, MAX_KNOTS))
        t = np.linspace(0.0, duration, n)
        points, velocities = np.empty((n, 3)), np.zeros((n, 3))
        if total > 0.0:
            angles, tangent = route.at(route.u_at(total * prof_a.fraction(t)))
            stretch = np.maximum(angular_speed(angles, tangent), 1e-15)  # d(arc)/du
            points[:, :2] = angles
            velocities[:, :2] = tangent * (total * prof_a.rate(t) / stretch)[:, None]
        else:
            points[:, :2] = p0[:2]
        points[:, 2] = p0[2] + prof_r.fraction(t) * (g[2] - p0[2])
        velocities[:, 2] = prof_r.rate(t) * (g[2] - p0[2])
        points[0], points[-1] = p0, g
        return CameraPath(t, points, velocities, self.region)

    def _governed(self, tau: FloatArray, q: FloatArray, q_dot: FloatArray) -> CameraPath:
        """Re-time ``q(tau)`` so that no speed exceeds its limit: ``dt/dtau = max(1, speed / limit)``.

        The governed limit is raised to the speed at ``tau = 0`` (itself within the configured
        limit), so the hand-over keeps the old velocity exactly.
        """
        speed, radial = angular_speed(q, q_dot), np.abs(q_dot[:, 2])
        c = self.config
        limit = max(self._limits[0], min(float(speed[0]), c.max_speed))
        radial_limit = max(self._radial_limits[0], min(float(radial[0]), c.max_radial_speed))
        factor = np.maximum.reduce([np.ones_like(tau), speed / limit, radial / radial_limit])
        dt = 0.5 * (factor[1:] + factor[:-1]) * np.diff(tau)
        velocities = q_dot / factor[:, None]
        for _ in range(GOVERNOR_PASSES):  # the cubic between two knots can outrun both where the path turns hard
            path = CameraPath(np.concatenate([[0.0], np.cumsum(dt)]), q, velocities, self.region)
            over = path.speed(path.times[:-1] + 0.5 * dt) / c.max_speed
            if not np.any(over > 1.0 - 0.5 * SPEED_MARGIN):
                break
            dt = dt * np.maximum(1.0, over / (1.0 - SPEED_MARGIN))  # slower there; the knots as they were
        return path
