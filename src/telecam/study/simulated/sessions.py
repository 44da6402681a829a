"""Sessions: all of one participant's trials, in its counterbalanced order, run in worker processes.

A *study session* is a participant's conditions in its Latin-square order, every condition
the design's trials (:meth:`StudyDesign.trial_specs`). A *demonstration session* is
``n`` manual trials on random cube layouts from random initial views, whose manual camera
flights are kept as telecam-sequence v1 records (the data the model is then trained on).

Every trial draws from ``np.random.default_rng([seed, participant, ...])``, so the results do
not depend on the number of workers or on the order in which sessions finish. Sessions run in
``workers`` spawned processes (one torch thread each); the model reaches them as a checkpoint
folder (loaded once per worker) or as a picklable :class:`~telecam.model.api.Predictor`.

A worker that dies (a SIGKILL, the kernel's out-of-memory killer, a crash) ends the run at once
with :class:`WorkerDied`, whose message names the process, how it ended and what it was running
(the participant, the condition, the trial): each worker notes its current trial in a file of a
folder the run owns, read only when a worker died. The other workers are stopped; nothing waits
for the dead one.
"""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import tempfile
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from telecam.data.record import ControlSequence
from telecam.errors import TelecamError
from telecam.geometry.spherical import Viewpoint
from telecam.model.api import Predictor
from telecam.sim.workplace import Workplace
from telecam.study.design import STUDY_MODES, StudyDesign, TrialSpec
from telecam.study.simulated.participant import SimulatedParticipant
from telecam.study.simulated.perception import PerceptionModel
from telecam.study.simulated.runner import MAX_TRIAL_S, make_camera, run_trial
from telecam.study.simulated.styles import Participant

__all__ = ["DEMO_KEY", "STUDY_RIG", "Job", "PredictorSource", "WorkerDied", "run_jobs"]

DEMO_KEY = 99
"""Seed key of the demonstration sessions (apart from the study's trials)."""
SIM_SIZE = 64
"""Offscreen buffer of the workplaces (pixels): nothing is rendered, so it is kept tiny."""

PredictorSource = str | Path | Predictor | None
"""A checkpoint folder, a picklable predictor, or no model."""

STUDY_RIG = "floating"
"""The simulated study's workplace unless told (:data:`telecam.sim.scene.RIGS`): the floating rig, on
which its figures were calibrated; ``telecam study --rig ur`` runs it on the two arms."""


@dataclass(frozen=True)
class Job:
    """One session: ``kind`` ``"study"`` or ``"demo"``, the participant and its 0-based ``index``;
    the participant perceives through ``perception``; the workplaces have the ``rig``."""

    kind: str
    participant: Participant
    index: int
    design: StudyDesign
    demo_trials: int = 0
    max_trial_s: float = MAX_TRIAL_S
    perception: PerceptionModel = field(default_factory=PerceptionModel)
    rig: str = STUDY_RIG


class WorkerDied(TelecamError):
    """A worker process of :func:`run_jobs` died; the message says which, how, and what it ran."""


@dataclass(frozen=True, eq=False)
class SessionResult:
    """A session's trial rows and (demonstrations) records."""

    rows: tuple[dict[str, Any], ...]
    records: tuple[ControlSequence, ...] = ()


class _Worker:
    """A process's workplaces (one per task, reused) and model; ``marks``: the folder where it
    notes the trial it runs (a worker of a pool)."""

    def __init__(self, source: PredictorSource, marks: Path | None = None) -> None:
        self.marks = marks
        self.workplaces: dict[tuple[str, str], Workplace] = {}
        self.predictor: Predictor | None
        if isinstance(source, str | Path):
            from telecam.model.predictor import ViewpointPredictor

            self.predictor = ViewpointPredictor.load(source)
        else:
            self.predictor = source

    def workplace(self, task: str, rig: str) -> Workplace:
        if (task, rig) not in self.workplaces:
            self.workplaces[task, rig] = Workplace(task, width=SIM_SIZE, height=SIM_SIZE, rig=rig)
        return self.workplaces[task, rig]

    def run(self, job: Job) -> SessionResult:
        return self.demo(job) if job.kind == "demo" else self.study(job)

    def _at(self, job: Job, condition: str, spec: TrialSpec) -> None:
        """Note (in ``marks``, replaced whole) the trial this process starts now."""
        if self.marks is None:
            return
        text = json.dumps({"kind": job.kind, "participant": job.participant.id, "condition": condition,
                           "task": spec.task, "repeat": spec.repeat})  # fmt: skip
        part = self.marks / f"{os.getpid()}.part"
        part.write_text(text)
        os.replace(part, self.marks / f"{os.getpid()}.json")

    def study(self, job: Job) -> SessionResult:
        d, p = job.design, job.participant
        sim = SimulatedParticipant(p, perception=job.perception, region=d.region)
        rows = []
        for position, mode in enumerate(d.order(job.index), 1):
            for spec in d.trial_specs(job.index):
                key = [d.seed, job.index, STUDY_MODES.index(mode), d.tasks.index(spec.task), spec.repeat]
                camera = make_camera(mode, self.predictor, np.random.default_rng([*key, 1]), mask=d.mask)
                meta = {"participant": p.id, "style": p.style.name, "session": "study", "order": position}
                self._at(job, mode, spec)
                run = run_trial(
                    self.workplace(spec.task, job.rig), sim, mode, camera, spec, np.random.default_rng(key),
                    max_trial_s=job.max_trial_s, meta=meta,
                )  # fmt: skip
                rows.append(run.row)
        return SessionResult(tuple(rows))

    def demo(self, job: Job) -> SessionResult:
        d, p = job.design, job.participant
        sim = SimulatedParticipant(p, perception=job.perception, region=d.region)
        draw = np.random.default_rng([d.seed, job.index, DEMO_KEY])
        rows: list[dict[str, Any]] = []
        records: list[ControlSequence] = []
        for k in range(job.demo_trials):
            theta, phi = d.region.sample(draw)
            spec = TrialSpec(
                d.tasks[k % len(d.tasks)], k + 1, Viewpoint(float(theta), float(phi)), int(draw.integers(2**31))
            )
            camera = make_camera("manual", None, np.random.default_rng(0), mask=False)
            self._at(job, "manual", spec)
            meta = {"participant": p.id, "style": p.style.name, "session": "demo", "order": 0}
            run = run_trial(
                self.workplace(spec.task, job.rig), sim, "manual", camera, spec,
                np.random.default_rng([d.seed, job.index, DEMO_KEY, k]),
                max_trial_s=job.max_trial_s, collect=True, meta=meta,
            )  # fmt: skip
            rows.append(run.row)
            records.extend(run.records)
        return SessionResult(tuple(rows), tuple(records))


