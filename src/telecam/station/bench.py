"""``telecam station-bench``: what a Chromium tab gets from a real ``telecam serve`` on loopback.

The benchmark starts ``telecam serve`` as a subprocess on a free port of 127.0.0.1 (manual
camera, no online training, a random token), opens its page in Debian's Chromium, headless,
driven by Playwright, and measures in the page:

- **frames/s received**: frames decoded and drawn into the page's canvas per second over
  ``seconds`` seconds (after a warm-up), at the stream's size;
- **input-to-frame delay**: with the gripper trigger (Shift) held, a key press (D or A, in
  turns) until the first frame whose stamp says the station applied that input is drawn
  (``drawn``), and until the page's next animation frame after that (``shown``, when the
  compositor can put it on screen). The page's clock measures both ends.

The station's own per-tick timings (step, render, encode) are reported beside them.
"""

from __future__ import annotations

import contextlib
import os
import platform
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from telecam.errors import ConfigError
from telecam.station.benchmarks.served import get_json
from telecam.station.config import station_default

__all__ = [
    "CHROMIUM",
    "CHROMIUM_FLAGS",
    "BenchSettings",
    "format_result",
    "launch_chromium",
    "run_bench",
    "served",
    "summary",
]

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_FLAGS = (
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
)  # fmt: skip
"""The flags the project runs Chromium with (no network beyond loopback, no GPU)."""


def launch_chromium(playwright: Any, executable: str = CHROMIUM) -> Any:
    """A headless Chromium browser (Playwright) with :data:`CHROMIUM_FLAGS`; never downloads one."""
    if not Path(executable).exists():
        raise ConfigError(f"chromium not found at {executable} (install Debian's chromium package)")
    return playwright.chromium.launch(executable_path=executable, headless=True, args=list(CHROMIUM_FLAGS))


@dataclass(frozen=True)
class BenchSettings:
    """``width`` x ``height`` pixels at ``fps`` asked for; frames counted for ``seconds``;
    ``presses`` key presses timed; ``model`` served (``None``: the default model); ``trainer``:
    measure with the online trainer busy (the database is seeded with 50 simulated records and,
    with the default model, its 400 demonstrations are the base data, so the first round is
    still training when the measurement ends); ``video``: the station records the operator's video
    (as ``telecam serve`` does by default). The ``telecam station-bench`` flags are made from
    the fields' ``metadata`` (:mod:`telecam.cli.fields`)."""

    width: int = field(default=1280, metadata={"help": None})
    height: int = field(default=720, metadata={"help": None})
    fps: float = field(default=station_default("fps"), metadata={"help": "the stream rate asked for"})
    rig: str = field(default=station_default("rig"), metadata={"help": "the workplace: ur (two arms) or floating"})
    seconds: float = field(default=10.0, metadata={"help": "how long to count frames"})
    presses: int = field(default=30, metadata={"help": "key presses timed for the delay"})
    warmup_s: float = 2.0
    model: str | None = field(
        default=None, metadata={"help": "checkpoint to serve (default: the default model)", "metavar": "DIR"}
    )
    chromium: str = field(default=CHROMIUM, metadata={"help": None, "metavar": "PATH"})
    trainer: bool = field(default=False, metadata={"help": "measure while the online trainer trains"})
    video: bool = field(default=True, metadata={"help": "measure with the operator's video not recorded"})

    def __post_init__(self) -> None:
        if not (self.seconds > 0 and self.presses >= 1 and self.warmup_s >= 0):
            raise ConfigError(
                f"station-bench: need seconds > 0, presses >= 1, warm-up >= 0; got {self.seconds}, {self.presses}"
            )
        from telecam.sim.scene import check_rig  # here: the CLI builds its parser from this module

        check_rig(self.rig)


def summary(values: list[float]) -> dict[str, float]:
    """``n``, ``p50``, ``p95``, ``mean`` and ``max`` of ``values`` (at least one), rounded to 0.1.

    >>> summary([10.0, 20.0, 30.0])["p95"]
    29.0
    """
    a = np.asarray(values, dtype=np.float64)
    p50, p95 = (round(float(np.percentile(a, q)), 1) for q in (50, 95))
    return {
        "n": int(a.size),
        "p50": p50,
        "p95": p95,
        "mean": round(float(a.mean()), 1),
        "max": round(float(a.max()), 1),
    }


def _measure(page: Any, s: BenchSettings) -> dict[str, Any]:
    page.wait_for_function("window.telecam && window.telecam.frames > 5", timeout=60_000)
    time.sleep(s.warmup_s)
    # the frames drawn between two drawn frames, over the station's clock between their making (a
    # count between two arbitrary moments is off by up to a frame in all, 0.05 frames/s over 20 s
    # at 30, and the page's decode adds a few ms of jitter at each end); beside it the frames the
    # station made in that span, and how old the last frame was at the end (a stall there shows)
    last = "[window.telecam.frames, window.telecam.lastFrame, performance.now()]"
    f0, first, _ = page.evaluate(last)
    time.sleep(s.seconds)
    f1, final, end = page.evaluate(last)
    counted_s = (final["stamp"] - first["stamp"]) / 1e3
    fps = (f1 - f0) / counted_s
    k = min(int(f1 - f0), 500)
    transit, decode = page.evaluate(f"[window.telecam.transit.slice(-{k}), window.telecam.decode.slice(-{k})]")
    page.keyboard.down("Shift")
    time.sleep(0.3)
    drawn, shown = [], []
    for i in range(s.presses):
        page.wait_for_function("window.telecam.pending() === 0", timeout=5_000)
        # the last frame's shown delay is pushed from an animation frame after it is drawn: let it
        # land before clearing, or it counts for this press with no drawn delay beside it
        page.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        page.evaluate("window.telecam.delays.length = 0; window.telecam.shownDelays.length = 0")
        key = "KeyD" if i % 2 == 0 else "KeyA"
        page.keyboard.down(key)
        page.wait_for_function("window.telecam.shownDelays.length > 0", timeout=5_000)
        d, sh = page.evaluate("[window.telecam.delays[0], window.telecam.shownDelays[0]]")
        drawn.append(float(d))
        shown.append(float(sh))
        time.sleep(0.12)
        page.keyboard.up(key)
        time.sleep(0.12)
    page.keyboard.up("Shift")
    return {"fps_received": round(fps, 2), "frames_counted": int(f1 - f0), "seconds_counted": round(counted_s, 3),
            "frames_made": int(final["frame"] - first["frame"]), "last_frame_age_ms": round(end - final["at"], 1),
            "delay_drawn_ms": summary(drawn), "delay_shown_ms": summary(shown),
            "frame_transit_ms": summary(transit), "frame_decode_ms": summary(decode)}  # fmt: skip


