"""The session's logic without a server: alternating control, view requests, attempts, safety."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.data.record import ControlSequence
from telecam.geometry import Viewpoint, angle_between
from telecam.station.control import HOLD_TIMEOUT_S
from telecam.station.protocol import CameraInput, Control, GripperInput, NextView, Request, Reset, Toggle
from tests.station.station_helpers import FakeClock, Harness, right_up


def grip(seq: int, move=(0.0, 0.0, 0.0), yaw: float = 0.0, hold: bool = True) -> Control:
    return Control(seq, GripperInput(hold, move, yaw))


def cam(seq: int, direction=(0.0, 0.0), hold: bool = True) -> Control:
    return Control(seq, camera=CameraInput(hold, direction))


@pytest.mark.parametrize(("move", "axis"), [((1.0, 0.0, 0.0), "right"), ((0.0, 1.0, 0.0), "up")])
def test_gripper_moves_in_the_viewing_frame_captured_at_the_hold(move, axis) -> None:
    with Harness() as h:
        s = h.session
        right, up = right_up(s.workplace.camera_view)
        start = s.workplace.gripper().position
        s.submit(grip(1, move))
        h.run(0.5)
        d = s.workplace.gripper().position - start
        along, across = (right, up) if axis == "right" else (up, right)
        assert s.owner == "gripper"
        assert np.dot(d, along) > 0.025  # 0.5 s at 0.08 m/s: 4 cm asked
        assert abs(np.dot(d, across)) < 0.3 * np.dot(d, along)
        assert s.applied_seq == 1


def test_control_alternates_the_first_trigger_keeps_control() -> None:
    with Harness(mode="manual") as h:
        s = h.session
        s.submit(cam(1, (1.0, 0.0)))
        h.run(0.2)
        assert s.owner == "camera"
        view = s.workplace.camera_view
        g0 = s.workplace.gripper().position
        # the gripper trigger pressed while the camera has control: ignored, the camera goes on
        s.submit(Control(2, GripperInput(True, (1.0, 0.0, 0.0)), CameraInput(True, (1.0, 0.0))))
        h.run(0.4)
        assert s.owner == "camera"
        assert np.linalg.norm(s.workplace.gripper().position - g0) < 2e-3
        assert s.workplace.camera_view.phi > view.phi + np.radians(10)  # 45 deg/s to the right (+phi)
        # camera released: the gripper takes over and the camera stands still
        s.submit(grip(3, (1.0, 0.0, 0.0)))
        h.run(0.4)
        assert s.owner == "gripper"
        assert np.linalg.norm(s.workplace.gripper().position - g0) > 0.02
        phi = s.workplace.camera_view.phi
        h.run(0.2)
        assert s.workplace.camera_view.phi == pytest.approx(phi)


def test_view_request_flies_to_the_model_view_and_reports_its_version() -> None:
    with Harness(mode="auto") as h:
        s = h.session
        s.submit(Request(1))
        h.run(2.5)
        goal = Viewpoint.from_degrees(40.0, 70.0)
        assert float(angle_between(s.workplace.camera_view.direction, goal.direction)) < np.radians(1.0)
        (pred,) = h.of_type("prediction")
        assert pred["version"] == 7 and pred["alternatives"] == 2
        assert (pred["theta"], pred["phi"]) == pytest.approx((40.0, 70.0), abs=0.01)
        # N: the next, distinct alternative
        s.submit(NextView(2))
        h.run(2.5)
        other = Viewpoint.from_degrees(75.0, -30.0)
        assert float(angle_between(s.workplace.camera_view.direction, other.direction)) < np.radians(1.0)
        assert h.of_type("prediction")[-1]["why"] == "alternative"


def test_taking_the_gripper_stops_a_flight() -> None:
    with Harness(mode="auto") as h:
        s = h.session
        s.submit(Request(1))
        h.run(0.2)
        assert s.flying
        s.submit(grip(2))
        h.run(0.1)
        assert not s.flying and s.owner == "gripper"
        view = s.workplace.camera_view
        h.run(0.5)
        assert s.workplace.camera_view == view


@pytest.mark.parametrize("mode", ["manual", "dynamic"])
def test_modes_without_requests_refuse_them_and_go_on(mode) -> None:
    with Harness(mode=mode) as h:
        s = h.session
        view = s.workplace.camera_view
        s.submit(Request(1))
        h.run(0.3)
        assert "no view requests" in h.of_type("rejected")[0]["reason"]
        if mode == "manual":
            assert s.workplace.camera_view == view


def test_final_action_records_the_attempt_with_the_serving_version() -> None:
    with Harness(mode="assist") as h:
        s = h.session
        s.submit(Request(1))
        h.run(1.5)
        s.submit(cam(2, (0.0, 1.0)))  # a correction by hand
        h.run(0.3)
        s.submit(Control(3))
        s.submit(Toggle(4))
        h.run(0.1)
        (record,) = h.records
        assert isinstance(record, ControlSequence)
        assert ControlSequence.from_dict(record.to_dict()).id == record.id
        assert record.meta["camera_mode"] == "assist" and record.meta["model_version"] == 7
        assert record.sources is not None and "auto" in record.sources and record.sources[-1] == "manual"
        (trial,) = h.of_type("trial")
        assert trial["action"] == "pick" and trial["done"] and trial["record"] == record.id
        assert s.workplace.done


def test_an_unfinished_attempt_is_never_recorded() -> None:
    with Harness(mode="auto") as h:
        s = h.session
        s.submit(Request(1))
        h.run(1.0)
        s.submit(grip(2, (0.0, -1.0, 0.0)))
        h.run(0.3)
    assert h.records == []


def test_silent_holds_are_released() -> None:
    clock = FakeClock()
    with Harness(clock=clock) as h:
        s = h.session
        s.submit(grip(1, (1.0, 0.0, 0.0)))
        h.run(0.2)
        assert s.owner == "gripper"
        clock.now += HOLD_TIMEOUT_S + 0.1
        h.run(0.1)
        assert s.owner is None
        assert "released" in h.of_type("rejected")[-1]["reason"]
        p = s.workplace.gripper().position
        h.run(0.3)
        assert np.linalg.norm(s.workplace.gripper().position - p) < 2e-3


def test_bad_reset_is_refused_and_a_good_one_starts_a_new_trial() -> None:
    with Harness() as h:
        s = h.session
        s.submit(Reset(1, task="juggle"))
        h.run(0.1)
        assert "unknown task 'juggle'" in h.of_type("rejected")[0]["reason"]
        assert s.trial == 1
        s.submit(Reset(2, task="top-place", mode="manual"))
        h.run(0.1)
        assert (s.task, s.mode, s.trial, s.workplace.task) == ("top-place", "manual", 2, "top-place")
        frame = s.render()
        assert frame is not None and frame.shape == (36, 64, 3)


def test_stale_controls_are_ignored_and_release_restarts_the_count() -> None:
    with Harness() as h:
        s = h.session
        s.submit(grip(5, (1.0, 0.0, 0.0)))
        s.submit(grip(3, hold=False))  # older than the one applied: ignored
        h.run(0.1)
        assert s.owner == "gripper"
        s.release()
        h.run(0.1)
        assert s.owner is None and s.applied_seq == 0
        s.submit(grip(1, (1.0, 0.0, 0.0)))
        h.run(0.1)
        assert s.owner == "gripper" and s.applied_seq == 1


def test_the_camera_link_takes_one_settings_object_and_each_mode_its_own_fields() -> None:
    from telecam.camera import ManualCamera, ModeConfig
    from telecam.station.camera_link import CameraLink, alternatives_settings

    h = Harness()

    def link(mode: str, settings: ModeConfig) -> CameraLink:
        return CameraLink(mode, predictor=h.session.predictor, rng=np.random.default_rng(0), post=h.post,
                          reject=lambda reason: None, settings=settings)  # fmt: skip

    auto = link("auto", alternatives_settings(3))
    assert auto.offers_alternatives and auto.controller.config.alternatives == 3
    assert auto.controller.config.candidates == 64 and not auto.controller.config.mask_during_move
    masked = ModeConfig(mask_during_move=True, alternatives=2, manual_speed_deg_s=30.0)
    manual = link("manual", masked)  # the fields manual does not take are not handed to it
    assert isinstance(manual.controller, ManualCamera) and not manual.offers_alternatives
    assert manual.controller.config.manual_speed_deg_s == 30.0 and not manual.controller.config.mask_during_move
    random = link("random", masked)
    assert random.controller.config.mask_during_move and random.controller.config.alternatives == 0


class _Strip:
    """A toy reach: every view but those with ``lo < phi < hi`` (degrees)."""

    radii = (0.5, 0.6, 0.7)

    def __init__(self, lo: float, hi: float) -> None:
        self.lo, self.hi = lo, hi

    def reachable(self, view: Viewpoint, target: np.ndarray) -> bool:
        return not self.lo < view.degrees[1] < self.hi


@pytest.mark.parametrize(
    ("strip", "told"),
    [
        ((30.0, 50.0), "the camera arm cannot reach further: the flight ends at the last view it can take"),
        ((-180.0, 180.0), "view request: the camera arm can reach none of the model's best views"),
    ],
)
def test_the_page_is_told_when_the_camera_arm_cuts_a_flight_short_or_reaches_no_view(
    strip: tuple[float, float], told: str, monkeypatch: pytest.MonkeyPatch
) -> None:
    """On the two-arm workplace (the station's default): a flight from phi 20 to the model's view at
    phi 70 across an unreachable strip ends short of it, and a request with nothing in reach is refused."""
    from telecam.sim import Workplace
    from telecam.station.protocol import Request

    monkeypatch.setattr(Workplace, "reach", property(lambda self: _Strip(*strip)))
    with Harness() as h:
        assert h.config.rig == "ur" and h.session.wp.rig.rig == "ur"
        h.session.submit(Request(1))
        h.run(1.5)
        texts = [m.get("text") for m in h.of_type("notice")] + [m.get("reason") for m in h.of_type("rejected")]
        assert told in texts
        phi = h.session.wp.camera_view.degrees[1]
        assert (20.0 < phi <= 30.0 + 1e-6) if strip == (30.0, 50.0) else phi == pytest.approx(20.0)


def test_the_occlusion_penalty_reaches_the_camera_mode() -> None:
    from telecam.station.rules import FreePlay

    with Harness(occlusion_penalty=0.4) as h:
        assert FreePlay(h.config).camera_settings("assist").occlusion_penalty == 0.4
        assert h.session.camera.controller.config.occlusion_penalty == 0.4
