"""The Robotiq 2F-85 through its URCap's socket (a fake of the line protocol): activation, the
moves the recorded session's pick asks for, and the faults that stop both arms."""

from __future__ import annotations

import pytest

from telecam.errors import RobotError
from telecam.robots.bridge import RobotBridge
from telecam.robots.interface import ServoTargets
from telecam.robots.mujoco import MujocoRobot
from telecam.robots.robotiq import ROBOTIQ_PORT, RobotiqGripper
from telecam.sim.constants import GRIPPER_STROKE
from tests.robots.fakes import FakeRobotiq
from tests.robots.robot_helpers import RobotHarness


def test_activation_and_a_move_speak_the_urcaps_protocol() -> None:
    fake = FakeRobotiq()
    g = RobotiqGripper("10.0.0.16", connect=fake, speed=200, force=50)
    g.activate()
    g.move(0.0)
    assert fake.address == ("10.0.0.16", ROBOTIQ_PORT)
    assert fake.commands == [
        "GET STA", "SET ACT 0 ATR 0", "GET STA", "SET ACT 1", "GET STA", "GET FLT",
        "SET POS 255 SPE 200 FOR 50 GTO 1", "GET FLT",
    ]  # fmt: skip
    assert g.position() == 255 and g.last == 255
    g.activate()  # active already: asked, not done again
    assert fake.commands[-2:] == ["GET STA", "GET FLT"]
    g.close()
    with pytest.raises(RobotError, match="is closed"):
        g.move(GRIPPER_STROKE)


def test_a_fault_a_hang_up_and_a_refused_connection_are_robot_errors() -> None:
    g = RobotiqGripper("10.0.0.16", connect=FakeRobotiq(fault=7))
    with pytest.raises(RobotError, match="reports fault 07; both arms stopped"):
        g.move(0.0)
    g = RobotiqGripper("10.0.0.16", connect=FakeRobotiq(hang_up_after=1))
    with pytest.raises(RobotError, match="closed the connection; both arms stopped"):
        g.move(0.0)

    def refused(address: tuple[str, int], timeout: float):  # type: ignore[no-untyped-def]
        raise ConnectionRefusedError(111, "Connection refused")

    with pytest.raises(RobotError, match=r"cannot connect to the Robotiq gripper at 10.0.0.16:63352"):
        RobotiqGripper("10.0.0.16", connect=refused)


def test_the_bridge_sends_the_sessions_finger_commands() -> None:
    """The recorded pick session on the MuJoCo backend: the fingers open at the trial's start, close
    at the pick, and nothing is sent while the commanded gap stays."""
    fake = FakeRobotiq()
    fingers = RobotiqGripper("10.0.0.16", connect=fake)
    with RobotHarness(RobotBridge(MujocoRobot("pick"), fingers=fingers, threaded=False)) as h:
        h.play()
    assert fake.positions() == [0, 255]
    assert len(h.records) == 1


def test_a_lost_gripper_halts_the_session_and_stops_both_arms() -> None:
    fake = FakeRobotiq(hang_up_after=2)  # the trial's opening goes through, the pick's close does not
    robot = MujocoRobot("pick")
    with RobotHarness(RobotBridge(robot, fingers=RobotiqGripper("10.0.0.16", connect=fake), threaded=False)) as h:
        h.play()
    assert h.session.robot.halted is not None and "Robotiq" in h.session.robot.halted
    state = robot.state()
    with pytest.raises(RobotError, match="the arms were stopped"):  # both arms hold; no more servo commands
        robot.servo(ServoTargets(state.t, state.q["gripper"], state.q["camera"]))
