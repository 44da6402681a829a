"""``telecam station-bench --recording``: what each way of recording the operator's video costs.

Frames of the real workplace (the ``top-place`` scene, the camera circling the target) are
rendered and JPEG-encoded once, as the stream does; then each way of recording them is timed
on its own, the CPU time of the whole process per frame (every thread: what the stream's thread
competes with on a small machine) and the bytes per minute at the stream's rate:

- ``mjpeg``: the stream's own JPEGs muxed into Matroska (what the station does,
  :mod:`telecam.station.video`);
- ``h264``: an H.264 encode of the RGB frames with PyAV (libx264, ``yuv420p``, one thread, at
  the presets given), as a background thread would do it.
"""

from __future__ import annotations

import tempfile
import time
from fractions import Fraction
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["recording_costs"]


def _frames(width: int, height: int, n: int, quality: int) -> tuple[list[np.ndarray], list[bytes]]:
    from telecam.geometry.spherical import Viewpoint
    from telecam.sim import Workplace
    from telecam.station.streaming import encode_jpeg

    with Workplace("top-place", width=width, height=height) as wp:
        images = []
        for i in range(n):
            wp.set_camera(Viewpoint.from_degrees(45.0 + 10.0 * np.sin(i / 15), 3.0 * i, wp.camera_view.r))
            images.append(wp.render())
    return images, [encode_jpeg(im, quality) for im in images]


def _mjpeg(jpegs: list[bytes], width: int, height: int, fps: float, path: Path) -> None:
    import av

    with av.open(str(path), "w", format="matroska") as c:
        s = c.add_stream("mjpeg", rate=round(fps))
        s.width, s.height, s.pix_fmt, s.time_base = width, height, "yuvj420p", Fraction(1, 1000)
        for i, jpeg in enumerate(jpegs):
            p = av.Packet(jpeg)
            p.stream, p.pts, p.dts, p.time_base = s, round(1e3 * i / fps), round(1e3 * i / fps), Fraction(1, 1000)
            c.mux(p)


def _h264(images: list[np.ndarray], fps: float, preset: str, path: Path) -> None:
    import av

    with av.open(str(path), "w", format="mp4") as c:
        s = c.add_stream("libx264", rate=round(fps), options={"preset": preset, "crf": "23", "threads": "1"})
        s.width, s.height, s.pix_fmt = images[0].shape[1], images[0].shape[0], "yuv420p"
        for i, im in enumerate(images):
            frame = av.VideoFrame.from_ndarray(im, format="rgb24")
            frame.pts = i
            c.mux(s.encode(frame))
        c.mux(s.encode(None))


def recording_costs(
    width: int = 1280, height: int = 720, fps: float = 30.0, frames: int = 90, quality: int = 80,
    presets: tuple[str, ...] = ("ultrafast", "veryfast"),
) -> list[dict[str, Any]]:  # fmt: skip
    """One row per way of recording: ``way``, CPU ``ms_per_frame`` (the process, all threads),
    wall-clock ``wall_ms_per_frame``, ``mb_per_minute`` at ``fps``."""
    images, jpegs = _frames(width, height, frames, quality)
    ways: list[tuple[str, Any]] = [("mjpeg (the stream's JPEGs)", lambda p: _mjpeg(jpegs, width, height, fps, p))]
    ways += [(f"h264 {preset}", lambda p, pr=preset: _h264(images, fps, pr, p)) for preset in presets]
    out = []
    with tempfile.TemporaryDirectory(prefix="telecam-recording-") as tmp:
        for i, (name, run) in enumerate(ways):
            path = Path(tmp) / f"{i}.video"
            c0, w0 = time.process_time(), time.perf_counter()
            run(path)
            cpu, wall = time.process_time() - c0, time.perf_counter() - w0
            out.append({"way": name, "ms_per_frame": round(1e3 * cpu / frames, 2),
                        "wall_ms_per_frame": round(1e3 * wall / frames, 2),
                        "mb_per_minute": round(path.stat().st_size / frames * fps * 60 / 2**20, 1)})  # fmt: skip
    return out
