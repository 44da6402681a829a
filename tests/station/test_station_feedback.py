"""What the station tells the operator (issue 19) without a browser: the predictions' rank and
relative confidence, the gravity-aligned motion frame, where each key moves the gripper on the
video, and that the view stands still while the gripper drives."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.camera.alternatives import relative_confidence
from telecam.cli import build_parser
from telecam.cli.fields import config_kwargs
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import Viewpoint
from telecam.sim.constants import FOVY_DEG
from telecam.sim.scripted import go_to
from telecam.sim.viewing import view_axes
from telecam.station.config import StationConfig
from telecam.station.motion import HINT_STEP_M, motion_axes, project
from telecam.station.protocol import CameraInput, Control, GripperInput, NextView, Request, Toggle
from tests.station.station_helpers import FixedPredictor, Harness

VIEWS = [
    (Viewpoint.from_degrees(40.0, 70.0), 0.02),
    (Viewpoint.from_degrees(75.0, -30.0), 0.01),
    (Viewpoint.from_degrees(55.0, 10.0), 0.005),
]  # all three in the region and the camera arm's reach


def grip(seq: int, move=(0.0, 0.0, 0.0)) -> Control:
    return Control(seq, GripperInput(True, move, 0.0))


def test_relative_confidence_is_the_softmax_of_the_raw_scores() -> None:
    p = np.array([0.9, 0.2, 1e-6])
    z = np.log(p / (1 - p))
    assert relative_confidence(p) == pytest.approx(list(np.exp(z) / np.exp(z).sum()))
    assert sum(relative_confidence([1e-9, 1e-10])) == pytest.approx(1.0) and relative_confidence([]) == []
    assert relative_confidence([1.0, 0.0]) == pytest.approx([1.0, 0.0])  # clipped, not infinite
    with pytest.raises(ConfigError, match="finite"):
        relative_confidence([0.5, float("nan")])


def test_a_prediction_says_its_rank_and_share_and_the_record_keeps_the_raw_score() -> None:
    with Harness(predictor=FixedPredictor(VIEWS), alternatives=3) as h:
        s = h.session
        s.submit(Request(1))
        h.run(0.2)
        s.submit(NextView(2))
        h.run(0.2)
        first, second = h.of_type("prediction")
        shares = relative_confidence([v for _, v in VIEWS])
        assert (first["rank"], first["score"], first["confidence"]) == (1, 0.02, pytest.approx(shares[0], abs=1e-4))
        assert (second["rank"], second["index"], second["score"]) == (2, 1, 0.01)
        assert second["confidence"] == pytest.approx(shares[1], abs=1e-4)
        h.run(1.5)
        s.submit(Toggle(3))
        h.run(0.2)
        (record,) = h.records
        assert record.meta["predicted_score"] == 0.01 and record.meta["model_version"] == 7


@pytest.mark.parametrize("frame", ["view", "gravity"])
def test_w_moves_up_in_the_image_or_straight_up_in_the_gravity_frame(frame) -> None:
    with Harness(motion_frame=frame, task="top-place") as h:
        s = h.session
        axes = view_axes(s.workplace.camera_view)
        start = s.workplace.gripper().position
        s.submit(grip(1, (0.0, 1.0, 0.0)))
        h.run(0.5)
        d = s.workplace.gripper().position - start
        assert np.linalg.norm(d) > 0.025
        if frame == "gravity":
            assert np.hypot(d[0], d[1]) < 0.02 * d[2]  # along world +z only
        else:
            assert d @ axes[:, 1] > 0.98 * np.linalg.norm(d) and np.hypot(d[0], d[1]) > 0.2 * np.linalg.norm(d)


def test_the_gravity_axes_are_a_right_handed_frame_with_the_views_right() -> None:
    rng = np.random.default_rng(0)
    for theta, phi in zip(rng.uniform(5, 175, 50), rng.uniform(-180, 180, 50), strict=True):
        view = view_axes(Viewpoint.from_degrees(theta, phi))
        g = motion_axes(view, "gravity")
        assert g.T @ g == pytest.approx(np.eye(3), abs=1e-12) and np.linalg.det(g) == pytest.approx(1.0)
        assert g[:, 0] == pytest.approx(view[:, 0]) and g[:, 1] == pytest.approx([0.0, 0.0, 1.0])
        assert g[:, 2] @ view[:, 2] > 0  # back: towards the camera
    assert motion_axes(view, "view") == pytest.approx(view)
    with pytest.raises(UnknownChoiceError, match="choose one of: gravity, view"):
        motion_axes(view, "tool")


def test_the_status_says_where_the_gripper_is_and_where_each_key_moves_it_in_the_image() -> None:
    with Harness(task="top-place", width=320, height=180) as h:
        s = h.session
        motion = s.status()["motion"]
        wp = s.workplace
        g = wp.gripper().position
        assert motion["frame"] == "view"
        assert motion["at"] == pytest.approx(project(g, wp.camera_position, wp.camera_frame, FOVY_DEG, 16 / 9)[0],
                                             abs=1e-4)  # fmt: skip
        right, up, back = (np.array(a) for a in motion["axes"])
        assert right[0] > 0 and abs(right[1]) < 1e-3 and up[1] < 0 and abs(up[0]) < 1e-3  # D right, W up (y down)
        assert np.hypot(*back) < 0.5 * np.hypot(*up)  # F: towards the camera, foreshortened
        step = HINT_STEP_M / np.linalg.norm(g - wp.camera_position) / (2 * np.tan(np.radians(FOVY_DEG) / 2))
        assert -up[1] == pytest.approx(step, rel=0.1)  # a 4 cm step seen from the camera's distance


def test_the_motion_frame_is_a_serve_flag_checked_once() -> None:
    args = build_parser().parse_args(["serve", "--motion-frame", "gravity"])
    assert StationConfig(**config_kwargs(StationConfig, args)).motion_frame == "gravity"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["serve", "--motion-frame", "tool"])
    with pytest.raises(UnknownChoiceError, match="motion frame 'tool'; choose one of: gravity, view"):
        StationConfig(motion_frame="tool")


@pytest.mark.parametrize("mode", ["manual", "assist", "auto", "random"])
def test_the_view_stands_still_while_the_gripper_drives_and_recentres_on_a_pushed_cube(mode) -> None:
    """Issue 19, item 6, measured: the camera does not move while the gripper drives, even when it
    pushes the cube; the camera's next move looks at the cube where it now is (a jump of the push)."""
    with Harness(mode=mode, task="top-place") as h:
        s, wp = h.session, h.session.workplace
        cube = wp.target().position.copy()
        go_to(wp, cube + np.array([-0.06, 0.0, 0.0]), 0.0)  # beside the cube, at its height
        wp.end_gripper_hold()
        camera, look = wp.camera_position.copy(), Viewpoint.from_offset(wp.camera_position - cube)
        s.submit(grip(1, (1.0, 0.0, 0.0)))  # drive the gripper through the cube: it is pushed
        shift = 0.0
        for _ in range(30):
            s.step(1 / 30)
            shift = max(shift, float(np.linalg.norm(wp.camera_position - camera)))
        s.submit(Control(2))
        h.run(0.3)
        pushed = wp.target().position - cube
        assert shift == 0.0 and np.linalg.norm(pushed) > 0.01
        s.submit(Control(3, camera=CameraInput(True, (0.0, 0.0))))  # the camera trigger alone: no move
        h.run(0.1)
        assert np.linalg.norm(wp.camera_position - camera) == 0.0
        s.submit(Request(4) if mode != "manual" else Control(4, camera=CameraInput(True, (1.0, 0.0))))
        h.run(0.1)
        centre = wp.camera_position - wp.camera_view.r * wp.camera_view.direction
        assert centre == pytest.approx(wp.target().position, abs=1e-9)  # re-centred on the pushed cube
        assert look.r == pytest.approx(wp.camera_view.r)
