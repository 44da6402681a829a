"""Test doubles and a tick loop for the camera controllers (shared by tests/camera)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from telecam.camera import CameraContext, CameraController, CameraTick
from telecam.data import Gripper, ManipulationState, Target
from telecam.geometry import Viewpoint
from telecam.geometry.reach import ViewReach
from telecam.model.api import ScoredView

TARGET = np.array([0.1, -0.05, 0.025])
GRIPPER = np.array([0.1, -0.05, 0.2])
IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])
DT = 1.0 / 60.0


def make_state(view: Viewpoint, target: np.ndarray = TARGET) -> ManipulationState:
    """A manipulation state with the camera at ``view`` about ``target``."""
    return ManipulationState(
        "pick", Target(target, IDENTITY, 4), Gripper(GRIPPER, IDENTITY, 0.085), np.zeros((0, 8)), view.position(target)
    )


@dataclass
class FixedPredictor:
    """Returns the given ``(view, score)`` pairs, best first; records each call's ``top_k``."""

    views: Sequence[tuple[Viewpoint, float]]
    calls: list[int] = field(default_factory=list)

    def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]:
        self.calls.append(top_k)
        target = state.target.position
        scored = [
            ScoredView(v, v.position(target), s) for v, s in self.views if reach is None or reach.reachable(v, target)
        ]
        return sorted(scored, key=lambda s: -s.score)[:top_k]


@dataclass
class Run:
    """The ticks of a driven controller and the contexts they answered."""

    ticks: list[CameraTick] = field(default_factory=list)
    contexts: list[CameraContext] = field(default_factory=list)

    @property
    def views(self) -> list[Viewpoint]:
        return [t.view for t in self.ticks]

    @property
    def last(self) -> Viewpoint:
        return self.ticks[-1].view


Inputs = Callable[[int], dict[str, object]]


def drive(cam: CameraController, steps: int, start: Viewpoint, inputs: Inputs | None = None, t0: float = 0.0) -> Run:
    """Tick ``cam`` ``steps`` times at 60 Hz from ``start``; ``inputs(i)`` gives extra context fields."""
    run, view, t = Run(), start, t0
    for i in range(steps):
        extra = dict(inputs(i)) if inputs else {}
        extra.setdefault("gripper", GRIPPER)
        if extra.get("request") and "state" not in extra:
            extra["state"] = make_state(view)
        ctx = CameraContext(t, view, TARGET, **extra)  # type: ignore[arg-type]
        tick = cam.update(ctx, DT)
        run.contexts.append(ctx)
        run.ticks.append(tick)
        view, t = tick.view, t + DT
    return run
