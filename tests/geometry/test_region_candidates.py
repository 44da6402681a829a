import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from telecam.errors import ConfigError
from telecam.geometry import CandidateSet, FeasibleRegion, angle_between, fibonacci_sphere


def test_default_region_is_the_papers() -> None:
    r = FeasibleRegion()
    assert (r.theta_min, r.theta_max, r.phi_min, r.phi_max, r.radius, r.radius_tolerance) == (30, 80, -50, 90, 0.6, 0.1)


@given(st.floats(-10, 10), st.floats(-10, 10))
def test_clamp_lands_inside_and_keeps_inside_points(theta: float, phi: float) -> None:
    r = FeasibleRegion()
    t, p = r.clamp(theta, phi)
    assert bool(r.contains(t, p))
    if bool(r.contains(theta, phi)):
        assert t == pytest.approx(theta) and p == pytest.approx(np.arctan2(np.sin(phi), np.cos(phi)))


def test_clamp_azimuth_goes_to_nearer_end() -> None:
    r = FeasibleRegion()
    _, p = r.clamp(np.radians(45), np.radians(-170))  # 120 deg below -50 ... 100 deg above 90 (wrapping)
    assert np.degrees(p) == pytest.approx(90.0)
    _, p = r.clamp(np.radians(45), np.radians(-60))
    assert np.degrees(p) == pytest.approx(-50.0)


def test_region_validates() -> None:
    with pytest.raises(ConfigError, match="theta_min"):
        FeasibleRegion(theta_min=80, theta_max=30)
    with pytest.raises(ConfigError, match="radius_tolerance"):
        FeasibleRegion(radius_tolerance=0.7)


def test_sample_is_seeded_and_inside() -> None:
    r = FeasibleRegion()
    t1, p1 = r.sample(np.random.default_rng(3), 500)
    t2, p2 = r.sample(np.random.default_rng(3), 500)
    assert np.array_equal(t1, t2) and np.array_equal(p1, p2)
    assert r.contains(t1, p1).all()


def test_fibonacci_is_near_uniform() -> None:
    p = fibonacci_sphere(2000)
    assert np.allclose(np.linalg.norm(p, axis=1), 1.0)
    assert np.abs(p.mean(axis=0)).max() < 1e-3
    # nearest-neighbour spacing is even: about sqrt(4 pi / n)
    nn = np.sort(np.degrees(angle_between(p[:200, None], p[None])), axis=1)[:, 1]
    assert nn.min() > 0.7 * nn.mean() and nn.max() < 1.3 * nn.mean()


def test_candidate_set_is_the_feasible_subset() -> None:
    c = CandidateSet()
    assert len(c) == c.directions.shape[0] == c.theta.shape[0]
    assert c.region.contains(c.theta, c.phi).all()
    # area fraction of the region: (cos 30 - cos 80) / 2 * 140 / 360 = 13.5 %
    assert len(c) == pytest.approx(2000 * 0.1346, rel=0.05)
    with pytest.raises(ConfigError, match="no candidate"):
        CandidateSet(3, FeasibleRegion(theta_min=40, theta_max=41, phi_min=0, phi_max=1))