_worker: _Worker | None = None


def _init(source: PredictorSource, marks: Path) -> None:
    import torch

    global _worker
    torch.set_num_threads(1)
    _worker = _Worker(source, marks)


def _run(job: Job) -> SessionResult:
    if _worker is None:  # pragma: no cover - the pool's initializer sets it
        raise RuntimeError("study worker was not initialised")
    return _worker.run(job)


def run_jobs(
    jobs: Sequence[Job],
    *,
    workers: int = 1,
    predictor: PredictorSource = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[SessionResult]:
    """Run ``jobs`` (in ``workers`` processes; 1: in this process) and return their results in
    the order of ``jobs``; ``progress(done, total)`` is called as sessions finish."""
    total = len(jobs)
    if workers <= 1 or total <= 1:
        import torch

        threads = torch.get_num_threads()
        torch.set_num_threads(1)  # as in the workers: identical results for any worker count
        try:
            worker = _Worker(predictor)
            out = []
            for i, job in enumerate(jobs):
                out.append(worker.run(job))
                if progress is not None:
                    progress(i + 1, total)
            return out
        finally:
            torch.set_num_threads(threads)
    ctx = multiprocessing.get_context("spawn")
    with tempfile.TemporaryDirectory(prefix="telecam-workers-") as marks:
        pool = ProcessPoolExecutor(
            max_workers=min(workers, total), mp_context=ctx, initializer=_init, initargs=(predictor, Path(marks))
        )
        try:
            futures = [pool.submit(_run, job) for job in jobs]
            procs = {p.pid: p for p in multiprocessing.active_children()}  # the pool's, all started by now
            results = []
            for i, f in enumerate(futures):
                try:
                    results.append(f.result())
                except BrokenProcessPool:
                    pool.shutdown(wait=True, cancel_futures=True)  # the others are stopped; their exit codes set
                    raise WorkerDied(_death_report(procs, Path(marks), futures)) from None
                if progress is not None:
                    progress(i + 1, total)
            return results
        finally:
            pool.shutdown(wait=True, cancel_futures=True)


def _how(code: int | None) -> str:
    """How a process ended, from its exit code.

    >>> _how(-9), _how(1)
    ('killed by SIGKILL', 'exit code 1')
    """
    if code is not None and code < 0:
        with_name = signal.Signals(-code).name if -code in signal.valid_signals() else f"signal {-code}"
        return f"killed by {with_name}"
    return f"exit code {code}"


def _death_report(procs: dict[int | None, Any], marks: Path, futures: list[Future[SessionResult]]) -> str:
    """Which workers died, how, and at which trial (their notes in ``marks``); how far the run got."""
    dead = []
    for pid, proc in sorted(procs.items(), key=lambda kv: kv[0] or 0):
        if proc.exitcode in (0, None, -signal.SIGTERM):  # alive, or stopped by the pool after the death
            continue
        try:
            at = json.loads((marks / f"{pid}.json").read_text())
            what = (f"{at['kind']} session of participant {at['participant']}, condition {at['condition']}, "
                    f"trial {at['task']} #{at['repeat']}")  # fmt: skip
        except (OSError, ValueError, KeyError):
            what = "no trial yet"
        dead.append(f"pid {pid} ({_how(proc.exitcode)}) while running {what}")
    finished = sum(f.done() and not f.cancelled() and f.exception() is None for f in futures)
    who = "; ".join(dead) or "a worker (its exit code unknown)"
    return f"study: a worker process died: {who}; the run stopped ({finished} of {len(futures)} sessions done)"
