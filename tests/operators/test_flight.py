from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.geometry import DEFAULT_REGION, angle_between, spherical_to_directions
from telecam.operators.flight import Flight, segment

R = np.radians
theta = st.floats(30.0, 80.0)
phi = st.floats(-50.0, 90.0)


@settings(max_examples=60, deadline=None)
@given(theta, phi, theta, phi, st.booleans())
def test_segments_stay_in_the_region_at_bounded_speed_and_arrive(t0, p0, t1, p1, eight_way):
    a, b = R(np.array([t0, p0])), R(np.array([t1, p1]))
    step = float(R(5.0))
    rows = segment(a, b, step, eight_way)
    assert np.allclose(rows[-1], b)
    assert DEFAULT_REGION.contains(rows[:, 0], rows[:, 1], tol=1e-9).all()
    pts = spherical_to_directions(np.concatenate([[a], rows])[:, 0], np.concatenate([[a], rows])[:, 1])
    # the arc length is integrated over FINE pieces: steps hold the limit to within 0.2 %
    assert np.degrees(angle_between(pts[1:], pts[:-1])).max() <= 5.0 * 1.002


def test_eight_way_goes_diagonal_then_straight():
    rows = segment(R(np.array([40.0, 0.0])), R(np.array([70.0, 10.0])), float(R(2.0)), eight_way=True)
    d = np.diff(np.concatenate([[R(np.array([40.0, 0.0]))], rows]), axis=0)
    moving_phi = np.abs(d[:, 1]) > 1e-9
    assert moving_phi[0] and not moving_phi[-1], "first diagonal, then only theta"
    assert np.all(np.diff(moving_phi.astype(int)) <= 0), "once straight, it stays straight"


def test_flight_dwell_and_time_rows():
    f = Flight(R(np.array([50.0, 0.0])), speed=float(R(50.0)), eight_way=False)
    f.go(R(np.array([50.0, 30.0])))
    n = len(f.angles())
    f.dwell(0.5)
    assert len(f.angles()) == n + 5
    assert np.allclose(f.angles()[-1], R(np.array([50.0, 30.0])))
