"""Bad commands are rejected before they reach the physics; fast ones are clamped."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from telecam.errors import CommandError, ConfigError
from telecam.geometry.spherical import Viewpoint
from telecam.sim import CameraCommand, GripperCommand, Workplace
from telecam.sim.constants import MAX_CAMERA_RATE, MAX_COMMAND_DT, MAX_GRIPPER_SPEED, MAX_YAW_RATE

BAD_VECTORS: list[Any] = [
    [np.nan, 0.0, 0.0],
    [0.0, np.inf, 0.0],
    [0.0, 0.0, -np.inf],
    [0.1, 0.2],
    [[0.1, 0.2, 0.3]],
    "abc",
    None,
    [0.1, "x", 0.2],
    ["0.1", "0.2", "0.3"],
    [True, False, True],
    [[0.1], [0.2, 0.3], 0.4],
]


@pytest.mark.parametrize("velocity", BAD_VECTORS)
def test_bad_gripper_velocities_are_rejected(velocity: Any) -> None:
    with pytest.raises(CommandError, match="gripper velocity"):
        GripperCommand(velocity, 0.0, 0.1)


@pytest.mark.parametrize("yaw_rate", [np.nan, np.inf, "fast", "0.5", [1.0, 2.0], True, None])
def test_bad_yaw_rates_are_rejected(yaw_rate: Any) -> None:
    with pytest.raises(CommandError, match="yaw_rate"):
        GripperCommand(np.zeros(3), yaw_rate, 0.1)


@pytest.mark.parametrize("dt", [0.0, -0.1, MAX_COMMAND_DT + 0.5, np.nan, np.inf, "0.1", True])
def test_bad_durations_are_rejected(dt: float) -> None:
    with pytest.raises(CommandError, match="dt"):
        GripperCommand(np.zeros(3), 0.0, dt)
    with pytest.raises(CommandError, match="dt"):
        CameraCommand(np.zeros(3), dt)


def test_fast_commands_are_clamped_keeping_direction() -> None:
    c = GripperCommand(np.array([3.0, 4.0, 0.0]), -10.0, 0.1)
    assert c.clamped
    assert np.linalg.norm(c.velocity) == pytest.approx(MAX_GRIPPER_SPEED)
    assert c.velocity[1] / c.velocity[0] == pytest.approx(4.0 / 3.0)
    assert c.yaw_rate == -MAX_YAW_RATE
    slow = GripperCommand(np.array([0.01, 0.0, 0.0]), 0.1, 0.1)
    assert not slow.clamped and slow.velocity.tolist() == [0.01, 0.0, 0.0]
    cam = CameraCommand(np.array([5.0, -5.0, 0.0]), 0.1)
    assert cam.clamped and cam.rates[:2].tolist() == [MAX_CAMERA_RATE, -MAX_CAMERA_RATE]


def _physics(wp: Workplace) -> tuple[np.ndarray, np.ndarray, float]:
    return wp.rig.data.qpos.copy(), wp.rig.data.ctrl.copy(), wp.time


@pytest.mark.parametrize("velocity", BAD_VECTORS)
def test_rejected_commands_never_reach_the_physics(make_workplace: Callable[..., Workplace], velocity: Any) -> None:
    wp = make_workplace("pick")
    before = _physics(wp)
    with pytest.raises(CommandError):
        wp.move_gripper(velocity, 0.0, 0.1)
    if velocity is not None:  # look_at=None means "the target"
        with pytest.raises(CommandError):
            wp.set_camera(wp.camera_view, look_at=velocity)
    with pytest.raises(CommandError):
        wp.set_camera(Viewpoint.from_degrees(50.0, 10.0), dt=float("nan"))
    with pytest.raises(CommandError):
        wp.set_camera((0.5, 0.5, 0.6))  # type: ignore[arg-type]
    after = _physics(wp)
    assert np.array_equal(before[0], after[0]) and np.array_equal(before[1], after[1]) and before[2] == after[2]


def test_viewpoints_themselves_refuse_nan() -> None:
    with pytest.raises(ConfigError):
        Viewpoint(float("nan"), 0.0)
