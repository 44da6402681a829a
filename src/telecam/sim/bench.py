"""The simulator's speed: render frame rate and physics real-time factor (``telecam sim-bench``).

- *Render fps*: frames of ``width`` x ``height`` per wall-clock second, the camera orbiting the
  target through the feasible region (one :meth:`Workplace.render` per view).
- *Real-time factor while rendering*: simulated seconds per wall-clock second of a session that
  holds the red cube and alternates one second of gripper motion with one second of camera
  motion, in commands of ``1 / video_fps`` s, rendering one frame after every command: the
  video runs at ``video_fps`` frames per *simulated* second.
- *Real-time factor of the physics alone*: the same session without frames.
- *Real-time factor while streaming*: the same motions in commands of 10 ms, with a frame rendered
  whenever ``1 / video_fps`` s of *wall-clock* time have passed (a live video at ``video_fps``
  frames/s, the station's case), for ``seconds / 5`` wall-clock seconds.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from telecam.errors import ConfigError
from telecam.geometry.spherical import Viewpoint
from telecam.sim import constants as C
from telecam.sim.scripted import pick
from telecam.sim.workplace import Workplace

__all__ = ["BenchResult", "run_bench"]


@dataclass(frozen=True)
class BenchResult:
    """Figures of one benchmark run: the best of ``repeats`` windows (wall-clock with
    ``time.perf_counter``; the best window is the one least disturbed by other processes) and
    the median."""

    task: str
    width: int
    height: int
    frames: int
    repeats: int
    render_fps: float
    render_fps_median: float
    video_fps: float
    sim_seconds: float
    realtime_factor_rendering: float
    realtime_factor_rendering_median: float
    realtime_factor_physics: float
    realtime_factor_streaming: float
    streamed_fps: float

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _orbit(i: int, n: int) -> Viewpoint:
    """The ``i``-th of ``n`` views sweeping the default feasible region."""
    u = i / max(1, n - 1)
    return Viewpoint.from_degrees(55.0 + 25.0 * np.sin(6 * np.pi * u), -50.0 + 140.0 * u)


def _session(wp: Workplace, seconds: float, video_fps: float, render: bool) -> float:
    """Wall-clock seconds of ``seconds`` simulated seconds of alternating control (see module docstring)."""
    wp.reset()
    if not pick(wp):
        raise ConfigError(f"benchmark: the scripted pick failed in task {wp.task!r}")
    dt = 1.0 / video_fps
    n = round(seconds * video_fps)
    per_block = max(1, round(video_fps))
    start = time.perf_counter()
    for i in range(n):
        _motion(wp, i, per_block, dt)
        if render:
            wp.render()
    return time.perf_counter() - start


def _motion(wp: Workplace, k: int, per_block: int, dt: float) -> None:
    """Command ``k`` of the alternating session: gripper blocks and camera blocks of ``per_block`` commands."""
    phase = 2 * np.pi * k / per_block
    if (k // per_block) % 2 == 0:  # gripper: a small circle, up and down
        v = 0.1 * np.array([np.cos(phase), np.sin(phase), 0.3 * np.sin(2 * phase)])
        wp.move_gripper(v, 0.5 * np.cos(phase), dt)
    else:  # camera: orbit
        wp.set_camera(_orbit(k % (2 * per_block), 2 * per_block), dt=dt)


def _streaming(wp: Workplace, wall_seconds: float, video_fps: float) -> tuple[float, float]:
    """Real-time factor and frame rate of physics run flat out under a live video of ``video_fps`` frames/s."""
    wp.reset()
    if not pick(wp):
        raise ConfigError(f"benchmark: the scripted pick failed in task {wp.task!r}")
    dt, frames, k = 0.01, 0, 0
    t0, sim0 = time.perf_counter(), wp.time
    next_frame = t0
    while (now := time.perf_counter()) - t0 < wall_seconds:
        if now >= next_frame:
            wp.render()
            frames += 1
            next_frame += 1.0 / video_fps
        else:
            _motion(wp, k, 100, dt)
            k += 1
    wall = time.perf_counter() - t0
    return (wp.time - sim0) / wall, frames / wall


def _render_window(wp: Workplace, frames: int) -> float:
    start = time.perf_counter()
    for i in range(frames):
        wp.set_camera(_orbit(i, frames))
        wp.render()
    return frames / (time.perf_counter() - start)


def run_bench(
    task: str = "top-place",
    *,
    width: int = C.DEFAULT_WIDTH,
    height: int = C.DEFAULT_HEIGHT,
    frames: int = 300,
    seconds: float = 10.0,
    video_fps: float = 30.0,
    repeats: int = 3,
    rig: str = "floating",
) -> BenchResult:
    """Measure the render fps and the real-time factors; see the module docstring. ``rig``: the
    workplace's rig (``"ur"``: the two arms; every camera placement there solves the camera arm)."""
    if frames < 1 or not seconds > 0 or not video_fps > 0 or repeats < 1:
        raise ConfigError(
            f"benchmark: need frames >= 1, seconds > 0, fps > 0, repeats >= 1; got {frames}, {seconds}, "
            f"{video_fps}, {repeats}"
        )
    with Workplace(task, width=width, height=height, rig=rig) as wp:
        _render_window(wp, 5)  # warm up: GL context, shaders
        fps = [_render_window(wp, frames) for _ in range(repeats)]
        rendering = [seconds / _session(wp, seconds, video_fps, render=True) for _ in range(repeats)]
        physics = max(seconds / _session(wp, seconds, video_fps, render=False) for _ in range(repeats))
        streaming = max((_streaming(wp, seconds / 5, video_fps) for _ in range(repeats)), key=lambda x: x[0])
    return BenchResult(
        task=task,
        width=width,
        height=height,
        frames=frames,
        repeats=repeats,
        render_fps=max(fps),
        render_fps_median=float(np.median(fps)),
        video_fps=video_fps,
        sim_seconds=seconds,
        realtime_factor_rendering=max(rendering),
        realtime_factor_rendering_median=float(np.median(rendering)),
        realtime_factor_physics=physics,
        realtime_factor_streaming=streaming[0],
        streamed_fps=streaming[1],
    )
