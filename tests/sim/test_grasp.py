"""The pick rule: held off the table, not touched; slips and drops detected at the tick they happen."""

from __future__ import annotations

from collections.abc import Callable

import gymnasium as gym
import numpy as np
import pytest

from telecam.errors import ConfigError
from telecam.sim import Workplace
from telecam.sim import scripted as S
from telecam.sim.constants import CUBE_SIZE, GRIPPER_CLOSE_S, PICK_HOLD_S, PICK_LIFT_M
from telecam.sim.env import PHASES
from telecam.sim.grasp import GraspWatch

Make = Callable[..., Workplace]
REST = 0.775
SLIP_OPENING = CUBE_SIZE + 0.006
"""A finger gap a little wider than the cube: it slips out."""


def watch(**kw: float) -> GraspWatch:
    return GraspWatch(start=0.0, rest_z=REST, **kw)


def test_touched_but_not_lifted_is_never_held() -> None:
    w = watch()
    for t in np.arange(0.1, 5.0, 0.1):
        assert w.update(float(t), in_gripper=True, cube_z=REST + PICK_LIFT_M - 0.001) is None
    assert w.stage == "lifting" and not w.held


def test_held_once_lifted_past_the_height_for_the_duration() -> None:
    w = watch()
    lifted = REST + PICK_LIFT_M
    assert w.update(1.0, in_gripper=True, cube_z=lifted) is None  # the hold starts here
    assert w.update(1.0 + PICK_HOLD_S - 0.01, in_gripper=True, cube_z=lifted) is None
    assert w.update(1.0 + PICK_HOLD_S, in_gripper=True, cube_z=lifted) == "held"
    assert w.held and w.held_at == pytest.approx(1.0 + PICK_HOLD_S)
    assert w.update(2.0, in_gripper=True, cube_z=lifted) is None  # decided once


def test_lowering_below_the_height_restarts_the_hold() -> None:
    w = watch(lift_m=0.02, hold_s=0.3)
    assert w.update(0.1, in_gripper=True, cube_z=REST + 0.03) is None
    assert w.update(0.3, in_gripper=True, cube_z=REST + 0.01) is None  # put down again
    assert w.update(0.5, in_gripper=True, cube_z=REST + 0.03) is None
    assert w.update(0.7, in_gripper=True, cube_z=REST + 0.03) is None  # 0.2 s since the new start
    assert w.update(0.8, in_gripper=True, cube_z=REST + 0.03) == "held"


@pytest.mark.parametrize("held_first", [False, True])
def test_leaving_the_fingers_is_a_drop_before_or_after_the_hold(held_first: bool) -> None:
    w = watch(hold_s=0.0)
    if held_first:
        assert w.update(0.1, in_gripper=True, cube_z=REST + 0.05) == "held"
    assert w.update(0.2, in_gripper=False, cube_z=REST + 0.01) == "dropped"
    assert w.stage == "dropped" and w.held == held_first
    assert w.update(0.3, in_gripper=True, cube_z=REST + 0.05) is None  # a dropped cube stays dropped


@pytest.mark.parametrize("bad", [{"lift_m": 0.0}, {"hold_s": -0.1}, {"lift_m": float("nan")}])
def test_a_watch_with_bad_thresholds_is_refused(bad: dict[str, float]) -> None:
    with pytest.raises(ConfigError, match="lift_m"):
        watch(**bad)


def _close_on_the_cube(wp: Workplace) -> float:
    yaw = S.reach(wp)
    assert wp.close_gripper() is None  # the fingers closed on the cube: decided later
    assert wp.phase == "lift" and wp.trial.pick_success is None
    return yaw


def _lift(wp: Workplace, seconds: float, speed: float = 0.1) -> None:
    frame = wp.begin_gripper_hold()
    for _ in range(round(seconds / 0.05)):
        if wp.done:
            return
        wp.move_gripper(frame.T @ np.array([0.0, 0.0, speed]), 0.0, 0.05)


