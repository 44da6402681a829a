"""The real camera's source (PyAV) on a small generated video file, and its one-line failures."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from telecam.errors import ConfigError, RobotError
from telecam.robots.interface import Frame
from telecam.robots.video import AVVideo

av = pytest.importorskip("av")  # in the dev extra (scripts/setup installs it)

FPS = 10
LEVELS = (30, 90, 150, 210)
"""The grey level of each frame of the generated video."""


@pytest.fixture
def video_file(tmp_path: Path) -> Path:
    """A 64 x 48 MPEG-4 video of len(LEVELS) flat grey frames at FPS frames/s."""
    path = tmp_path / "camera.mp4"
    with av.open(str(path), "w") as out:
        stream = out.add_stream("mpeg4", rate=FPS)
        stream.width, stream.height, stream.pix_fmt = 64, 48, "yuv420p"
        for level in LEVELS:
            frame = av.VideoFrame.from_ndarray(np.full((48, 64, 3), level, np.uint8), format="rgb24")
            out.mux(stream.encode(frame))
        out.mux(stream.encode(None))
    return path


def test_frames_come_in_order_with_their_times(video_file: Path) -> None:
    source = AVVideo(str(video_file), start=False)
    try:
        frames = list(source.frames())
    finally:
        source.close()
    assert [f.image.shape for f in frames] == [(48, 64, 3)] * len(LEVELS)
    assert np.allclose([f.image.mean() for f in frames], LEVELS, atol=3.0)
    assert np.allclose([f.t for f in frames], np.arange(len(LEVELS)) / FPS)


def test_read_gives_the_latest_frame_and_a_file_keeps_its_last(video_file: Path) -> None:
    source = AVVideo(str(video_file))
    try:
        source._thread.join(10.0)  # a file decodes at once: the latest is its last frame
        frame = source.read()
    finally:
        source.close()
    assert frame.image.dtype == np.uint8 and abs(frame.image.mean() - LEVELS[-1]) < 3.0
    assert frame.t == pytest.approx((len(LEVELS) - 1) / FPS)


def test_a_missing_device_is_one_line_naming_it(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"^video: cannot open '/dev/video97' \(.*\); --video names a V4L2 device"):
        AVVideo("/dev/video97")
    with pytest.raises(ConfigError, match=r"^video: cannot open .*nothing.mp4"):
        AVVideo(str(tmp_path / "nothing.mp4"))


def test_without_pyav_the_error_names_the_package(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "av", None)
    with pytest.raises(ConfigError, match=r"^video: --video needs PyAV: .*\[robots\]"):
        AVVideo("/dev/video0")


def test_a_source_that_stops_giving_frames_is_a_fault_not_a_frozen_picture(video_file: Path, monkeypatch) -> None:
    import time

    monkeypatch.setattr("telecam.robots.video.FRAME_STALE_S", 0.5)

    class Stalls(AVVideo):
        def frames(self):  # a device that gives one frame, then nothing (its cable pulled)
            yield Frame(np.zeros((2, 2, 3), np.uint8), 0.0)
            self._stop.wait(10.0)

    source = Stalls(str(video_file))
    try:
        assert source.read().image.shape == (2, 2, 3)
        time.sleep(0.8)
        with pytest.raises(RobotError, match=r"^video: no new frame from '.*camera.mp4' in 0.5 s$"):
            source.read()
    finally:
        source.close()
