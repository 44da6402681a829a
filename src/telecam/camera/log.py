"""Who moved the camera, tick by tick: the paper's r_Auto and MPaI (Table 4), and records.

Every controller appends each tick to its :class:`CameraLog`. From the log:

- ``r_Auto = t_Auto / (t_Auto + t_Manu)``: the share of camera time driven automatically
  (paper Sec. 4.4); ``1 - r_Auto`` is Table 4's manual share per trial.
- a *camera movement* is the camera activity between two consecutive gripper movements (a run
  of ticks with the gripper stationary that contains camera time); MPaI (Manual Percentage
  after Interrupt) is the mean over movements of each movement's manual share.
- :func:`attempt_record` turns the ticks from a view request to the final action into a
  telecam-sequence record, through :func:`telecam.data.state.record_attempt`.

A tick's camera time is its ``dt`` when a source drove the camera, whether or not the camera
could move (an operator pushing against the region's edge is still controlling it). Ticks must
start at increasing times; a tick may start slightly before the previous one's ``time + dt``
(a simulator whose clock advances in physics steps), and then the two overlap a little.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.camera.context import CameraContext, CameraTick, Source
from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState, record_attempt
from telecam.errors import CommandError
from telecam.geometry.spherical import Viewpoint

__all__ = ["CameraLog", "CameraMovement", "CameraSummary", "LogEntry", "attempt_record"]

TIME_EPS_S = 1e-6
"""Times closer than this (seconds) are the same instant."""


@dataclass(frozen=True, eq=False)
class LogEntry:
    """One tick: it started at ``time`` and lasted ``dt`` seconds; ``view`` and ``position`` ``(3,)``
    are the camera's at its end."""

    time: float
    dt: float
    source: Source | None
    gripper_stationary: bool
    view: Viewpoint
    position: NDArray[np.float64]
    masked: bool = False
    event: str | None = None

    @property
    def end(self) -> float:
        return self.time + self.dt


@dataclass(frozen=True)
class CameraMovement:
    """The camera activity between two gripper movements: seconds driven auto and manually."""

    start: float
    end: float
    t_auto: float
    t_manual: float

    @property
    def total(self) -> float:
        return self.t_auto + self.t_manual

    @property
    def manual_share(self) -> float:
        """Manual share of this movement's camera time, in ``[0, 1]``."""
        return self.t_manual / self.total


@dataclass(frozen=True)
class CameraSummary:
    """Table 4 of the paper for one log: times in seconds; ratios ``None`` without camera time."""

    t_auto: float
    t_manual: float
    r_auto: float | None
    movements: tuple[CameraMovement, ...]
    mpai: float | None

    @property
    def total(self) -> float:
        return self.t_auto + self.t_manual