def test_a_pick_that_only_touches_the_cube_is_not_a_success(make_workplace: Make) -> None:
    wp = make_workplace("pick")
    _close_on_the_cube(wp)
    assert wp.rig.pads_touch_red()  # what the old rule called a success
    for _ in range(3):
        wp.wait(1.0)
    assert wp.phase == "lift" and not wp.done and wp.attempts == [] and wp.take_events() == []
    attempt = wp.open_gripper()  # let go again before lifting
    assert attempt is not None and not attempt.success and attempt.grasp == "released"
    assert wp.done and not wp.trial.success and wp.trial.pick_success is False


@pytest.mark.parametrize("task", ["pick", "top-place"])
def test_a_held_pick_is_decided_and_timed_when_it_was_held(make_workplace: Make, task: str) -> None:
    wp = make_workplace(task)
    _close_on_the_cube(wp)
    closed_at = wp.time
    _lift(wp, 1.0)
    (event,) = wp.take_events()
    assert event.kind == "held" and event.attempt is not None and event.attempt is wp.attempts[0]
    attempt = event.attempt
    assert attempt.success and attempt.grasp == "held"
    assert attempt.action_time == pytest.approx(closed_at - GRIPPER_CLOSE_S, abs=1e-6)  # the press
    assert attempt.decided_time is not None and attempt.decided_time >= closed_at + PICK_HOLD_S
    meta = wp.record_attempt(attempt, "t-pick").meta
    assert meta["grasp"] == "held" and meta["decided_time"] > meta["action_time"]
    assert wp.trial.pick_success
    if task == "pick":
        assert wp.done and wp.trial.success and wp.trial.task_time == pytest.approx(attempt.decided_time)
    else:
        assert wp.phase == "place" and not wp.done


def test_a_cube_that_slips_out_while_lifting_fails_the_pick(make_workplace: Make) -> None:
    wp = make_workplace("top-place")
    _close_on_the_cube(wp)
    _lift(wp, 0.1)
    wp.rig.command_opening(SLIP_OPENING)
    _lift(wp, 1.0)
    (event,) = wp.take_events()
    assert event.kind == "dropped" and event.attempt is not None and not event.after_hold
    assert not event.attempt.success and event.attempt.grasp == "dropped"
    assert event.time < event.attempt.action_time + GRIPPER_CLOSE_S + 0.1 + 0.2  # found within a few ticks
    trial = wp.trial
    assert wp.done and trial.dropped and trial.pick_success is False and not trial.success
    assert wp.record_attempt(event.attempt, "t-slip").success is False


def test_a_drop_after_the_hold_ends_the_trial_as_a_failure(make_workplace: Make) -> None:
    wp = make_workplace("side-place")
    assert S.pick(wp) and wp.phase == "place"
    wp.take_events()
    wp.rig.command_opening(SLIP_OPENING)
    wp.wait(0.05)
    (event,) = wp.take_events()
    assert event.kind == "dropped" and event.after_hold and event.time == pytest.approx(wp.time)
    trial = wp.trial
    assert wp.done and trial.dropped and trial.pick_success and not trial.success and trial.iou is None
    assert [a.action for a in wp.attempts] == ["pick"]  # no placement was tried: nothing more recorded


def test_the_env_rewards_a_pick_only_once_the_cube_is_held() -> None:
    env = gym.make("telecam/PickPlace-v0", task="pick", render_width=32, render_height=18, control_dt=0.05)
    try:
        env.reset(seed=0)
        wp = env.unwrapped.workplace  # type: ignore[attr-defined]
        S.reach(wp)
        obs, reward, terminated, _, info = env.step(np.array([1.0, 0, 0, 0, 0], dtype=np.float32))
        assert PHASES[obs["phase"]] == "lift" and reward == 0.0 and not terminated and "action" not in info
        up = wp.camera_frame.T @ np.array([0.0, 0.0, 0.4])  # 0.1 m/s straight up, in the viewing frame
        for _ in range(40):
            obs, reward, terminated, _, info = env.step(np.array([-1.0, *up, 0.0], dtype=np.float32))
            if terminated:
                break
        assert terminated and reward == 1.0 and PHASES[obs["phase"]] == "done"
        assert info["action"] == "pick" and info["action_success"] and info["grasp"] == "held"
    finally:
        env.close()
