"""Time profiles: rest to rest, within the speed and acceleration limits, continuous."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.camera import PROFILES, ProfileName, TimeProfile, time_profile
from telecam.errors import ConfigError, UnknownChoiceError


def _fd(profile: TimeProfile, distance: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Times (dense in the ramps too), position, velocity and central-difference acceleration."""
    T, f = profile.duration, profile.ramp
    t = np.unique(
        np.concatenate([np.linspace(0, T, 20001), np.linspace(0, f * T, 2001), np.linspace((1 - f) * T, T, 2001)])
    )
    eps = 1e-7 * T
    accel = distance * (profile.rate(np.minimum(t + eps, T)) - profile.rate(np.maximum(t - eps, 0))) / (2 * eps)
    return t, distance * profile.fraction(t), distance * profile.rate(t), accel


@pytest.mark.parametrize("name", PROFILES)
@settings(max_examples=60, deadline=None)
@given(
    distance=st.floats(1e-4, 3.0),
    speed=st.floats(0.2, 5.0),
    accel=st.floats(0.5, 20.0),
)
def test_profile_is_rest_to_rest_within_limits(name: ProfileName, distance: float, speed: float, accel: float) -> None:
    p = time_profile(name, distance, speed, accel)
    _, x, v, a = _fd(p, distance)
    assert x[0] == 0.0 and x[-1] == pytest.approx(distance, rel=1e-12)
    assert v[0] == 0.0 and abs(v[-1]) < 1e-9 * speed
    assert np.all(np.diff(x) >= -1e-12 * distance), "the camera never moves backwards"
    assert v.max() <= speed * (1 + 1e-9)
    assert np.abs(a).max() <= accel * (1 + 1e-3)  # finite differences of an exact profile
    # The rate is the derivative of the fraction, by central differences at any time.
    eps = 1e-6 * p.duration
    tc = np.linspace(eps, p.duration - eps, 1001)
    slope = distance * (p.fraction(tc + eps) - p.fraction(tc - eps)) / (2 * eps)
    assert np.allclose(slope, distance * p.rate(tc), rtol=0, atol=1e-6 * speed)


@pytest.mark.parametrize("name", PROFILES)
def test_profile_is_the_fastest_within_limits(name: ProfileName) -> None:
    """One of the two limits is reached: the duration cannot be shortened."""
    distance, speed, accel = 1.2, 1.0, 3.0
    p = time_profile(name, distance, speed, accel)
    _, _, v, a = _fd(p, distance)
    assert max(v.max() / speed, np.abs(a).max() / accel) == pytest.approx(1.0, abs=2e-3)


def test_trapezoid_is_faster_than_minimum_jerk_for_the_same_limits() -> None:
    fast = time_profile("smooth-trapezoid", 1.0, 1.5, 6.0).duration
    smooth = time_profile("minimum-jerk", 1.0, 1.5, 6.0).duration
    assert fast < smooth


@pytest.mark.parametrize("name", PROFILES)
def test_min_duration_stretches_the_profile(name: ProfileName) -> None:
    p = time_profile(name, 0.5, 2.0, 10.0, min_duration=3.0)
    assert p.duration == 3.0
    _, x, v, _ = _fd(p, 0.5)
    assert x[-1] == pytest.approx(0.5) and v.max() < 2.0


def test_zero_distance_has_zero_duration() -> None:
    p = time_profile("smooth-trapezoid", 0.0, 1.0, 1.0)
    assert p.duration == 0.0 and float(p.fraction(0.0)) == 1.0 and float(p.rate(0.0)) == 0.0


def test_bad_profiles_are_config_errors() -> None:
    with pytest.raises(UnknownChoiceError, match="smooth-trapezoid"):
        time_profile("linear", 1.0, 1.0, 1.0)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="max_speed"):
        time_profile("minimum-jerk", 1.0, 0.0, 1.0)
    with pytest.raises(ConfigError, match="distance"):
        time_profile("minimum-jerk", float("nan"), 1.0, 1.0)
    with pytest.raises(ConfigError, match="ramp"):
        TimeProfile("smooth-trapezoid", 1.0, ramp=0.7)
