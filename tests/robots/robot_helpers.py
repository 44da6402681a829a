"""A recorded session (the station's messages, with the seconds each holds) and the station's
session driven by it on a robot (a :class:`~telecam.robots.bridge.RobotBridge`), stepped by hand."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telecam.robots.bridge import RobotBridge
from telecam.robots.limits import E_SERIES_RATE_HZ
from telecam.robots.stream import MAX_LAG_S
from telecam.station.protocol import CameraInput, Control, GripperInput, Message, Request, Toggle
from telecam.station.session import Session
from tests.robots.fakes import FakeRTDE
from tests.station.station_helpers import FakeClock, Harness

HOSTS = {"gripper": "10.0.0.16", "camera": "10.0.0.10"}
"""The arms' addresses in the tests (no robot answers at them)."""

SESSION: tuple[tuple[Message, float], ...] = (
    (Control(1, GripperInput(True, (1.0, 0.0, 0.0))), 0.8),  # the gripper right
    (Control(2, GripperInput(True, (0.0, 0.0, 0.0), 0.5)), 0.4),  # turning
    (Control(3), 0.2),  # released
    (Request(4), 1.6),  # the model's view: a flight of the camera arm
    (Control(5, camera=CameraInput(True, (1.0, 0.0))), 0.5),  # the trackpad
    (Control(6), 0.1),
    (Control(7, GripperInput(True, (0.0, -1.0, 0.0))), 0.6),  # the gripper down
    (Control(8), 0.1),
    (Toggle(9), 0.5),  # the pick attempt
)
"""A session of the pick task in the ``assist`` mode: about 4.8 s, the gripper and the camera both moving."""
FRAME_S = 1 / 30
"""The station's step, seconds (its frame rate)."""


@dataclass
class Trace:
    """What a run of :data:`SESSION` did: the workplace's times and joints (12,) after each step, the frames."""

    times: list[float] = field(default_factory=list)
    joints: list[np.ndarray] = field(default_factory=list)
    frames: set[tuple[int, ...]] = field(default_factory=set)
    """The shapes of the frames the session gave after its steps (as the station's runner asks)."""

    def at(self, t: np.ndarray) -> np.ndarray:
        """The workplace's joints ``(len(t), 12)`` at times ``t``, linearly interpolated."""
        q = np.array(self.joints)
        return np.stack([np.interp(t, self.times, q[:, j]) for j in range(q.shape[1])], axis=1)


class RobotHarness(Harness):
    """The station's test session (:class:`tests.station.station_helpers.Harness`) on ``robot``."""

    def __init__(self, robot: RobotBridge | None, **config: Any) -> None:
        self.robot = robot
        self.clock = FakeClock()  # the page's inputs age with the steps, not with this machine's speed
        super().__init__(clock=self.clock, **{"task": "pick", "mode": "assist", **config})

    def make_session(self, clock: Any) -> Session:
        return Session("R" * 22, self.config, self.serving, record=self.records.append, post=self.post, clock=clock,
                       robot=self.robot)  # fmt: skip

    def play(self, script: tuple[tuple[Message, float], ...] = SESSION) -> Trace:
        """Submit each message and step for its seconds; the workplace's joints after each step."""
        trace = Trace()
        wp = self.session.workplace
        trace.times.append(wp.time)
        trace.joints.append(wp.arm_joints())
        for message, seconds in script:
            self.session.submit(message)
            for _ in range(round(seconds / FRAME_S)):
                self.clock.now += FRAME_S
                self.session.step(FRAME_S)
                if self.session.robot.halted is not None:
                    return trace
                frame = self.session.render()
                if frame is not None:
                    trace.frames.add(frame.shape)
                trace.times.append(wp.time)
                trace.joints.append(wp.arm_joints())
        return trace


def servo_targets(fake: FakeRTDE, arm: str) -> np.ndarray:
    """The servoJ targets ``(n, 6)`` the fake ``arm`` (by its job) was sent, in order."""
    return np.array([call[0] for call in fake.arms[HOSTS[arm]].servos()])


def playback_times(sim: Trace, n: int) -> np.ndarray:
    """The workplace times of ``n`` periods played back from the start (the clock skips ahead where it
    trails the newest sample by more than ``MAX_LAG_S``, as the stream does)."""
    dt = 1 / E_SERIES_RATE_HZ
    times, t, k = np.empty(n), sim.times[0], 0
    for i in range(n):
        while k + 1 < len(sim.times) and sim.times[k + 1] < t + dt - 1e-12:
            k += 1
        newest = sim.times[min(k + 1, len(sim.times) - 1)]
        t = min(max(t + dt, newest - MAX_LAG_S), newest)
        times[i] = t
    return times
