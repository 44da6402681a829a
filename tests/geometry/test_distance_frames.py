import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from telecam.geometry import (
    angle_between,
    angle_to_path,
    canonical_frame,
    equivalent_frames,
    quat_from_yaw,
    quat_multiply,
    quat_to_matrix,
    quat_to_yaw,
    rot_z,
    spherical_to_directions,
)


def test_angle_between_small_and_large() -> None:
    assert np.degrees(angle_between([1, 0, 0], [1, 1e-8, 0])) == pytest.approx(0.0, abs=1e-5)
    assert np.degrees(angle_between([1, 0, 0], [-1, 0, 0])) == pytest.approx(180.0)


def test_angle_to_path_measures_the_arc_not_only_the_samples() -> None:
    path = spherical_to_directions(np.radians([90, 90]), np.radians([0, 90]))
    mid = spherical_to_directions(np.radians(90), np.radians(45))
    above = spherical_to_directions(np.radians(80), np.radians(45))
    assert np.degrees(angle_to_path(mid[None], path))[0] == pytest.approx(0.0, abs=1e-9)
    assert np.degrees(angle_to_path(above[None], path))[0] == pytest.approx(10.0, abs=1e-9)
    # sample-only distance would be ~45 deg
    assert np.degrees(angle_between(mid, path).min()) == pytest.approx(45.0)
    # beyond the ends, distance is to the end point
    past = spherical_to_directions(np.radians(90), np.radians(120))
    assert np.degrees(angle_to_path(past[None], path))[0] == pytest.approx(30.0)


def test_angle_to_single_point_path() -> None:
    p = spherical_to_directions(np.radians(60), 0.0)
    q = spherical_to_directions(np.radians(50), 0.0)
    assert np.degrees(angle_to_path(q[None], p[None]))[0] == pytest.approx(10.0)


@given(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi))
def test_yaw_quaternions(a: float, b: float) -> None:
    q = quat_multiply(quat_from_yaw(a), quat_from_yaw(b))
    assert np.cos(quat_to_yaw(q) - (a + b)) == pytest.approx(1.0)
    assert quat_to_matrix(quat_from_yaw(a)) == pytest.approx(rot_z(a), abs=1e-12)


def test_equivalent_frames_of_a_cube() -> None:
    frames = equivalent_frames(quat_from_yaw(0.3), 4)
    assert frames.shape == (4, 3, 3)
    yaws = np.degrees(np.arctan2(frames[:, 1, 0], frames[:, 0, 0]))
    assert np.sort(np.mod(yaws - np.degrees(0.3), 360)) == pytest.approx([0, 90, 180, 270])


@given(st.floats(-np.pi, np.pi), st.floats(-np.pi, np.pi), st.integers(1, 6))
def test_canonical_frame_is_invariant_under_the_symmetry(yaw: float, view_phi: float, n: int) -> None:
    view = spherical_to_directions(1.0, view_phi)
    f = canonical_frame(quat_from_yaw(yaw), n, view)
    local = f.T @ view
    assert -np.pi / n - 1e-9 <= np.arctan2(local[1], local[0]) < np.pi / n + 1e-9
    # rotating the target by one symmetry step gives the same frame (up to the boundary)
    g = canonical_frame(quat_from_yaw(yaw + 2 * np.pi / n), n, view)
    if abs(abs(np.arctan2(local[1], local[0])) - np.pi / n) > 1e-6:
        assert g == pytest.approx(f, abs=1e-9)
