"""IoU and trial measures: values known by construction."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from telecam.errors import ConfigError
from telecam.geometry.rotations import quat_from_yaw, quat_multiply
from telecam.sim import TrialResult, placement_iou, polygon_iou, square, top_face


@given(
    s=st.floats(0.01, 1.0),
    frac=st.floats(0.0, 0.99),
    yaw=st.floats(-np.pi, np.pi),
)
def test_offset_squares_have_iou_s_minus_d_over_s_plus_d(s: float, frac: float, yaw: float) -> None:
    d = frac * s
    offset = d * np.array([np.cos(yaw), np.sin(yaw)])  # along the squares' own x axis
    iou = polygon_iou(square([0.0, 0.0], yaw, s), square(offset, yaw, s))
    assert iou == pytest.approx((s - d) / (s + d), rel=1e-6, abs=1e-9)


def test_square_turned_45_degrees_has_iou_one_over_sqrt2() -> None:
    assert polygon_iou(square([0, 0], 0.0), square([0, 0], np.pi / 4)) == pytest.approx(1 / np.sqrt(2))


def test_top_face_of_a_cube_on_its_side_and_tilted() -> None:
    on_side = quat_multiply(quat_from_yaw(0.3), [np.cos(np.pi / 4), np.sin(np.pi / 4), 0.0, 0.0])
    face, z = top_face([0.0, 0.0, 0.025], on_side, 0.05)
    assert z == pytest.approx(0.05) and face.area == pytest.approx(0.0025)
    tilt = 0.2
    face, _ = top_face([0.0, 0.0, 0.025], [np.cos(tilt / 2), np.sin(tilt / 2), 0.0, 0.0], 0.05)
    assert face.area == pytest.approx(0.0025 * np.cos(tilt))


def test_placement_counts_only_at_the_target_level() -> None:
    flat = [1.0, 0.0, 0.0, 0.0]
    assert placement_iou([0.0, 0.0, 0.075], flat, [0.0, 0.0], 0.0, 0.05) == pytest.approx(1.0)
    assert placement_iou([0.0, 0.0, 0.095], flat, [0.0, 0.0], 0.0, 0.05) == 0.0  # still held 2 cm up
    assert placement_iou([0.0, 0.0, 0.025], flat, [0.0, 0.0], 0.0, 0.05) == 0.0  # fell beside, on the table


def test_trial_result_validates_and_derives_manipulation_time() -> None:
    r = TrialResult("top-place", True, True, True, 0.8, task_time=10.0, camera_time=4.0)
    assert r.manipulation_time == pytest.approx(6.0)
    with pytest.raises(ConfigError):
        TrialResult("top-place", True, True, True, 1.5, 10.0, 4.0)
    with pytest.raises(ConfigError):
        TrialResult("top-place", True, True, True, 0.5, 1.0, 4.0)
