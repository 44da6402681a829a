"""The camera log: r_Auto, camera movements and MPaI (paper Table 4), and telecam-sequence records."""

from __future__ import annotations

import json

import numpy as np
import pytest

from telecam.camera import CameraContext, CameraLog, CameraTick, Source, attempt_record, make_controller
from telecam.data import ControlSequence, dumps
from telecam.errors import DataError
from telecam.geometry import Viewpoint
from tests.camera.camera_helpers import DT, GRIPPER, TARGET, FixedPredictor, drive, make_state

VIEW = Viewpoint.from_degrees(60.0, 0.0)


def scripted_log(ticks: list[tuple[Source | None, bool]], dt: float = 0.1) -> CameraLog:
    """A log of ticks ``(source, gripper_stationary)``, ``dt`` seconds each."""
    log = CameraLog("assist")
    for i, (source, still) in enumerate(ticks):
        ctx = CameraContext(i * dt, VIEW, TARGET, GRIPPER, gripper_stationary=still)
        log.append(ctx, dt, CameraTick(VIEW, VIEW.position(TARGET), TARGET, source))
    return log


def test_r_auto_mpai_and_movements_from_a_scripted_session() -> None:
    a: tuple[Source | None, bool] = ("auto", True)
    m: tuple[Source | None, bool] = ("manual", True)
    still: tuple[Source | None, bool] = (None, True)
    grip: tuple[Source | None, bool] = (None, False)
    # Movement 1: 3 auto + 1 manual ticks; gripper moves; movement 2: 2 auto; gripper; movement 3: 1 manual.
    ticks = [a, a, a, m, still, grip, grip, a, still, a, grip, still, m]
    log = scripted_log(ticks)
    auto, manual = 0.1 * ticks.count(a), 0.1 * ticks.count(m)
    assert log.time_by("auto") == pytest.approx(auto) and log.time_by("manual") == pytest.approx(manual)
    assert log.r_auto() == pytest.approx(auto / (auto + manual))
    moves = log.movements()
    assert [(mv.t_auto, mv.t_manual) for mv in moves] == [
        (pytest.approx(0.3), pytest.approx(0.1)),
        (pytest.approx(0.2), 0.0),
        (0.0, pytest.approx(0.1)),
    ]
    assert moves[1].start == pytest.approx(0.7) and moves[1].end == pytest.approx(1.0)
    shares = [0.1 / 0.4, 0.0, 1.0]
    assert log.mpai() == pytest.approx(np.mean(shares))
    summary = log.summary()
    assert summary.mpai == log.mpai() and summary.r_auto == log.r_auto()
    assert summary.total == pytest.approx(auto + manual)


def test_ratios_are_none_without_camera_time() -> None:
    log = scripted_log([(None, True), (None, False)])
    assert log.r_auto() is None and log.mpai() is None and log.movements() == []


