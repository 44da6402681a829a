"""Helpers of the station tests: a fixed predictor, a tiny checkpoint, a session without a server."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.data.video import videos_folder
from telecam.geometry import Viewpoint
from telecam.geometry.reach import ViewReach
from telecam.lifecycle.serving import ServingModel
from telecam.model.api import ScoredView
from telecam.station.config import StationConfig
from telecam.station.protocol import CameraInput, Control, Message, Request, Reset, Toggle, unpack_frame
from telecam.station.runner import SessionRunner
from telecam.station.session import Session
from telecam.station.streaming import LatestFrame, Outbox
from telecam.station.video import VideoStore

TINY_CONFIG = {"hidden": (32, 32), "motion_hidden": 16, "motion_dim": 8, "n_sphere": 300}
"""A model small enough to train in about a second (the station does not care how good it is)."""


class FixedPredictor:
    """Always the same ranked views about the state's target (implements ``Predictor``)."""

    def __init__(self, views: list[tuple[Viewpoint, float]]) -> None:
        self.views = views
        self.calls = 0

    def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]:
        self.calls += 1
        out = [ScoredView(v, v.position(state.target.position), s) for v, s in self.views]
        return sorted(out, key=lambda v: -v.score)[:top_k]


def make_tiny_model(out: Path, sequences: int = 16) -> Path:
    """Train and save a tiny checkpoint (version 0) into ``out``."""
    from telecam.model.checkpoint import save_checkpoint
    from telecam.model.config import ModelConfig
    from telecam.operators import generate
    from telecam.training.config import TrainConfig
    from telecam.training.dataset import TrainingSet
    from telecam.training.loop import train_network

    cfg = ModelConfig(**TINY_CONFIG)  # type: ignore[arg-type]
    net = train_network(
        TrainingSet.build(generate(sequences, seed=0), cfg, along=0), cfg, TrainConfig(epochs=1, progress=False)
    )
    save_checkpoint(out, net, cfg, {"version": 0})
    return out


class FakeClock:
    """A clock the test moves by hand (seconds)."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


class Harness:
    """A :class:`Session` with its records and messages collected, stepped by hand; ``config``:
    :class:`StationConfig` fields over a small test station's."""

    def __init__(self, *, predictor: Any = None, clock: Callable[[], float] | None = None, **config: Any) -> None:
        settings = {"width": 64, "height": 36, "task": "pick", "mode": "assist", "db": Path("unused.db"), **config}
        self.config = StationConfig(**settings)
        views = [(Viewpoint.from_degrees(40.0, 70.0), 0.9), (Viewpoint.from_degrees(75.0, -30.0), 0.6)]
        self.predictor = predictor or FixedPredictor(views)
        self.serving = ServingModel(self.predictor, 7, swap_every=5)
        self.records: list[ControlSequence] = []
        self.messages: list[dict[str, Any]] = []
        self.session = self.make_session(clock if clock is not None else time.monotonic)

    def make_session(self, clock: Callable[[], float]) -> Session:
        """The session under test (a subclass may make another kind)."""
        return Session("S" * 22, self.config, self.serving, record=self.records.append, post=self.post, clock=clock)

    def post(self, message: dict[str, Any], key: str | None = None) -> None:
        self.messages.append(message)

    def __enter__(self) -> Harness:
        self.session.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.session.close()

    def run(self, seconds: float, dt: float = 1 / 30) -> None:
        """Step the session for ``seconds`` of wall-clock time in ticks of ``dt``."""
        for _ in range(round(seconds / dt)):
            self.session.step(dt)

    def of_type(self, kind: str) -> list[dict[str, Any]]:
        return [m for m in self.messages if m.get("type") == kind]


def right_up(view: Viewpoint) -> tuple[np.ndarray, np.ndarray]:
    """The viewing frame's right and up axes (world) for ``view``."""
    from telecam.sim.viewing import view_axes

    axes = view_axes(view)
    return axes[:, 0], axes[:, 1]


