"""The workplace: real grasps, placements, the camera and alternating control, the state."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from telecam.data import ControlSequence, dumps
from telecam.errors import CommandError, ConfigError
from telecam.geometry.region import DEFAULT_REGION
from telecam.geometry.rotations import quat_to_yaw
from telecam.geometry.spherical import Viewpoint
from telecam.sim import TASKS, CameraCommand, Workplace
from telecam.sim import scripted as S
from telecam.sim.constants import CUBE_SIZE, GRIPPER_STROKE, HISTORY_LEN, HISTORY_SECONDS, SUCCESS_IOU

Make = Callable[..., Workplace]


@pytest.mark.parametrize("task", TASKS)
def test_scripted_pick_and_place_succeeds_from_the_fixed_state(make_workplace: Make, task: str) -> None:
    wp = make_workplace(task)
    start_z = wp.rig.body_pose(wp.rig.red)[0][2]
    assert S.pick(wp)
    if task != "pick":
        assert wp.phase == "place"
        # lifted by friction alone: the model has no weld, the cube rises with the fingers
        yaw = float(quat_to_yaw(wp.gripper().quaternion))
        assert S.go_to(wp, wp.gripper().position + np.array([0.0, 0.0, 0.1]), yaw)
        assert wp.rig.body_pose(wp.rig.red)[0][2] > start_z + 0.09
        S.place(wp)
    trial = wp.trial
    assert trial.done and trial.success and trial.pick_success
    if task != "pick":
        assert trial.iou is not None and trial.iou > SUCCESS_IOU
        assert trial.iou > 0.9  # the scripted placement is nearly exact
    assert trial.task_time > 0 and trial.manipulation_time == pytest.approx(trial.task_time - trial.camera_time)


@pytest.mark.parametrize("task", ["side-place", "top-place"])
def test_offset_placement_iou_falls_as_constructed(make_workplace: Make, task: str) -> None:
    s = CUBE_SIZE
    ious = []
    for d in (0.0, 0.01, 0.02):
        wp = make_workplace(task)
        assert S.pick(wp)
        S.go_to(wp, wp.gripper().position + np.array([0.0, 0.0, 0.1]), float(quat_to_yaw(wp.gripper().quaternion)))
        ious.append(S.place(wp, (d, 0.0)))
        assert ious[-1] == pytest.approx((s - d) / (s + d), abs=0.03)
    assert ious[0] > ious[1] > ious[2]


def test_held_cube_stays_in_the_grip_while_moving(make_workplace: Make) -> None:
    wp = make_workplace("top-place")
    assert S.pick(wp)
    rel = wp.rig.red_in_gripper_frame()
    rng = np.random.default_rng(0)
    for _ in range(40):
        wp.move_gripper(rng.uniform(-1, 1, 3), float(rng.uniform(-2, 2)), 0.1)  # full speed, clamped
    assert np.linalg.norm(wp.rig.red_in_gripper_frame() - rel) < 0.003
    assert wp.rig.pads_touch_red()


def test_a_pick_without_the_cube_between_the_fingers_fails(make_workplace: Make) -> None:
    wp = make_workplace("top-place")
    attempt = wp.close_gripper()  # 25 cm above the cube
    assert attempt is not None and not attempt.success and attempt.grasp == "missed"
    assert wp.done and not wp.trial.success and not wp.trial.dropped
    assert wp.gripper().opening < 0.001
    with pytest.raises(CommandError, match="trial is over"):
        wp.move_gripper([0.0, 0.0, 0.1])


def test_open_while_picking_is_not_a_final_action(make_workplace: Make) -> None:
    wp = make_workplace("pick")
    assert wp.open_gripper() is None and wp.phase == "pick" and wp.gripper().opening == pytest.approx(GRIPPER_STROKE)


def test_camera_is_clamped_into_the_region_and_looks_at_the_target(make_workplace: Make) -> None:
    wp = make_workplace("top-place")
    taken = wp.set_camera(Viewpoint.from_degrees(5.0, 170.0, 1.2))
    assert [round(a, 6) for a in taken.degrees] == [DEFAULT_REGION.theta_min, DEFAULT_REGION.phi_max]
    assert taken.r == pytest.approx(DEFAULT_REGION.radius + DEFAULT_REGION.radius_tolerance)
    offset = wp.camera_position - wp.target().position
    assert np.allclose(offset, taken.r * taken.direction)
    inside = Viewpoint.from_degrees(60.0, 10.0, 0.55)
    assert wp.set_camera(inside).degrees == pytest.approx(inside.degrees)
    look = np.array([0.1, 0.1, 0.8])
    wp.set_camera(inside, look_at=look)
    assert np.allclose(wp.camera_position, inside.position(look))


def test_gripper_moves_in_the_viewing_frame_of_its_hold(make_workplace: Make) -> None:
    wp = make_workplace("pick")
    wp.set_camera(Viewpoint.from_degrees(60.0, 30.0))
    frame = wp.begin_gripper_hold()
    start = wp.gripper().position
    wp.move_gripper([0.1, 0.0, 0.0], 0.0, 0.5)  # image right
    wp.wait(0.3)
    moved = wp.gripper().position - start
    assert np.dot(moved / np.linalg.norm(moved), frame[:, 0]) > 0.99
    assert np.linalg.norm(moved) == pytest.approx(0.05, abs=0.005)


def test_alternating_control_and_the_attempt_record(make_workplace: Make) -> None:
    wp = make_workplace("top-place")
    wp.move_gripper([0.0, -0.05, 0.0], 0.0, 0.5)
    state = wp.request_view()
    assert state.task == "pick" and state.history.shape == (HISTORY_LEN, 8)
    assert state.history[0, 0] >= -HISTORY_SECONDS and state.history[-1, 0] == 0.0
    assert np.all(np.diff(state.history[:, 0]) > 0)
    for i in range(5):  # an automatic flight, 5 frames
        wp.set_camera(Viewpoint.from_degrees(55.0 - 3 * i, 20.0 + 5 * i), dt=1 / 30, source="auto")
    assert wp.trial.camera_time == pytest.approx(5 / 30, abs=0.002)
    flown_to = wp.camera_position
    assert S.pick(wp)  # gripper motion closes the segment; the pick finishes it
    attempt = wp.attempts[0]
    assert attempt.action == "pick" and attempt.success
    assert attempt.trajectory.shape == (6, 4) and attempt.sources == ("manual", *["auto"] * 5)
    assert np.allclose(attempt.trajectory[-1, 1:], flown_to)  # the view of the final action
    assert np.allclose(attempt.trajectory[0, 1:], state.camera)  # the view at the request
    record = wp.record_attempt(attempt, "wp-0", {"operator": "test"})
    again = ControlSequence.from_dict(__import__("json").loads(dumps(record)))
    assert again.task == "pick" and again.success and again.meta["sim_task"] == "top-place"
    assert again.meta["operator"] == "test"
    assert np.allclose(again.history, state.history, atol=1e-6)
    assert np.allclose(again.trajectory, attempt.trajectory, atol=1e-6)


def test_manipulation_state_targets_the_place_target_after_the_pick(make_workplace: Make) -> None:
    wp = make_workplace("top-place")
    assert S.pick(wp)
    s = wp.manipulation_state()
    area = wp.rig.target_area()
    assert area is not None and s.task == "place" and np.allclose(s.target.position, area.centre)
    assert s.target.symmetry == 4 and s.gripper.opening < CUBE_SIZE + 0.002
    assert np.allclose(wp.camera_position - s.target.position, wp.camera_view.r * wp.camera_view.direction)


def test_randomized_reset_is_seeded(make_workplace: Make) -> None:
    wp = make_workplace("side-place")
    a = wp.reset(5, randomize=True).target.position
    b = wp.reset(5, randomize=True).target.position
    c = wp.reset(6, randomize=True).target.position
    assert np.allclose(a, b) and not np.allclose(a, c)


def test_render_sizes(make_workplace: Make) -> None:
    wp = make_workplace("pick")
    frame = wp.render()
    assert frame.shape == (90, 160, 3) and frame.dtype == np.uint8 and frame.std() > 5
    assert wp.render(80, 45).shape == (45, 80, 3)
    with pytest.raises(ConfigError, match="render size"):
        wp.render(320, 180)
    red = (frame[..., 0] > 150) & (frame[..., 1] < 60)
    assert red.any()  # the camera looks at the red cube: it is in the frame
    ys, xs = np.nonzero(red)
    assert abs(xs.mean() - 80) < 20 and abs(ys.mean() - 45) < 15


def test_clock_keeps_up_with_the_durations_asked_for(make_workplace: Make) -> None:
    wp = make_workplace("pick")
    for i in range(30):  # one second of video at 30 frames per simulated second
        wp.set_camera(Viewpoint.from_degrees(50.0, float(i)), dt=1 / 30)
    assert wp.time == pytest.approx(1.0) and wp.trial.camera_time == pytest.approx(1.0)
    wp.move_gripper([0.0, 0.0, 0.0], 0.0, 0.25)
    assert wp.time == pytest.approx(1.25) and wp.trial.manipulation_time == pytest.approx(0.25)


def test_camera_rates_move_on_the_sphere_and_stop_at_the_region_edge(make_workplace: Make) -> None:
    wp = make_workplace("pick")
    start = wp.set_camera(Viewpoint.from_degrees(50.0, 0.0))
    moved = wp.move_camera(CameraCommand(np.array([0.0, 1.0, 0.0]), 0.1))
    assert moved.phi - start.phi == pytest.approx(0.1) and moved.theta == pytest.approx(start.theta)
    for _ in range(30):  # 30 x 0.15 rad towards +phi: stops at 90 deg
        last = wp.move_camera(CameraCommand(np.array([0.0, 1.5, 0.05]), 0.1))
    assert last.degrees[1] == pytest.approx(DEFAULT_REGION.phi_max)
    assert last.r == pytest.approx(DEFAULT_REGION.radius + DEFAULT_REGION.radius_tolerance)
    assert wp.trial.camera_time == pytest.approx(3.1)
