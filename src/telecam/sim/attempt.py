"""Attempts: from a view request to the final action (paper Sec. 3.2.2's control sequences).

A *segment* begins when the operator takes camera control (a view request): it holds the
manipulation state of that moment and the camera positions visited, row 0 the view at the
request. Gripper motion ends the segment (it takes no more rows) but keeps it: a final action
(close = pick, open while holding = place) turns the latest segment into a
:class:`FinishedAttempt`, so the trajectory always ends at the view of the final action. A pick
that closed on the cube waits as a :class:`PickInHand` until the pick rule
(:class:`telecam.sim.grasp.GraspWatch`) decides it: a :class:`GraspEvent`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.data.record import SOURCES, ControlSequence
from telecam.data.state import ManipulationState, record_attempt
from telecam.errors import CommandError, ConfigError
from telecam.sim.constants import SAME_TIME_S
from telecam.sim.grasp import GraspOutcome, GraspWatch

__all__ = ["AttemptRecorder", "FinishedAttempt", "GraspEvent", "PickInHand", "Source"]

Source = Literal["auto", "manual"]
INSTANT_S = 1e-3
"""An instant camera jump right at the request is recorded this many seconds after it."""


@dataclass(frozen=True, eq=False)
class FinishedAttempt:
    """One attempt: the state at the request, the camera ``trajectory`` ``(K + 1, 4)`` rows
    ``[t, x, y, z]`` (seconds from the request, world metres), one source per row, the action
    and whether it succeeded; ``iou`` for a placement. Times are simulated seconds since the
    reset: ``request_time``, ``action_time`` (the final action) and, for a pick, ``decided_time``
    (when its ``grasp`` outcome was known: at the close, or once the cube was held or dropped;
    :mod:`telecam.sim.grasp`)."""

    state: ManipulationState
    trajectory: NDArray[np.float64]
    sources: tuple[Source, ...]
    action: Literal["pick", "place"]
    success: bool
    sim_task: str
    request_time: float
    iou: float | None = None
    action_time: float | None = None
    decided_time: float | None = None
    grasp: GraspOutcome | None = None
    visible: float | None = None
    """The share of the target's pixels the camera saw at the final action (``telecam.sim.occlusion``)."""

    def to_record(self, id: str, meta: Mapping[str, Any] | None = None) -> ControlSequence:
        """The telecam-sequence v1 record, through :func:`telecam.data.state.record_attempt`.

        ``meta`` gains ``sim_task``, ``request_time``, ``action_time`` and ``decided_time``
        (simulated seconds since the reset), for a pick its ``grasp`` outcome, for a placement its
        ``iou``, and ``visible`` (the target's visible share at the final action); the caller's keys win.
        """
        extra: dict[str, Any] = {"sim_task": self.sim_task, "request_time": round(self.request_time, 6)}
        for key in ("action_time", "decided_time"):
            if (value := getattr(self, key)) is not None:
                extra[key] = round(value, 6)
        if self.grasp is not None:
            extra["grasp"] = self.grasp
        for key in ("iou", "visible"):
            if (value := getattr(self, key)) is not None:
                extra[key] = round(value, 6)
        meta = {**extra, **(meta or {})}
        return record_attempt(self.state, self.trajectory, success=self.success, id=id, sources=self.sources, meta=meta)