class CameraLog:
    """The ticks of one controller, in order. ``mode`` names the controller (for records)."""

    def __init__(self, mode: str | None = None) -> None:
        self.mode = mode
        self._entries: list[LogEntry] = []

    def __len__(self) -> int:
        return len(self._entries)

    def __iter__(self) -> Iterator[LogEntry]:
        return iter(self._entries)

    def __getitem__(self, i: int) -> LogEntry:
        return self._entries[i]

    def clear(self) -> None:
        self._entries.clear()

    def append(self, ctx: CameraContext, dt: float, tick: CameraTick) -> LogEntry:
        """Record the tick that started at ``ctx.time``, lasted ``dt`` s and answered ``tick``."""
        if self._entries and ctx.time <= self._entries[-1].time + TIME_EPS_S:
            last = self._entries[-1].time
            raise CommandError(f"camera log: tick at t={ctx.time:g} s does not start after the last one (t={last:g} s)")
        entry = LogEntry(
            ctx.time, float(dt), tick.source, ctx.gripper_stationary, tick.view, tick.position, tick.masked, tick.event
        )
        self._entries.append(entry)
        return entry

    # -- Table 4 -------------------------------------------------------------------------------
    def time_by(self, source: Source) -> float:
        """Seconds of camera time driven by ``source``."""
        return float(sum(e.dt for e in self._entries if e.source == source))

    def r_auto(self) -> float | None:
        """``t_Auto / (t_Auto + t_Manu)``, or ``None`` when nobody drove the camera.

        >>> from telecam.camera.context import CameraContext, CameraTick
        >>> log, v, o = CameraLog(), Viewpoint(1.0, 0.0), np.zeros(3)
        >>> for i, s in enumerate(["auto", "auto", "auto", "manual", None]):
        ...     _ = log.append(CameraContext(0.1 * i, v, o, o), 0.1, CameraTick(v, v.position(o), o, s))
        >>> round(log.r_auto(), 6)
        0.75
        """
        auto, manual = self.time_by("auto"), self.time_by("manual")
        return auto / (auto + manual) if auto + manual > 0 else None

    def movements(self) -> list[CameraMovement]:
        """The camera movements: camera activity between consecutive gripper movements."""
        out: list[CameraMovement] = []
        run: list[LogEntry] = []
        for e in [*self._entries, None]:
            if e is not None and e.gripper_stationary:
                run.append(e)
                continue
            active = [r for r in run if r.source is not None]
            if active:
                auto = sum(r.dt for r in active if r.source == "auto")
                manual = sum(r.dt for r in active if r.source == "manual")
                out.append(CameraMovement(active[0].time, active[-1].end, float(auto), float(manual)))
            run = []
        return out

    def mpai(self) -> float | None:
        """Manual Percentage after Interrupt as a fraction: mean manual share per movement."""
        moves = self.movements()
        return float(np.mean([m.manual_share for m in moves])) if moves else None

    def summary(self) -> CameraSummary:
        moves = tuple(self.movements())
        mpai = float(np.mean([m.manual_share for m in moves])) if moves else None
        return CameraSummary(self.time_by("auto"), self.time_by("manual"), self.r_auto(), moves, mpai)

    # -- trajectories --------------------------------------------------------------------------
    def trajectory(self, start: float, end: float | None = None) -> tuple[NDArray[np.float64], list[Source]]:
        """Rows ``[t - start, x, y, z]`` ``(K, 4)`` and sources of the ticks that moved the camera
        between ``start`` and ``end`` (seconds; ``None``: to the last tick)."""
        until = np.inf if end is None else end + TIME_EPS_S
        rows: list[list[float]] = []
        sources: list[Source] = []
        for e in self._entries:
            if e.source is None or e.time < start - TIME_EPS_S or e.end > until:
                continue
            row = [e.end - start, *map(float, e.position)]
            if rows and row[0] <= rows[-1][0] + TIME_EPS_S:  # overlapping ticks: the later one wins
                rows[-1], sources[-1] = [rows[-1][0], *row[1:]], e.source
                continue
            rows.append(row)
            sources.append(e.source)
        return np.asarray(rows, dtype=np.float64).reshape(-1, 4), sources


def attempt_record(
    log: CameraLog,
    state: ManipulationState,
    *,
    start: float,
    success: bool,
    id: str,
    end: float | None = None,
    meta: Mapping[str, Any] | None = None,
) -> ControlSequence:
    """The attempt from the view request at ``start`` to the final action at ``end`` as a record.

    ``state`` is the manipulation state at the request; row 0 of the trajectory is its camera
    position at ``t = 0``, then one row per tick that moved the camera (its end time and
    position, its source), and a last row at ``end`` if the camera then stood still. Row 0 takes
    the source of the first move (or, with no move, ``"manual"`` for the manual mode and
    ``"auto"`` otherwise). ``meta`` gains ``camera_mode`` when the log knows its mode.
    """
    rows, sources = log.trajectory(start, end)
    keep = rows[:, 0] > TIME_EPS_S
    rows, sources = rows[keep], [s for s, k in zip(sources, keep, strict=True) if k]
    first: Source = sources[0] if sources else ("manual" if log.mode == "manual" else "auto")
    trajectory = np.vstack([np.concatenate([[0.0], state.camera]), rows])
    labels: list[Source] = [first, *sources]
    if end is not None and end - start > trajectory[-1, 0] + TIME_EPS_S:
        trajectory = np.vstack([trajectory, np.concatenate([[end - start], trajectory[-1, 1:]])])
        labels.append(labels[-1])
    extra = {"camera_mode": log.mode} if log.mode else {}
    return record_attempt(state, trajectory, success=success, id=id, sources=labels, meta={**extra, **dict(meta or {})})
