"""The one workplace-camera bridge: each step moves the clock once, the controllers say what they do."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from telecam.camera import DynamicCamera, ManualCamera, RandomCamera, make_controller
from telecam.camera.driver import CameraDriver
from telecam.geometry import Viewpoint, angle_between
from telecam.sim import GripperCommand, Workplace

DT = 0.1


@pytest.fixture
def wp() -> Iterator[Workplace]:
    w = Workplace("top-place", width=64, height=36)
    w.reset()
    yield w
    w.close()


def test_the_controllers_say_what_they_take() -> None:
    rng = np.random.default_rng(0)
    assert (ManualCamera().takes_requests, ManualCamera().follows_gripper) == (False, False)
    assert (DynamicCamera(rng).takes_requests, DynamicCamera(rng).follows_gripper) == (False, True)
    assert (RandomCamera(rng).takes_requests, RandomCamera(rng).follows_gripper) == (True, False)
    assert not RandomCamera(rng).offers_alternatives and not ManualCamera().flying(0.0)


def test_a_gripper_step_moves_the_clock_once_and_the_manual_camera_stays(wp) -> None:
    driver = CameraDriver(make_controller("manual"))
    t0, view = wp.time, wp.camera_view
    tick = driver.step(wp, DT, gripper=GripperCommand([0.05, 0.0, 0.0], 0.0, DT))
    assert wp.time == pytest.approx(t0 + DT, abs=1e-9)
    assert tick.source is None and float(angle_between(wp.camera_view.direction, view.direction)) < 1e-9
    assert wp.trial.camera_time == 0.0
    (entry,) = driver.controller.log
    assert entry.time == t0 and not entry.gripper_stationary


def test_a_camera_step_flies_in_its_own_time_and_an_idle_one_asks_nothing(wp) -> None:
    driver = CameraDriver(make_controller("manual"))
    t0, view = wp.time, wp.camera_view
    tick = driver.step(wp, DT, manual=np.array([1.0, 0.0]))
    assert tick.source == "manual" and wp.time == pytest.approx(t0 + DT, abs=1e-9)
    assert wp.trial.camera_time == pytest.approx(DT, abs=1e-9)
    assert float(angle_between(wp.camera_view.direction, view.direction)) > 1e-3
    driver.idle(wp, DT)
    assert wp.time == pytest.approx(t0 + 2 * DT, abs=1e-9) and len(driver.controller.log) == 1


def test_dynamic_follows_the_gripper_at_once_with_no_camera_time(wp) -> None:
    angle = Viewpoint.from_degrees(50.0, 20.0)
    driver = CameraDriver(make_controller("dynamic", rng=0, dynamic_view=angle))
    assert driver.look_at is None
    driver.step(wp, DT, holding=True)
    assert np.allclose(driver.look_at, wp.gripper().position)
    before = wp.gripper().position
    driver.step(wp, DT, gripper=GripperCommand([0.05, 0.0, 0.0], 0.0, DT))
    moved = wp.gripper().position
    assert float(np.linalg.norm(moved - before)) > 1e-3 and np.allclose(driver.look_at, moved)
    assert np.allclose(wp.camera_position, angle.position(moved), atol=1e-6)
    assert wp.trial.camera_time == 0.0
    t = wp.time
    driver.step(wp, DT)  # a camera step: dynamic follows at once and the time passes, still no camera time
    assert wp.time == pytest.approx(t + DT, abs=1e-9) and wp.trial.camera_time == 0.0
    driver.reset()
    assert driver.look_at is None and len(driver.controller.log) == 0


def test_a_masked_flight_blacks_the_frame_until_it_arrives(wp) -> None:
    driver = CameraDriver(make_controller("random", rng=3, mask_during_move=True))
    driver.step(wp, DT, request=True)
    assert driver.masked and driver.controller.flying(wp.time)
    for _ in range(100):
        if not driver.controller.flying(wp.time):
            break
        driver.step(wp, DT)
    assert not driver.masked


def test_on_the_arms_the_driver_hands_the_camera_arms_reach_to_the_model(make_sequence) -> None:
    """On ``rig="ur"`` the auto mode's model is asked with the arm's reach, and every view of the
    flight it plans is one the camera arm can take; the floating rig has no reach."""
    import torch

    from telecam.model.config import ModelConfig
    from telecam.model.network import build_network
    from telecam.model.predictor import ViewpointPredictor

    cfg = ModelConfig(hidden=(32, 32, 32))
    torch.manual_seed(0)
    predictor = ViewpointPredictor(build_network(cfg), cfg, precision="fp32")
    with Workplace("top-place", width=64, height=36) as floating:
        assert floating.reach is None
    with Workplace("top-place", width=64, height=36, rig="ur") as wp:
        reach, cam = wp.reach, make_controller("auto", predictor=predictor)
        assert reach is not None
        driver = CameraDriver(cam)
        tick = driver.step(wp, DT, request=True)
        assert tick.event == "planned" and cam.path is not None
        target = wp.target().position
        assert all(reach.reachable(v, target) for v in cam.path.waypoints(np.radians(2.0)))
        for _ in range(15):
            driver.step(wp, DT)
        assert float(angle_between(wp.camera_view.direction, cam.path.goal.direction)) < np.radians(1.0)