class AttemptRecorder:
    """Keeps the latest segment of the current phase; see the module docstring."""

    def __init__(self) -> None:
        self._clear()

    def _clear(self) -> None:
        self._state: ManipulationState | None = None
        self._rows: list[list[float]] = []
        self._sources: list[Source] = []
        self._start = 0.0
        self._open = False

    @property
    def active(self) -> bool:
        """Whether a segment takes camera rows now."""
        return self._open

    def begin(self, state: ManipulationState, time: float, source: Source) -> None:
        """Start a segment at simulated ``time`` from ``state`` (its camera is row 0)."""
        _check_source(source)
        self._state = state
        self._rows = [[0.0, *state.camera.tolist()]]
        self._sources = [source]
        self._start = time
        self._open = True

    def add(self, time: float, position: ArrayLike, source: Source) -> None:
        """Append the camera ``position`` (shape ``(3,)``) reached at simulated ``time``."""
        _check_source(source)
        if not self._open:
            raise CommandError("attempt: no view request is open; begin a segment first")
        t = time - self._start
        xyz = [float(x) for x in np.asarray(position, dtype=np.float64)]
        if t - self._rows[-1][0] <= SAME_TIME_S:
            if len(self._rows) > 1:  # no time passed: the new position replaces the last one
                self._rows[-1][1:], self._sources[-1] = xyz, source
                return
            t = INSTANT_S  # an instant jump right at the request
        self._rows.append([t, *xyz])
        self._sources.append(source)

    def close(self) -> None:
        """The gripper moved: the segment takes no more rows (it is kept for the final action)."""
        self._open = False

    def finish(
        self,
        fallback: ManipulationState,
        time: float,
        source: Source,
        *,
        action: Literal["pick", "place"],
        success: bool,
        sim_task: str,
        iou: float | None = None,
        grasp: GraspOutcome | None = None,
        decided_time: float | None = None,
        visible: float | None = None,
    ) -> FinishedAttempt:
        """The attempt of a final action at simulated ``time``; without a segment, the one-row
        attempt of ``fallback``. A pick decided later is finished with ``grasp=None`` and decided by
        :func:`dataclasses.replace` (``success``, ``grasp``, ``decided_time``)."""
        if self._state is None:
            self.begin(fallback, time, source)
        state = self._state if self._state is not None else fallback
        done = FinishedAttempt(
            state=state,
            trajectory=np.array(self._rows, dtype=np.float64),
            sources=tuple(self._sources),
            action=action,
            success=success,
            sim_task=sim_task,
            request_time=self._start,
            iou=iou,
            action_time=time,
            decided_time=decided_time,
            grasp=grasp,
            visible=visible,
        )
        self._clear()
        return done


def _check_source(source: str) -> None:
    if source not in SOURCES:
        raise CommandError(f"camera source: unknown {source!r}; choose one of: {', '.join(SOURCES)}")


@dataclass(frozen=True)
class GraspEvent:
    """A decision of the pick rule, at simulated ``time`` s: ``kind`` ``"held"`` or ``"dropped"``.

    ``attempt``: the pick's attempt, decided now (``"held"``, or ``"dropped"`` before the hold);
    ``None`` for a drop after the hold (the pick's attempt was decided before; the trial is over,
    a failure, and nothing more is recorded: no placement was tried)."""

    kind: Literal["held", "dropped"]
    time: float
    attempt: FinishedAttempt | None

    @property
    def after_hold(self) -> bool:
        """Whether this is a drop after a held pick (rather than a pick that failed)."""
        return self.attempt is None


class PickInHand:
    """A pick whose fingers closed on the cube: its :class:`GraspWatch` and its ``attempt``
    (finished at the close, its outcome still open), decided through :meth:`update` or
    :meth:`release`. Once held it keeps watching for a drop until the place."""

    def __init__(self, attempt: FinishedAttempt, watch: GraspWatch) -> None:
        self.attempt = attempt
        self.watch = watch

    def update(self, time: float, *, in_gripper: bool, cube_z: float) -> GraspEvent | None:
        """Check the grasp (see :meth:`GraspWatch.update`); the event decided now, if any."""
        was_held = self.watch.held
        kind = self.watch.update(time, in_gripper=in_gripper, cube_z=cube_z)
        if kind is None:
            return None
        if kind == "dropped" and was_held:
            return GraspEvent("dropped", float(time), None)
        return GraspEvent(kind, float(time), self._decide(kind, time))

    def release(self, time: float) -> FinishedAttempt:
        """The fingers opened before the cube was held: the pick's attempt, failed (``"released"``)."""
        if self.watch.held:
            raise ConfigError("grasp: the pick was held already; opening the fingers is the placement")
        return self._decide("released", time)

    def _decide(self, grasp: GraspOutcome, time: float) -> FinishedAttempt:
        return replace(self.attempt, success=grasp == "held", grasp=grasp, decided_time=float(time))