def hold_keys(page: Any, *keys: str, ms: int) -> None:
    """Hold ``keys`` down together on a Playwright ``page`` (pressed in order, released in reverse) for ``ms`` ms."""
    for key in keys:
        page.keyboard.down(key)
    page.wait_for_timeout(ms)
    for key in reversed(keys):
        page.keyboard.up(key)


def video_notice(page: Any, words: str) -> str:
    """The notice on the video (``showVideoNotice`` of ``app.js``) once it shows ``words``, on a Playwright ``page``."""
    shown = "!document.getElementById('notice').hidden"
    page.wait_for_function(f"{shown} && document.getElementById('notice').textContent.includes({words!r})",
                           timeout=10_000)  # fmt: skip
    return str(page.text_content("#notice"))


class ShownFrames(LatestFrame):
    """A frame slot that keeps every frame put in it (what the page was sent): ``(header, jpeg)``."""

    def __init__(self) -> None:
        super().__init__()
        self.shown: list[tuple[Any, bytes]] = []

    def put(self, data: bytes) -> int:
        self.shown.append(unpack_frame(data))
        return super().put(data)


MIN_TICK_GAP_S = 0.003
"""The least wall time between two frames of :func:`record_attempts`: a frame's stamp is in whole
milliseconds, and the recorder keeps only the later of two frames stamped in the same one (which
the station's pacer, at least half a period apart, never makes; a test ticking flat out would)."""


def record_attempts(
    folder: Path,
    attempts: int = 2,
    *,
    budget_mb: float = 100.0,
    ticks: int | Sequence[int] = 12,
    nudge: bool = False,
    **config: Any,
) -> tuple[list[ControlSequence], list[list[tuple[Any, bytes]]], VideoStore, list[str]]:
    """Run a session with a video recorder through ``attempts`` pick attempts (a few idle ticks, a
    view request, ``ticks`` ticks of flight (or ``ticks[i]`` for attempt ``i``), with ``nudge`` then
    the trackpad held right for 3 ticks, the final action, a new trial), ticked by its runner as the
    station ticks it. Returns the records, the frames the page was sent during each attempt, the
    store (flushed; files under ``folder/s.db.videos``) and the notices the store gave."""
    notices: list[str] = []
    store = VideoStore(videos_folder(folder / "s.db"), budget_bytes=int(budget_mb * 2**20), fps=30.0,
                       notify=notices.append)  # fmt: skip
    frames = ShownFrames()
    h = Harness(**config)
    h.session = Session("S" * 22, h.config, h.serving, record=h.records.append, post=h.post, video=store.recorder())
    runner = SessionRunner(h.session, fps=30.0, quality=80, frames=frames, outbox=Outbox())
    black = b""
    last = [float("-inf")]

    def tick() -> None:  # one frame, at least MIN_TICK_GAP_S after the previous one
        time.sleep(max(0.0, MIN_TICK_GAP_S - (time.monotonic() - last[0])))
        runner.tick(1 / 30, black)
        last[0] = time.monotonic()

    per_attempt: list[list[tuple[Any, bytes]]] = []
    seq = 0
    with h:
        for i in range(attempts):
            start = len(frames.shown) - 1 if per_attempt else 0  # the frame of the tick that began the trial
            flight = ticks if isinstance(ticks, int) else ticks[i]
            script: list[Message | None] = [None] * 4 + [Request(seq + 1)] + [None] * flight
            seq += 1
            if nudge:
                script += [Control(seq + 1, camera=CameraInput(True, (1.0, 0.0))), None, None, Control(seq + 2)]
                seq += 2
            script.append(Toggle(seq + 1))
            seq += 1
            for message in script:
                if message is not None:
                    h.session.submit(message)
                before = len(h.records)
                tick()
                if len(h.records) > before:
                    per_attempt.append(frames.shown[start:-1])
            seq += 1
            h.session.submit(Reset(seq))
            tick()
    store.flush()
    return h.records, per_attempt, store, notices
