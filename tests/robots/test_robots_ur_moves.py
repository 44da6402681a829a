"""The UR backend's move to a trial's start posture, on fakes of ur_rtde's interfaces: an
asynchronous ``moveJ`` per arm with both watchdogs fed, done only once the arm is there; an arm
that does not get there, or that a safety stop holds, stops both; a control script the watchdog
stopped is uploaded again."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.errors import RobotError
from telecam.robots.interface import ServoTargets
from telecam.robots.limits import HOME_ACCELERATION, HOME_POLL_S, HOME_SPEED, WATCHDOG_MIN_HZ
from telecam.robots.ur import URRobot
from tests.robots.fakes import FakeRTDE
from tests.robots.robot_helpers import HOSTS

START = ServoTargets(0.0, np.full(6, 0.5), np.full(6, -0.3))
"""A start posture away from the fakes' zero joints."""
MOVE_S = 0.5
"""Seconds each fake arm's move takes: longer than the fake watchdog's 0.25 s."""


def test_the_move_keeps_both_watchdogs_fed_and_ends_with_the_arms_there() -> None:
    fake = FakeRTDE(**{h: {"move_s": MOVE_S, "watchdog_s": 0.25} for h in HOSTS.values()})
    robot = URRobot(HOSTS, connect=fake)
    robot.move_to(START)
    gripper, camera = fake.arms[HOSTS["gripper"]], fake.arms[HOSTS["camera"]]
    for arm, name in ((gripper, "gripper"), (camera, "camera")):
        assert arm.script_running  # the watchdog never went hungry
        assert arm.servos("moveJ") == [(START.of(name).tolist(), HOME_SPEED, HOME_ACCELERATION, True)]
        assert np.allclose(arm.q, START.of(name))
    before_own_move = [n for n, _ in camera.calls[: [n for n, _ in camera.calls].index("moveJ")]]
    # fed while the gripper arm moved (the robot's watchdog wants 1 / 10 Hz = 0.1 s at most)
    assert before_own_move.count("kickWatchdog") >= 0.5 * MOVE_S / HOME_POLL_S
    assert all(n != "servoStop" and n != "stopJ" for arm in (gripper, camera) for n, _ in arm.calls)


def test_an_arm_that_does_not_reach_the_start_posture_stops_both() -> None:
    fake = FakeRTDE(**{HOSTS["gripper"]: {"stuck": True}})
    robot = URRobot(HOSTS, connect=fake)
    with pytest.raises(
        RobotError, match=r"^robot: the gripper arm \(UR16e at 10.0.0.16\) did not reach the trial's start posture "
        r"\(a joint 0.500 rad off\); both arms stopped$"
    ):  # fmt: skip
        robot.move_to(START)
    gripper, camera = fake.arms[HOSTS["gripper"]], fake.arms[HOSTS["camera"]]
    assert gripper.calls[-1][0] == "stopJ"  # its asynchronous move is ended (servoStop would not)
    assert camera.calls[-1][0] == "servoStop" and camera.servos("moveJ") == []  # the other never moved


def test_an_arm_in_a_safeguard_stop_stops_both_before_anything_moves() -> None:
    fake = FakeRTDE(**{HOSTS["camera"]: {"safety_bits": 0b10001}})
    robot = URRobot(HOSTS, connect=fake)
    with pytest.raises(
        RobotError, match=r"camera arm \(UR10e at 10.0.0.10\) is in a safeguard stop; both arms stopped"
    ):
        robot.move_to(START)
    assert all(arm.servos("moveJ") == [] for arm in fake.arms.values())


def test_a_script_the_watchdog_stopped_is_uploaded_again_and_set_up_by_the_next_move() -> None:
    fake = FakeRTDE()
    robot = URRobot(HOSTS, servo="pose", connect=fake)
    gripper = fake.arms[HOSTS["gripper"]]
    gripper.script_running = False  # stopped, not by the watchdog after a stop of telecam's: on the pendant
    with pytest.raises(RobotError, match=r"gripper arm .*'s control script stopped \(its watchdog, or the pendant\)"):
        robot.servo(START)  # a stream refuses it
    with pytest.raises(RobotError, match=r"gripper arm .*'s control script stopped \(on the pendant\?\); both"):
        robot.move_to(START)  # and so does a move: nothing is uploaded behind the pendant's back
    assert "reuploadScript" not in [n for n, _ in gripper.calls] and gripper.servos("moveJ") == []
    robot.stop("session closed")  # a session closed: the streams ended, the watchdog stopped the script
    robot.move_to(START)
    names = [n for n, _ in gripper.calls]
    i = names.index("reuploadScript")
    assert names[i + 1 : i + 3] == ["setWatchdog", "setTcp"] and gripper.calls[i + 1][1] == (WATCHDOG_MIN_HZ,)
    assert "reuploadScript" not in [n for n, _ in fake.arms[HOSTS["camera"]].calls]
    assert np.allclose(gripper.q, START.gripper)
