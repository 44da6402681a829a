"""A scripted operator with perfect knowledge of the scene: the reference pick-and-place.

It drives the gripper as an operator would, through :meth:`Workplace.move_gripper` commands
in the viewing frame (it converts its world-frame intentions with the frame it was given), so it
exercises the same path as every other user of the simulator. Used by the tests, the benchmark
and ``telecam sim-demo``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from telecam.errors import ConfigError
from telecam.geometry.rotations import quat_to_yaw, rot_z
from telecam.geometry.spherical import wrap_angle
from telecam.sim.constants import CUBE_SIZE, MAX_GRIPPER_SPEED, MAX_YAW_RATE, PICK_HOLD_S
from telecam.sim.measures import TrialResult
from telecam.sim.workplace import Workplace

__all__ = ["go_to", "pick", "pick_and_place", "place", "reach"]

GAIN = 6.0
"""Proportional gain of the scripted motions, 1/s."""
STEP_S = 0.05
"""Duration of each scripted command, seconds."""
APPROACH = 0.07
"""Height, metres, above a grasp or place pose from which the gripper descends vertically."""
RELEASE_GAP = 0.003
"""Height, metres, above its resting pose at which the held cube is released."""


def go_to(
    wp: Workplace, position: ArrayLike, yaw: float, *, tol: float = 0.002, yaw_tol: float = 0.01, timeout: float = 8.0
) -> bool:
    """Move the TCP to ``position`` (3,) and ``yaw`` (rad); returns whether it arrived in ``timeout`` s
    (it stops where the trial ends on the way: a pick task's cube decided held)."""
    goal = np.asarray(position, dtype=np.float64)
    frame = wp.begin_gripper_hold()
    for _ in range(int(timeout / STEP_S)):
        if wp.done:
            return False
        g = wp.gripper()
        err = goal - g.position
        yaw_err = float(wrap_angle(yaw - quat_to_yaw(g.quaternion)))
        if np.linalg.norm(err) < tol and abs(yaw_err) < yaw_tol:
            return True
        v = GAIN * err
        speed = np.linalg.norm(v)
        if speed > MAX_GRIPPER_SPEED:
            v *= MAX_GRIPPER_SPEED / speed
        wp.move_gripper(frame.T @ v, float(np.clip(GAIN * yaw_err, -MAX_YAW_RATE, MAX_YAW_RATE)), STEP_S)
    return False


def _nearest_yaw(current: float, yaw: float, step: float) -> float:
    """The angle ``yaw + k step`` nearest to ``current`` (rad)."""
    k = np.round((current - yaw) / step)
    return float(yaw + k * step)


def reach(wp: Workplace, offset: ArrayLike = (0.0, 0.0)) -> float:
    """Bring the open fingers around the red cube (the TCP ``offset`` (x, y) metres off its centre,
    world frame), from above; returns the gripper's yaw (rad)."""
    if wp.phase != "pick":
        raise ConfigError(f"scripted pick: the workplace is in phase {wp.phase!r}, not 'pick'")
    red = wp.target()
    yaw = _nearest_yaw(
        float(quat_to_yaw(wp.gripper().quaternion)), float(quat_to_yaw(red.quaternion)) + np.pi / 2, np.pi / 2
    )
    grasp = red.position + np.array([*np.asarray(offset, dtype=np.float64), 0.0])
    go_to(wp, grasp + np.array([0.0, 0.0, APPROACH]), yaw)
    go_to(wp, grasp, yaw)
    return yaw


def pick(wp: Workplace, offset: ArrayLike = (0.0, 0.0)) -> bool:
    """Grasp the red cube (:func:`reach`, then close) and lift it ``APPROACH`` metres, holding it
    there until the pick rule decides (:mod:`telecam.sim.grasp`); the pick's success."""
    yaw = reach(wp, offset)
    missed = wp.close_gripper()
    if missed is not None:
        return missed.success
    go_to(wp, wp.gripper().position + np.array([0.0, 0.0, APPROACH]), yaw, tol=0.004)
    for _ in range(round(2 * PICK_HOLD_S / STEP_S)):
        if wp.phase != "lift":
            break
        wp.wait(STEP_S)
    return bool(wp.trial.pick_success)


def place(wp: Workplace, offset: ArrayLike = (0.0, 0.0), yaw_offset: float = 0.0) -> float:
    """Place the held cube on the target, ``offset`` (x, y) metres (in the target's frame) and
    ``yaw_offset`` rad off; returns the IoU."""
    if wp.phase != "place":
        raise ConfigError(f"scripted place: the workplace is in phase {wp.phase!r}, not 'place'")
    area = wp.target()
    t_yaw = float(quat_to_yaw(area.quaternion))
    grip_yaw = float(quat_to_yaw(wp.gripper().quaternion))
    # the fingers close along the target's x axis, away from the neighbouring cubes (along its y axis)
    yaw = _nearest_yaw(grip_yaw, t_yaw + np.pi / 2 + yaw_offset, np.pi)
    c, s = np.cos(t_yaw), np.sin(t_yaw)
    dx, dy = np.asarray(offset, dtype=np.float64)
    held = rot_z(yaw) @ wp.rig.red_in_gripper_frame()  # the cube's centre, not the TCP, goes to the target
    goal = area.position + np.array([c * dx - s * dy, s * dx + c * dy, RELEASE_GAP]) - held
    go_to(wp, goal + np.array([0.0, 0.0, APPROACH]), yaw, tol=0.004)
    go_to(wp, goal, yaw)
    attempt = wp.open_gripper()
    return float(attempt.iou) if attempt is not None and attempt.iou is not None else 0.0


def pick_and_place(wp: Workplace, offset: ArrayLike = (0.0, 0.0)) -> TrialResult:
    """The whole trial of the workplace's task, placing ``offset`` (x, y) metres off the target."""
    if pick(wp) and wp.phase == "place":
        pos = wp.gripper().position
        go_to(wp, pos + np.array([0.0, 0.0, 2 * CUBE_SIZE - APPROACH]), float(quat_to_yaw(wp.gripper().quaternion)),
              tol=0.004)  # fmt: skip
        place(wp, offset)
    return wp.trial