def test_assist_session_log_gives_the_paper_ratios(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    """Request, interrupt after 12 ticks, 8 manual ticks, gripper moves, second request to arrival."""
    cam = make_controller("assist", predictor=predictor)

    def inputs(i: int) -> dict[str, object]:
        return {
            "request": i in (0, 40),
            "manual": "N" if 12 <= i < 20 else None,
            "gripper_stationary": not 25 <= i < 35,
        }

    run = drive(cam, 200, start_view, inputs)
    second = [t.source for t in run.ticks[40:]].count("auto")
    assert second > 0 and run.ticks[40 + second - 1].event == "arrived"
    moves = cam.log.movements()
    assert len(moves) == 2
    assert moves[0].t_auto == pytest.approx(12 * DT) and moves[0].t_manual == pytest.approx(8 * DT)
    assert moves[1].manual_share == 0.0
    assert cam.log.r_auto() == pytest.approx((12 + second) / (12 + second + 8))
    assert cam.log.mpai() == pytest.approx((8 / 20 + 0.0) / 2)


def test_attempt_record_writes_the_trajectory_with_its_sources(
    start_view: Viewpoint, predictor: FixedPredictor
) -> None:
    cam = make_controller("assist", predictor=predictor)
    state = make_state(start_view)
    run = drive(
        cam, 90, start_view, lambda i: {"request": i == 0, "state": state, "manual": "S" if 30 <= i < 36 else None}
    )
    end = run.contexts[-1].time + DT + 0.5  # the final action, half a second after the last tick
    rec = attempt_record(cam.log, state, start=0.0, end=end, success=True, id="a-1", meta={"operator": "test"})
    moved = [t for t in run.ticks if t.source is not None]
    assert len(rec.trajectory) == 1 + len(moved) + 1
    assert np.allclose(rec.trajectory[0], [0.0, *state.camera])
    assert np.allclose(rec.trajectory[1:-1, 1:], [t.position for t in moved])
    assert rec.trajectory[-1, 0] == pytest.approx(end) and np.allclose(rec.trajectory[-1, 1:], moved[-1].position)
    assert rec.sources == ("auto", *(t.source for t in moved), "manual")
    assert rec.sources is not None and rec.sources.count("manual") == 6 + 1
    assert rec.meta == {"camera_mode": "assist", "operator": "test"} and rec.success and rec.task == "pick"
    again = ControlSequence.from_dict(json.loads(dumps(rec)))
    assert again.sources == rec.sources and np.allclose(again.trajectory, rec.trajectory, atol=1e-6)


def test_attempt_record_of_a_later_request_starts_at_its_state(predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor)
    first = drive(cam, 80, Viewpoint.from_degrees(70, -20), lambda i: {"request": i == 0})
    t_req = first.contexts[-1].time + DT
    state = make_state(first.last)
    predictor.views = [(Viewpoint.from_degrees(65.0, 10.0), 1.0)]  # the model now prefers another view
    second = drive(cam, 80, first.last, lambda i: {"request": i == 0, "state": state}, t0=t_req)
    rec = attempt_record(cam.log, state, start=t_req, success=False, id="a-2")
    assert rec.trajectory[0, 0] == 0.0 and np.all(np.diff(rec.trajectory[:, 0]) > 0)
    assert rec.trajectory[1, 0] == pytest.approx(DT), "only the second attempt's ticks"
    assert np.allclose(rec.final_offset, second.last.position(np.zeros(3)))
    assert rec.sources is not None and set(rec.sources) == {"auto"} and rec.success is False


def test_attempt_record_without_a_move_has_the_mode_source(start_view: Viewpoint) -> None:
    cam = make_controller("manual")
    drive(cam, 5, start_view)
    rec = attempt_record(cam.log, make_state(start_view), start=0.0, end=1.0, success=True, id="still")
    assert rec.sources == ("manual", "manual") and rec.duration == pytest.approx(1.0)


def test_attempt_record_goes_through_the_format_validation(start_view: Viewpoint) -> None:
    log = CameraLog("dynamic")
    ctx = CameraContext(0.0, start_view, TARGET, GRIPPER)
    log.append(ctx, DT, CameraTick(start_view, TARGET, GRIPPER, "auto"))  # a camera at the target itself
    with pytest.raises(DataError, match="coincides with the target"):
        attempt_record(log, make_state(start_view), start=0.0, success=True, id="bad")
    with pytest.raises(DataError, match="id"):
        attempt_record(CameraLog(), make_state(start_view), start=0.0, success=True, id="")


def test_records_from_a_step_quantised_clock_stay_in_time_order(start_view: Viewpoint) -> None:
    """A simulator advancing in physics steps may start a tick before the last one's ``time + dt``."""
    cam = make_controller("manual")
    view, ends = start_view, []
    for t, dt in [(0.0, 0.05), (0.01, 0.02), (0.034, 1 / 30), (0.066, 1 / 30), (0.1, 1 / 30)]:
        view = cam.update(CameraContext(t, view, TARGET, GRIPPER, manual="E"), dt).view
        ends.append(t + dt)
    rec = attempt_record(cam.log, make_state(start_view), start=0.0, success=True, id="quantised")
    assert np.all(np.diff(rec.trajectory[:, 0]) > 0)
    assert len(rec.trajectory) == 1 + len(ends) - 1, "the tick ending before the one before it was merged"
    assert np.allclose(rec.trajectory[1, 1:], cam.log[1].position), "merged: the later tick's position wins"
    assert np.allclose(rec.trajectory[-1, 1:], view.position(TARGET))
