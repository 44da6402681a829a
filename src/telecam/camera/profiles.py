"""Time profiles of a camera move: how the travelled fraction of a path grows with time.

A profile maps time ``t`` in ``[0, T]`` seconds to the fraction ``m(t)`` of the path covered,
from ``m(0) = 0`` at rest to ``m(T) = 1`` at rest, with continuous velocity and acceleration
(no jumps). Two shapes, chosen by name (the planner's ``profile`` setting):

- ``"smooth-trapezoid"``: accelerate, cruise at the top speed, decelerate; each ramp's velocity
  follows a smoothstep (``3x^2 - 2x^3``), so the acceleration is continuous. The peak speed is
  ``1 / (1 - f)`` times the mean speed, where ``f`` is the ramp fraction of the duration.
- ``"minimum-jerk"``: ``m(s) = 10 s^3 - 15 s^4 + 6 s^5`` (Flash & Hogan), peak speed 1.875 times
  the mean; the smoothest, but slower than the trapezoid for the same top speed.

:func:`time_profile` finds the shortest duration that keeps a move of a given length within a
top speed and a top acceleration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError, UnknownChoiceError

__all__ = ["PROFILES", "ProfileName", "TimeProfile", "time_profile"]

ProfileName = Literal["smooth-trapezoid", "minimum-jerk"]
PROFILES: tuple[ProfileName, ...] = ("smooth-trapezoid", "minimum-jerk")

MINIMUM_JERK_PEAK_SPEED = 1.875
"""Peak of ``dm/ds`` for the minimum-jerk profile (at ``s = 1/2``)."""
MINIMUM_JERK_PEAK_ACCEL = 10.0 / np.sqrt(3.0)
"""Peak of ``|d^2m/ds^2|`` for the minimum-jerk profile (at ``s = 1/2 +- sqrt(3)/6``)."""
SMOOTHSTEP_PEAK_SLOPE = 1.5
"""Peak slope of the smoothstep ramp ``3x^2 - 2x^3``: a ramp of duration ``t_r`` to speed ``V``
accelerates at most ``1.5 V / t_r``."""


@dataclass(frozen=True)
class TimeProfile:
    """The time law of one move: ``fraction(t)`` of the path covered after ``t`` seconds.

    ``duration`` ``T`` in seconds (0 for a move of length 0); ``ramp`` the fraction of ``T`` spent
    accelerating (and again decelerating) for ``"smooth-trapezoid"``, in ``(0, 0.5]``; unused by
    ``"minimum-jerk"``.

    >>> p = TimeProfile("minimum-jerk", 2.0)
    >>> float(p.fraction(1.0)), float(p.rate(1.0))
    (0.5, 0.9375)
    """

    name: ProfileName
    duration: float
    ramp: float = 0.5

    def __post_init__(self) -> None:
        if self.name not in PROFILES:
            raise UnknownChoiceError("time profile", self.name, PROFILES)
        if not (np.isfinite(self.duration) and self.duration >= 0.0):
            raise ConfigError(f"time profile: duration must be finite seconds >= 0, got {self.duration}")
        if not (np.isfinite(self.ramp) and 0.0 < self.ramp <= 0.5):
            raise ConfigError(f"time profile: ramp fraction must be in (0, 0.5], got {self.ramp}")

    def _phase(self, t: ArrayLike) -> NDArray[np.float64]:
        if self.duration == 0.0:
            return np.ones_like(np.asarray(t, dtype=np.float64))
        return np.clip(np.asarray(t, dtype=np.float64) / self.duration, 0.0, 1.0)

    def fraction(self, t: ArrayLike) -> NDArray[np.float64]:
        """Fraction of the path covered at ``t`` seconds, in ``[0, 1]``; any shape."""
        s = self._phase(t)
        if self.name == "minimum-jerk":
            return s**3 * (10.0 + s * (-15.0 + 6.0 * s))
        f = self.ramp

        def covered(u: NDArray[np.float64]) -> NDArray[np.float64]:  # at unit cruise speed, for u <= 1/2
            x = np.minimum(u / f, 1.0)
            return f * (x**3 - 0.5 * x**4) + np.maximum(u - f, 0.0)

        total = 1.0 - f
        return np.where(s <= 0.5, covered(s), total - covered(1.0 - s)) / total

    def rate(self, t: ArrayLike) -> NDArray[np.float64]:
        """``d fraction / dt`` in 1/s at ``t`` seconds (0 outside ``[0, T]``); any shape."""
        t = np.asarray(t, dtype=np.float64)
        if self.duration == 0.0:
            return np.zeros_like(t)
        s = self._phase(t)
        inside = (t >= 0.0) & (t <= self.duration)
        if self.name == "minimum-jerk":
            v = 30.0 * s**2 * (1.0 - s) ** 2
        else:
            x = np.minimum(np.minimum(s, 1.0 - s) / self.ramp, 1.0)
            v = (3.0 * x**2 - 2.0 * x**3) / (1.0 - self.ramp)
        return np.where(inside, v / self.duration, 0.0)


def time_profile(
    name: ProfileName, distance: float, max_speed: float, max_accel: float, min_duration: float = 0.0
) -> TimeProfile:
    """The fastest profile of shape ``name`` for a move of ``distance`` within the limits.

    ``distance`` and the limits share one unit (e.g. radians, rad/s, rad/s^2). The result never
    exceeds ``max_speed`` or ``max_accel`` and lasts at least ``min_duration`` seconds (when
    ``distance > 0``).

    >>> round(time_profile("minimum-jerk", 1.0, 1.0, 100.0).duration, 6)
    1.875
    >>> p = time_profile("smooth-trapezoid", 60.0, 100.0, 400.0)  # degrees: cruises at 100 deg/s
    >>> round(p.duration, 3), round(p.ramp, 3)
    (0.975, 0.385)
    """
    if name not in PROFILES:
        raise UnknownChoiceError("time profile", name, PROFILES)
    for label, value, bound in (
        ("distance", distance, ">= 0"),
        ("max_speed", max_speed, "> 0"),
        ("max_accel", max_accel, "> 0"),
    ):
        if not np.isfinite(value) or value < 0 or (bound == "> 0" and value == 0):
            raise ConfigError(f"time profile: {label} must be finite and {bound}, got {value}")
    if distance == 0.0:
        return TimeProfile(name, 0.0)
    if name == "minimum-jerk":
        t = max(MINIMUM_JERK_PEAK_SPEED * distance / max_speed, np.sqrt(MINIMUM_JERK_PEAK_ACCEL * distance / max_accel))
        return TimeProfile(name, float(max(t, min_duration)))
    ramp_time = SMOOTHSTEP_PEAK_SLOPE * max_speed / max_accel  # time to reach the top speed
    if distance >= max_speed * ramp_time:  # two ramps cover max_speed * ramp_time together
        t = distance / max_speed + ramp_time
    else:  # too short to reach the top speed: two ramps, no cruise
        ramp_time = float(np.sqrt(SMOOTHSTEP_PEAK_SLOPE * distance / max_accel))
        t = 2.0 * ramp_time
    if t < min_duration:  # stretch uniformly: same shape, lower speed and acceleration
        ramp_time *= min_duration / t
        t = min_duration
    return TimeProfile(name, float(t), float(min(ramp_time / t, 0.5)))