@contextlib.contextmanager
def served(settings: BenchSettings, *, mode: str = "manual", task: str = "top-place") -> Iterator[tuple[str, str]]:
    """A real ``telecam serve`` subprocess (:func:`telecam.station.benchmarks.served.launch`) with a
    throw-away database (online training only with ``settings.trainer``, the database then seeded
    with 50 records); yields its address and token, and ends it."""
    from telecam.station.benchmarks.served import launch

    args = ["--width", str(settings.width), "--height", str(settings.height), "--fps", str(settings.fps),
            "--mode", mode, "--task", task, "--rig", settings.rig]  # fmt: skip
    if not settings.video:
        args.append("--no-video")
    with launch(args, model=settings.model, trainer=settings.trainer, seed_records=50 if settings.trainer else 0) as s:
        yield s.base, s.token


def run_bench(settings: BenchSettings) -> dict[str, Any]:
    """Run the benchmark (see the module docstring); a JSON-ready dict of the figures."""
    from playwright.sync_api import sync_playwright

    load = round(os.getloadavg()[0], 2)  # other work on the machine before the benchmark starts
    with served(settings) as (base, token):
        with sync_playwright() as pw:
            browser = launch_chromium(pw, settings.chromium)
            try:
                page = browser.new_page(viewport={"width": 1700, "height": 1000})
                page.goto(f"{base}/?token={token}")
                figures = _measure(page, settings)
                version = browser.version
            finally:
                browser.close()
        stats = get_json(f"{base}/api/stats", token, 5.0)
    session = stats["sessions"][0] if stats.get("sessions") else {}
    trainer = stats.get("trainer") or {}
    video = stats.get("video") or {}
    produced = session.get("frames_produced") or 0
    return {
        "settings": asdict(settings),
        **figures,
        "station": {
            "frames_sent": stats.get("frames_sent"),
            "frames_dropped": session.get("frames_dropped"),
            "timing_ms": session.get("timing_ms"),
            "trainer_running": bool(trainer.get("running")),
            "trainer_checkpoint": trainer.get("latest_version"),
            "video_recorded": bool(video) and video.get("stopped") is None,
            "video_bytes": video.get("bytes"),
            "video_bytes_per_minute": round(video["bytes"] / produced * settings.fps * 60)
            if video and produced
            else None,
        },
        "machine": {
            "cpus": os.cpu_count(),
            "processor": platform.processor() or platform.machine(),
            "chromium": version,
            "load_average_1m": load,
        },
    }


def format_result(r: dict[str, Any]) -> str:
    """The figures as a few lines of text."""
    s, d, sh, st = r["settings"], r["delay_drawn_ms"], r["delay_shown_ms"], r["station"]
    t = st.get("timing_ms") or {}
    return "\n".join([
        f"stream {s['width']}x{s['height']} at {s['fps']:g} fps asked: {r['fps_received']:.2f} frames/s received "
        f"by the tab ({r['frames_counted']} frames drawn of {r['frames_made']} made in {r['seconds_counted']:.3f} s "
        f"of the station's clock, between two drawn frames; the last {r['last_frame_age_ms']:.0f} ms old at the end)",
        f"input-to-frame delay over {d['n']} key presses: drawn p50 {d['p50']:.1f} ms, p95 {d['p95']:.1f} ms, "
        f"max {d['max']:.1f} ms; shown p50 {sh['p50']:.1f} ms, p95 {sh['p95']:.1f} ms",
        f"per frame: station -> page p50 {r['frame_transit_ms']['p50']:.1f} ms, arrival -> drawn p50 "
        f"{r['frame_decode_ms']['p50']:.1f} ms",
        f"station per tick: step {t.get('step', 0):.1f} ms, render {t.get('render', 0):.1f} ms, encode "
        f"{t.get('encode', 0):.1f} ms; {st.get('frames_dropped')} frames dropped; online trainer "
        f"{'running' if st.get('trainer_running') else 'off'}; video "
        + (f"recorded ({t.get('record', 0):.2f} ms per tick, {st['video_bytes_per_minute'] / 2**20:.1f} MB per minute "
           f"at {s['fps']:g} frames/s)" if st.get("video_recorded") else "not recorded"),
        f"machine: {r['machine']['cpus']} CPUs (load average {r['machine']['load_average_1m']} before the run), "
        f"Chromium {r['machine']['chromium']}",
    ])  # fmt: skip
