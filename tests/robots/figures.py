"""The bridge's figures in docs/robots.md (``PYTHONPATH=. .venv/bin/python -m tests.robots.figures``).

- *Follow gap*: the recorded session (:data:`tests.robots.robot_helpers.SESSION`) through the UR
  backend (fake RTDE interfaces) against the same session on the MuJoCo backend: the largest gap,
  rad, between a servoJ target and the simulated joints at the same time, per arm; and the
  simulated joints' largest speed and acceleration (between the station's steps).
- *Stream rate*: the bridge's thread streaming to the fakes for ``seconds`` of wall-clock time:
  commands per second, and the median and the 99th percentile of the periods, ms.
"""

from __future__ import annotations

import time

import numpy as np

from telecam.robots.bridge import RobotBridge
from telecam.robots.mujoco import MujocoRobot
from telecam.robots.ur import URRobot
from telecam.sim import Workplace
from tests.robots.fakes import FakeRTDE, FakeVideo
from tests.robots.robot_helpers import HOSTS, RobotHarness, playback_times, servo_targets


def follow_gap() -> None:
    fake = FakeRTDE()
    with RobotHarness(RobotBridge(URRobot(HOSTS, connect=fake), FakeVideo(64, 36), threaded=False)) as h:
        h.play()
    with RobotHarness(RobotBridge(MujocoRobot("pick"), threaded=False)) as h:
        sim = h.play()
    q = np.array(sim.joints)
    speed = np.diff(q, axis=0) / np.diff(sim.times)[:, None]
    acceleration = np.diff(speed, axis=0) / np.diff(sim.times)[1:, None]
    for arm, cols in (("gripper", slice(0, 6)), ("camera", slice(6, 12))):
        targets = servo_targets(fake, arm)
        gap = np.abs(targets - sim.at(playback_times(sim, len(targets)))[:, cols]).max()
        print(f"{arm} arm: {len(targets)} servoJ commands, largest gap to the simulation {gap:.4f} rad; "
              f"simulated joints up to {np.abs(speed[:, cols]).max():.2f} rad/s, "
              f"{np.abs(acceleration[:, cols]).max():.1f} rad/s^2")  # fmt: skip


def stream_rate(seconds: float = 3.0) -> None:
    fake = FakeRTDE()
    bridge = RobotBridge(URRobot(HOSTS, connect=fake), threaded=True)
    with Workplace("pick", width=16, height=16, rig="ur") as wp:
        bridge.start_trial(wp)
        time.sleep(seconds)
        bridge.halt("done")
    stamps = np.array(fake.arms[HOSTS["gripper"]].stamps)
    periods = np.diff(stamps) * 1e3
    print(f"stream thread: {len(stamps) / (stamps[-1] - stamps[0]):.0f} commands/s per arm over {seconds:g} s; "
          f"period median {np.median(periods):.2f} ms, p99 {np.percentile(periods, 99):.2f} ms, "
          f"max {periods.max():.2f} ms")  # fmt: skip


if __name__ == "__main__":
    follow_gap()
    stream_rate()
