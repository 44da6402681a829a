"""The five camera modes driven tick by tick, and the factory."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from telecam.camera import (
    MODES,
    AssistCamera,
    CameraContext,
    DynamicCamera,
    ManualCamera,
    RandomCamera,
    make_controller,
)
from telecam.data import ManipulationState
from telecam.errors import CommandError, ConfigError, UnknownChoiceError
from telecam.geometry import DEFAULT_REGION, Viewpoint, angle_between
from telecam.geometry.reach import ViewReach
from telecam.model.api import ScoredView
from tests.camera.camera_helpers import DT, GRIPPER, TARGET, FixedPredictor, Inputs, drive, make_state


def request_at(*ticks: int, **extra: object) -> Inputs:
    return lambda i: {"request": i in ticks, **extra}


# -- manual --------------------------------------------------------------------------------------
def test_manual_trackpad_moves_along_the_sphere_at_the_set_speed() -> None:
    cam = ManualCamera()
    start = Viewpoint.from_degrees(50.0, 0.0)
    run = drive(cam, 60, start, lambda i: {"manual": "E"})
    end = run.last
    assert end.theta == pytest.approx(start.theta), "east keeps the elevation"
    assert (end.phi - start.phi) * np.sin(start.theta) == pytest.approx(cam.config.manual_speed * 60 * DT)
    up = drive(ManualCamera(), 30, start, lambda i: {"manual": "N"}).last
    assert up.theta < start.theta and up.phi == pytest.approx(start.phi), "north moves the camera up"
    assert {t.source for t in run.ticks} == {"manual"}
    assert all(np.allclose(t.look_at, TARGET) and np.allclose(t.position, t.view.position(TARGET)) for t in run.ticks)


def test_manual_camera_slides_along_the_region_edge() -> None:
    run = drive(ManualCamera(), 240, Viewpoint.from_degrees(40.0, 0.0), lambda i: {"manual": "NE"})
    theta, phi = np.degrees([v.theta for v in run.views]), np.degrees([v.phi for v in run.views])
    assert theta.min() == pytest.approx(DEFAULT_REGION.theta_min) and phi.max() == pytest.approx(DEFAULT_REGION.phi_max)
    assert np.all(DEFAULT_REGION.contains(np.radians(theta), np.radians(phi)))


def test_manual_camera_is_still_without_input_and_ignores_requests(start_view: Viewpoint) -> None:
    run = drive(ManualCamera(), 10, start_view, request_at(2))
    assert all(t.source is None and t.event is None for t in run.ticks)
    assert run.last == start_view


# -- dynamic -------------------------------------------------------------------------------------
def test_dynamic_camera_follows_the_gripper_from_a_fixed_angle(start_view: Viewpoint) -> None:
    cam = DynamicCamera(np.random.default_rng(3))
    moving = [GRIPPER + np.array([0.01, -0.005, 0.002]) * i for i in range(20)]
    path = moving + [moving[-1]] * 5
    run = drive(cam, len(path), start_view, lambda i: {"gripper": path[i], "gripper_stationary": i >= 20})
    offsets = np.array([t.position - g for t, g in zip(run.ticks, path, strict=True)])
    assert np.allclose(offsets, offsets[0]), "a fixed offset from the gripper"
    assert all(np.allclose(t.look_at, g) for t, g in zip(run.ticks, path, strict=True)), "looks at the gripper"
    angle = cam.offset_view
    assert angle is not None and angle.r == pytest.approx(0.6)
    assert bool(DEFAULT_REGION.contains(angle.theta, angle.phi))
    assert [t.source for t in run.ticks[:20]] == ["auto"] * 20 and all(t.source is None for t in run.ticks[21:])
    assert all(t.view == angle and np.allclose(t.view.position(t.look_at), t.position) for t in run.ticks)


def test_dynamic_angle_is_seeded_and_redrawn_at_reset(start_view: Viewpoint) -> None:
    def angle(cam: DynamicCamera) -> Viewpoint:
        drive(cam, 1, start_view)
        assert cam.offset_view is not None
        return cam.offset_view

    a, b = DynamicCamera(np.random.default_rng(7)), DynamicCamera(np.random.default_rng(7))
    first = angle(a)
    assert first.degrees == pytest.approx(angle(b).degrees)
    a.reset()
    assert angle(a).degrees != pytest.approx(first.degrees)
    fixed = make_controller("dynamic", rng=0, dynamic_view=Viewpoint.from_degrees(45, 10, 0.5))
    assert angle(fixed).degrees == pytest.approx((45.0, 10.0))  # type: ignore[arg-type]


# -- random --------------------------------------------------------------------------------------
def test_random_camera_flies_to_a_uniformly_drawn_feasible_view(start_view: Viewpoint) -> None:
    cam = RandomCamera(np.random.default_rng(11))
    goals = []
    for k in range(300):
        cam.reset()
        run = drive(cam, 1, start_view, request_at(0), t0=float(k))
        assert run.ticks[0].event == "planned" and cam.path is not None
        goals.append(cam.path.goal)
    theta, phi = np.array([g.theta for g in goals]), np.array([g.phi for g in goals])
    assert np.all(DEFAULT_REGION.contains(theta, phi)) and all(g.r == pytest.approx(0.6) for g in goals)
    t0, t1, p0, p1 = DEFAULT_REGION.bounds_rad
    assert stats.kstest((theta - t0) / (t1 - t0), "uniform").pvalue > 1e-3
    assert stats.kstest((phi - p0) / (p1 - p0), "uniform").pvalue > 1e-3


def test_random_flight_arrives_and_masks_only_while_moving(start_view: Viewpoint) -> None:
    cam = make_controller("random", rng=5, mask_during_move=True)
    run = drive(cam, 150, start_view, request_at(3))
    moving = [i for i, t in enumerate(run.ticks) if t.source == "auto"]
    assert moving[0] == 3 and moving == list(range(3, moving[-1] + 1))
    assert all(run.ticks[i].masked for i in moving[:-1]) and not run.ticks[moving[-1]].masked
    assert run.ticks[moving[-1]].event == "arrived" and not any(t.masked for t in run.ticks[moving[-1] :])
    assert isinstance(cam, RandomCamera) and cam.path is not None
    assert run.last.degrees == pytest.approx(cam.path.goal.degrees)


def test_requests_are_ignored_while_the_gripper_moves(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    for cam in (make_controller("random", rng=1), make_controller("auto", predictor=predictor)):
        run = drive(cam, 20, start_view, request_at(2, gripper_stationary=False))
        assert run.ticks[2].event == "ignored" and all(t.source is None for t in run.ticks)
    assert predictor.calls == []


def test_random_views_are_reproducible_from_the_seed(start_view: Viewpoint) -> None:
    runs = [drive(make_controller("random", rng=42), 100, start_view, request_at(1, 50)) for _ in range(2)]
    assert [v.degrees for v in runs[0].views] == [v.degrees for v in runs[1].views]


# -- auto ----------------------------------------------------------------------------------------
def test_auto_flies_to_the_best_prediction_and_ignores_the_trackpad(
    start_view: Viewpoint, predictor: FixedPredictor
) -> None:
    cam = make_controller("auto", predictor=predictor)
    run = drive(cam, 120, start_view, lambda i: {"request": i == 0, "manual": "W" if 10 <= i < 20 else None})
    assert predictor.calls == [1]
    assert run.last.degrees == pytest.approx((40.0, 60.0)), "the 0.9-scored view"
    assert {t.source for t in run.ticks[:10]} == {"auto"} and cam.log.r_auto() == 1.0
    assert not any(t.masked for t in run.ticks), "masking is off by default"


def test_auto_request_needs_the_state(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor)
    with pytest.raises(CommandError, match="state"):
        cam.update(CameraContext(0.0, start_view, TARGET, GRIPPER, request=True), DT)


def test_a_new_request_midway_replans_without_a_velocity_jump(start_view: Viewpoint) -> None:
    views = iter([Viewpoint.from_degrees(40, 80), Viewpoint.from_degrees(75, -40)])

    class Changing:
        def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]:
            v = next(views)
            return [ScoredView(v, v.position(TARGET), 1.0)]

    cam = make_controller("auto", predictor=Changing())
    run = drive(cam, 200, start_view, request_at(0, 25))
    p = np.array([t.position for t in run.ticks])
    v = np.diff(p, axis=0) / DT
    jumps = np.linalg.norm(np.diff(v, axis=0), axis=1)
    assert np.linalg.norm(v[23]) > 0.3, "the camera was moving fast at the second request"
    assert jumps[22:26].max() < 3.0 * np.median(jumps[5:20]) + 1e-9, "no jump beyond the flight's own acceleration"
    assert run.last.degrees == pytest.approx((75.0, -40.0))


# -- assist --------------------------------------------------------------------------------------
def test_assist_hands_the_camera_over_at_once(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("assist", predictor=predictor)
    assert isinstance(cam, AssistCamera)
    run = drive(cam, 120, start_view, lambda i: {"request": i == 0, "manual": "S" if 15 <= i < 30 else None})
    assert [t.source for t in run.ticks[:15]] == ["auto"] * 15
    assert run.ticks[15].event == "interrupted" and run.ticks[15].source == "manual"
    before, at = run.ticks[14].view, run.ticks[15].view
    assert at.theta > before.theta and at.phi == pytest.approx(before.phi), "the operator's push, from where it was"
    assert all(t.source is None for t in run.ticks[30:]) and run.last == run.ticks[29].view, (
        "the flight does not resume"
    )
    assert cam.log.r_auto() == pytest.approx(15 / 30)


def test_assist_request_with_the_trackpad_pressed_is_manual(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    run = drive(
        make_controller("assist", predictor=predictor), 5, start_view, lambda i: {"request": True, "manual": "E"}
    )
    assert predictor.calls == [] and {t.source for t in run.ticks} == {"manual"}


# -- factory and validation ----------------------------------------------------------------------
@pytest.mark.parametrize("name", MODES)
def test_factory_builds_every_mode(name: str, predictor: FixedPredictor, start_view: Viewpoint) -> None:
    cam = make_controller(name, predictor=predictor, rng=0, max_speed_deg_s=80.0)
    assert cam.name == name and cam.planner.config.max_speed_deg_s == 80.0
    run = drive(cam, 90, start_view, request_at(0))
    assert len(cam.log) == 90 and all(np.all(np.isfinite(t.position)) for t in run.ticks)
    cam.reset()
    assert len(cam.log) == 0


def test_factory_rejects_unknown_and_misplaced_settings(predictor: FixedPredictor) -> None:
    with pytest.raises(UnknownChoiceError, match="camera mode 'orbit'; choose one of: assist, auto"):
        make_controller("orbit")
    with pytest.raises(ConfigError, match="unknown setting 'speed'"):
        make_controller("manual", speed=3)
    with pytest.raises(ConfigError, match="unknown setting 'shared_autonomy'"):
        make_controller("auto", predictor=predictor, shared_autonomy=True)
    with pytest.raises(ConfigError, match="needs predictor"):
        make_controller("assist")
    with pytest.raises(ConfigError, match="needs rng"):
        make_controller("random")
    with pytest.raises(ConfigError, match="predictor must offer predict"):
        make_controller("auto", predictor=object())  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="manual_speed_deg_s"):
        make_controller("manual", manual_speed_deg_s=-1.0)
    with pytest.raises(ConfigError, match="candidates"):
        make_controller("auto", predictor=predictor, alternatives=10, candidates=5)


@pytest.mark.parametrize("dt", [0.0, -0.1, float("nan"), True])
def test_bad_tick_length_is_a_command_error(dt: float, start_view: Viewpoint) -> None:
    with pytest.raises(CommandError, match="dt"):
        ManualCamera().update(CameraContext(0.0, start_view, TARGET, GRIPPER), dt)


def test_ticks_must_start_in_order(start_view: Viewpoint) -> None:
    cam = ManualCamera()
    cam.update(CameraContext(1.0, start_view, TARGET, GRIPPER), 0.1)
    cam.update(CameraContext(1.099, start_view, TARGET, GRIPPER), 0.1)  # a step-quantised clock may overlap
    with pytest.raises(CommandError, match="does not start after the last one"):
        cam.update(CameraContext(1.05, start_view, TARGET, GRIPPER), 0.1)
    with pytest.raises(CommandError, match="CameraContext"):
        cam.update(make_state(start_view), 0.1)  # type: ignore[arg-type]


def test_camera_looks_at_the_target_in_every_target_mode(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    for name in ("manual", "random", "auto", "assist"):
        run = drive(make_controller(name, predictor=predictor, rng=0), 40, start_view, request_at(0))
        for t in run.ticks:
            assert np.allclose(t.look_at, TARGET)
            assert float(angle_between(t.position - TARGET, t.view.direction)) < 1e-9
