"""The bridge driven by a recorded station session (:data:`tests.robots.robot_helpers.SESSION`):
the commands the UR backend would send (through fakes of ur_rtde's interfaces), the same session on
the MuJoCo backend, and the stops: a lost connection, a protective stop, a NaN command."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.errors import CommandError, ConfigError, RobotError
from telecam.robots.bridge import RobotBridge
from telecam.robots.interface import ServoTargets
from telecam.robots.limits import E_SERIES_RATE_HZ, SERVO_GAIN, SERVO_LOOKAHEAD_S, UR_LIMITS, WATCHDOG_MIN_HZ
from telecam.robots.mujoco import MujocoRobot, SimVideo
from telecam.robots.ur import URRobot
from tests.robots.fakes import FakeRTDE, FakeVideo
from tests.robots.robot_helpers import HOSTS, RobotHarness, Trace, playback_times, servo_targets

pytestmark = pytest.mark.slow
DT = 1 / E_SERIES_RATE_HZ
GRIPPER_TOLERANCE = 0.01
"""Largest gap between a servo target and the simulated session's joints at the same time, rad,
on the gripper arm (whose motion stays within the limits)."""
CAMERA_TOLERANCE = 0.25
"""The same on the camera arm: its flights in the simulation accelerate harder than
MAX_JOINT_ACCELERATION (the IK has no acceleration limit), so its targets trail them meanwhile."""
REST_TOLERANCE = 1e-3
"""The gap once the session has been at rest for half a second, rad (both arms)."""


def ur_session(**arms: dict) -> tuple[FakeRTDE, RobotBridge, RobotHarness, Trace]:
    fake = FakeRTDE(**arms)
    bridge = RobotBridge(URRobot(HOSTS, connect=fake), FakeVideo(64, 36), threaded=False)
    with RobotHarness(bridge) as h:
        trace = h.play()
    return fake, bridge, h, trace


@pytest.fixture(scope="module")
def recorded() -> tuple[FakeRTDE, RobotBridge, RobotHarness, Trace]:
    return ur_session()


@pytest.fixture(scope="module")
def simulated() -> tuple[MujocoRobot, RobotHarness, Trace]:
    robot = MujocoRobot("pick")
    with RobotHarness(RobotBridge(robot, threaded=False)) as h:
        trace = h.play()
    return robot, h, trace


def test_the_session_streams_servoJ_at_the_controller_rate_with_the_named_settings(recorded) -> None:
    fake, bridge, h, trace = recorded
    assert fake.rates == [E_SERIES_RATE_HZ, E_SERIES_RATE_HZ]
    assert len(h.records) == 1 and h.session.robot.halted is None  # the pick attempt was recorded
    span = trace.times[-1] - trace.times[0]
    for host in HOSTS.values():
        arm = fake.arms[host]
        assert arm.calls[0] == ("setWatchdog", (WATCHDOG_MIN_HZ,))
        assert len(arm.servos("moveJ")) == 1  # to the trial's start posture, once, before streaming
        servos = arm.servos()
        assert len(servos) == bridge.sent
        assert {tuple(c[1:]) for c in servos} == {(0.0, 0.0, DT, SERVO_LOOKAHEAD_S, SERVO_GAIN)}
        # one command per period of the session's time (the final action's 0.6 s in one step is skipped but 0.1 s)
        assert (span - 0.6) * E_SERIES_RATE_HZ <= len(servos) <= span * E_SERIES_RATE_HZ + 1
        names = [n for n, _ in arm.calls]
        assert all(names[i - 1] == "kickWatchdog" for i, n in enumerate(names) if n == "servoJ")  # each period
    assert trace.frames == {(36, 64, 3)} and bridge.video.reads >= len(trace.times) // 2  # the camera's frames


@pytest.mark.parametrize("arm", ["gripper", "camera"])
def test_no_command_exceeds_the_arms_limits(recorded, arm) -> None:
    q = servo_targets(recorded[0], arm)
    lim = UR_LIMITS[arm]
    speed = np.diff(q, axis=0) / DT
    acceleration = np.diff(speed, axis=0) / DT
    assert np.all(q >= np.array(lim.lower)) and np.all(q <= np.array(lim.upper))
    assert np.all(np.abs(speed) <= np.array(lim.max_speed) + 1e-9)
    assert np.all(np.abs(acceleration) <= np.array(lim.max_acceleration) + 1e-6)
    assert np.abs(speed).max() > 0.05  # the arm did move


@pytest.mark.parametrize(("arm", "tolerance"), [("gripper", GRIPPER_TOLERANCE), ("camera", CAMERA_TOLERANCE)])
def test_the_servo_targets_follow_the_same_session_in_simulation(recorded, simulated, arm, tolerance) -> None:
    fake, _, _, _ = recorded
    _, _, sim = simulated
    q = servo_targets(fake, arm)
    cols = slice(0, 6) if arm == "gripper" else slice(6, 12)
    # the stream's playback clock: one period per command from the trial's start, after the skip at the final action
    times = playback_times(sim, len(q))
    gap = np.abs(q - sim.at(times)[:, cols]).max(axis=1)
    assert gap.max() <= tolerance
    assert gap[-int(0.2 * E_SERIES_RATE_HZ) :].max() <= REST_TOLERANCE  # at rest after the attempt: where the twin is


def test_the_mujoco_robot_executes_the_stream_as_the_session_moved(simulated) -> None:
    robot, h, trace = simulated
    state = robot.state()
    now = np.concatenate([state.q["gripper"], state.q["camera"]])
    assert len(h.records) == 1
    assert np.abs(now - trace.joints[-1]).max() < 0.01  # its arms ended where the workplace's did
    assert state.fault is None


@pytest.mark.parametrize(("arm", "fault", "said"), [
    ("camera", {"lose_after": 600}, "lost its connection"),
    ("gripper", {"stop_after": 600}, "in a protective stop"),
    ("camera", {"stop_after": 600, "stop_bits": 0b10001}, "in a safeguard stop"),
    ("camera", {"raise_after": 600}, "failed to take the servo command (RTDE control script is not running!)"),
])  # fmt: skip
def test_a_fault_mid_session_stops_both_arms_and_the_station_says_so(arm, fault, said) -> None:
    fake, bridge, h, _ = ur_session(**{HOSTS[arm]: fault})
    s = h.session
    assert s.robot.halted is not None and said in s.robot.halted and "both arms stopped" in s.robot.halted
    (error,) = [m for m in h.messages if m.get("type") == "error"]
    assert said in error["message"] and "\n" not in error["message"]
    for host in HOSTS.values():
        other = fake.arms[host]
        if other.connected:
            assert other.calls[-1][0] == "servoStop" or ("servoStop", (10.0,)) in other.calls
        assert len(other.servos()) <= 601  # nothing after the period of the fault
    sent = bridge.sent
    s.step(0.1)  # the halted session steps no more
    assert bridge.sent == sent and h.records == []


def test_a_nan_command_is_refused_in_one_line_and_nothing_is_sent() -> None:
    fake = FakeRTDE()
    robot = URRobot(HOSTS, connect=fake)
    q = np.zeros(6)
    bad = q.copy()
    bad[2] = np.nan
    with pytest.raises(
        CommandError, match=r"^robot command at t=1.000 s, camera arm: joint 3 is nan; nothing was sent$"
    ):
        robot.servo(ServoTargets(1.0, q, bad))
    assert all(arm.servos() == [] for arm in fake.arms.values())
    bridge = RobotBridge(robot, threaded=False)
    bridge.stream.reset(0.0, {"gripper": q, "camera": q})
    with pytest.raises(CommandError, match="gripper arm: joint 3 is nan"):
        bridge.stream.push(0.1, {"gripper": bad, "camera": q})
    assert bridge.stream.newest == 0.0  # the good samples are kept


def test_the_ur_backend_streams_servoL_flange_poses_in_pose_mode() -> None:
    from scipy.spatial.transform import Rotation

    from telecam.sim.arms.ur import UR16E, flange_pose

    fake = FakeRTDE()
    robot = URRobot(HOSTS, servo="pose", connect=fake)
    q = np.array([0.3, -1.2, 1.4, -0.7, 1.1, 0.2])
    robot.servo(ServoTargets(0.0, q, q))
    arm = fake.arms[HOSTS["gripper"]]
    assert ("setTcp", ([0.0] * 6,)) in arm.calls
    ((pose, *_),) = arm.servos("servoL")
    t = flange_pose(UR16E, q)
    assert np.allclose(pose[:3], t[:3, 3]) and np.allclose(Rotation.from_rotvec(pose[3:]).as_matrix(), t[:3, :3])


def test_connecting_fails_in_one_line_and_bad_settings_are_refused() -> None:
    def refused(host: str, rate: float) -> tuple:
        raise RuntimeError(f"Error: Could not connect to: {host} at 30004, verify the IP")

    with pytest.raises(RobotError, match=r"^robot: cannot connect to the gripper arm \(UR16e at 10.0.0.16\): Error"):
        URRobot(HOSTS, connect=refused)
    fake = FakeRTDE()

    def camera_refused(host: str, rate: float) -> tuple:
        return fake(host, rate) if host == HOSTS["gripper"] else refused(host, rate)

    with pytest.raises(RobotError, match=r"^robot: cannot connect to the camera arm \(UR10e at 10.0.0.10\): Error"):
        URRobot(HOSTS, connect=camera_refused)
    assert fake.arms[HOSTS["gripper"]].calls[-2:] == [("stopScript", ()), ("disconnect", ())]  # the first let go
    with pytest.raises(ConfigError, match="servo mode 'fast'; choose one of: joint, pose"):
        URRobot(HOSTS, servo="fast", connect=FakeRTDE())
    with pytest.raises(ConfigError, match=r"lookahead must be in \[0.03, 0.2\] s"):
        URRobot(HOSTS, lookahead_s=0.5, connect=FakeRTDE())


def test_the_threaded_stream_stops_on_a_fault_and_the_next_follow_says_so() -> None:
    import time

    fake = FakeRTDE(**{HOSTS["camera"]: {"lose_after": 20}})
    bridge = RobotBridge(URRobot(HOSTS, connect=fake), threaded=True)
    from telecam.sim import Workplace

    with Workplace("pick", width=16, height=16, rig="ur") as wp:
        bridge.start_trial(wp)
        deadline = time.monotonic() + 30.0
        while bridge.fault is None and time.monotonic() < deadline:
            time.sleep(0.01)
        with pytest.raises(RobotError, match=r"camera arm .* lost its connection; both arms stopped"):
            bridge.follow(wp)
    assert ("servoStop", (10.0,)) in fake.arms[HOSTS["gripper"]].calls
    bridge.close()


def test_the_sim_video_is_the_camera_on_the_mujoco_robots_flange() -> None:
    robot = MujocoRobot("pick", width=64, height=36)
    video = SimVideo(robot, 64, 36)
    try:
        frame = video.read()
        assert frame.image.shape == (36, 64, 3) and frame.image.dtype == np.uint8 and frame.image.std() > 1.0
        assert frame.t == pytest.approx(robot.state().t)
    finally:
        video.close()


def test_a_camera_that_stops_halts_the_session_in_one_line() -> None:
    class DeadVideo(FakeVideo):
        def read(self):
            raise RobotError("video: '/dev/video0' stopped giving frames (Input/output error)")

    fake = FakeRTDE()
    bridge = RobotBridge(URRobot(HOSTS, connect=fake), DeadVideo(64, 36), threaded=False)
    with RobotHarness(bridge) as h:
        assert h.session.render() is None
        assert h.session.render() is None
        assert h.session.robot.halted is not None and "stopped giving frames" in h.session.robot.halted
    (error,) = h.of_type("error")
    assert error["message"].endswith("; the session is stopped")
    assert all(("servoStop", (10.0,)) in arm.calls for arm in fake.arms.values())  # both arms stopped


def test_a_stream_stuck_in_a_command_is_a_fault_and_no_second_stream_starts(monkeypatch) -> None:
    import threading

    from telecam.sim import Workplace

    monkeypatch.setattr("telecam.robots.bridge.STREAM_JOIN_S", 0.2)
    robot = URRobot(HOSTS, connect=FakeRTDE())
    release, sending = threading.Event(), threading.Event()

    def hangs(targets: ServoTargets) -> None:
        sending.set()
        release.wait(10.0)  # as a command that waits for a controller that does not answer

    monkeypatch.setattr(robot, "servo", hangs)
    bridge = RobotBridge(robot, threaded=True)
    with Workplace("pick", width=16, height=16, rig="ur") as wp:
        bridge.start_trial(wp)
        assert sending.wait(10.0)
        first = bridge._thread
        with pytest.raises(RobotError, match=r"^robot: the servo stream did not end in 0.2 s \(a command hangs\)"):
            bridge.start_trial(wp)
        assert bridge._thread is None and first is not None and first.is_alive()  # no second stream beside it
    release.set()
    first.join(5.0)
    assert not first.is_alive()
    bridge.close()
