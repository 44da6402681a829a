"""``telecam serve --robot ...``: the real CLI, each way it cannot reach the robots ending in one line."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from telecam.cli import main
from telecam.errors import ConfigError
from tests.robots.fakes import FakeRobotiq, FakeRTDE

UR = ["serve", "--robot", "ur", "--gripper-ip", "10.0.0.16", "--camera-ip", "10.0.0.10"]


def _error(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


@pytest.fixture
def video(tmp_path: Path) -> str:
    """A one-frame video file (stands in for the camera's device)."""
    av = pytest.importorskip("av")
    import numpy as np

    path = tmp_path / "one.mp4"
    with av.open(str(path), "w") as out:
        s = out.add_stream("mpeg4", rate=10)
        s.width, s.height, s.pix_fmt = 32, 32, "yuv420p"
        out.mux(s.encode(av.VideoFrame.from_ndarray(np.zeros((32, 32, 3), np.uint8), format="rgb24")))
        out.mux(s.encode(None))
    return str(path)


def test_missing_and_misplaced_flags(capsys: pytest.CaptureFixture[str]) -> None:
    assert "robot: --robot ur needs --camera-ip, --video" in _error(
        capsys, ["serve", "--robot", "ur", "--gripper-ip", "A"]
    )
    assert "robot: --gripper-ip need --robot ur" in _error(capsys, ["serve", "--gripper-ip", "A"])
    assert "robot: --servo need --robot ur" in _error(capsys, ["serve", "--servo", "pose"])
    assert "a study (--study) runs on the simulation" in _error(
        capsys, [*UR, "--video", "/dev/video0", "--study", "study1"]
    )


def test_a_missing_video_device(capsys: pytest.CaptureFixture[str]) -> None:
    assert "video: cannot open '/dev/video97'" in _error(capsys, [*UR, "--video", "/dev/video97"])


def test_without_the_ur_rtde_package(capsys: pytest.CaptureFixture[str], monkeypatch, video: str) -> None:
    monkeypatch.setitem(sys.modules, "rtde_control", None)
    err = _error(capsys, [*UR, "--video", video])
    assert "robot: --robot ur needs the ur-rtde package: .venv/bin/pip install -e '.[robots]'" in err


def test_without_the_robots(capsys: pytest.CaptureFixture[str], monkeypatch, video: str) -> None:
    def refused(host: str, rate: float) -> tuple:
        raise RuntimeError(f"Error: Could not connect to: {host} at 30004, verify the IP")

    monkeypatch.setattr("telecam.robots.ur.rtde_connect", refused)
    err = _error(capsys, [*UR, "--video", video])
    assert "robot: cannot connect to the gripper arm (UR16e at 10.0.0.16): Error: Could not connect" in err


def test_the_fakes_connect_and_the_bridge_opens(video: str) -> None:
    from telecam.robots.config import RobotConfig, open_bridge

    fake, fingers = FakeRTDE(), FakeRobotiq()
    config = RobotConfig("ur", "10.0.0.16", "10.0.0.10", video)
    bridge = open_bridge(config, width=32, height=32, fps=10.0, connect=fake, fingers_connect=fingers)
    assert bridge is not None and sorted(fake.arms) == ["10.0.0.10", "10.0.0.16"]
    assert fingers.address == ("10.0.0.16", 63352) and fingers.commands[:4] == [
        "GET STA",
        "SET ACT 0 ATR 0",
        "GET STA",
        "SET ACT 1",
    ]
    assert bridge.video is not None and bridge.video.read().image.shape == (32, 32, 3)
    bridge.close()
    assert all(("disconnect", ()) in arm.calls for arm in fake.arms.values())
    assert open_bridge(RobotConfig(), width=32, height=32, fps=10.0) is None


def test_the_recording_flag_and_the_camera_device_are_different_settings() -> None:
    """``--no-video`` (StationConfig.video: no recording) and ``--video DEVICE`` (the robot's camera)
    once shared a destination, so ``--no-video`` alone read as a device given without ``--robot ur``."""
    import argparse

    from telecam.cli.fields import add_config_flags, config_kwargs
    from telecam.robots.config import RobotConfig
    from telecam.station.config import StationConfig

    p = argparse.ArgumentParser()
    add_config_flags(p, StationConfig)
    add_config_flags(p, RobotConfig)
    args = p.parse_args(["--no-video"])
    assert StationConfig(**config_kwargs(StationConfig, args)).video is False
    assert RobotConfig(**config_kwargs(RobotConfig, args)).video_device is None
    args = p.parse_args(["--robot", "ur", "--gripper-ip", "A", "--camera-ip", "B", "--video", "/dev/video0"])
    assert RobotConfig(**config_kwargs(RobotConfig, args)).video_device == "/dev/video0"
    assert StationConfig(**config_kwargs(StationConfig, args)).video is True


def test_the_robots_need_the_two_arm_workplace(capsys: pytest.CaptureFixture[str], video: str) -> None:
    err = _error(capsys, [*UR, "--video", video, "--rig", "floating"])
    assert "station: --robot ur drives the two arms; it needs --rig ur, got --rig floating" in err


def test_without_fingers_nothing_is_sent_to_a_gripper(video: str) -> None:
    from telecam.robots.config import RobotConfig, open_bridge

    fingers = FakeRobotiq()
    config = RobotConfig("ur", "10.0.0.16", "10.0.0.10", video, fingers="none")
    bridge = open_bridge(config, width=32, height=32, fps=10.0, connect=FakeRTDE(), fingers_connect=fingers)
    assert bridge is not None and bridge.fingers is None and fingers.commands == []
    bridge.close()
    with pytest.raises(ConfigError, match="--fingers need --robot ur"):
        RobotConfig(fingers="none")
