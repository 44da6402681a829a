"""The study mode of the station (``telecam serve --study study1|study2``): one participant's plan, step by step.

The :class:`StudyDesk` is the source of truth of where each participant is: their
:class:`~telecam.lab.plan.StudyPlan` and progress live in the station's database
(:class:`~telecam.lab.store.StudyStore`, the file of the demonstrations), and the page only
renders :meth:`StudyDesk.state`. The page finishes the steps it can (an intro, a tutorial, a
break, a questionnaire, the demographics, the ranking: :meth:`StudyDesk.submit`, the answers
validated and stored before the step completes); a trial finishes in the simulation: its
participant's session, run by the step's :class:`~telecam.lab.web.trial.StudyTrial` rules,
reports the measures at the final action that ends it, and the desk stores them and completes
the step.

Each participant has one session, kept while the page comes and goes; every (re)connection to a
tutorial or trial step (:meth:`StudyDesk.open_step`) starts that step's trial afresh, so a
trial interrupted by a reload or a closed browser restarts, and everything finished before it
is kept. Attempts are recorded as demonstrations as in any session.

A write the database refuses (a full disk: :mod:`telecam.lab.web.pending`) is kept and retried;
the page hears "not saved yet" at once (HTTP 503 with ``kept`` for a submit, an ``error``
message in the video for a trial), the step completes when the write is stored (a trial's page
then gets its ``study`` message), and what is still refused at shutdown goes to a fallback file.
"""

from __future__ import annotations

import logging
import sqlite3
import threading
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np

from telecam.data.record import ControlSequence
from telecam.errors import DataError, TelecamError
from telecam.geometry.spherical import Viewpoint
from telecam.lab.plan import Step, StudyPlan, make_plan
from telecam.lab.store import StudyStore
from telecam.lab.web.config import StudyConfig, check_station
from telecam.lab.web.messages import ShownMeasures, StudyHello, StudyState, TrialDone
from telecam.lab.web.pages import state_message
from telecam.lab.web.pending import Retrier, StudyWrite, store_write, study_unsaved
from telecam.lab.web.requests import Submit
from telecam.lab.web.trial import SETUP_KINDS, StudyTrial, TrialSetup, study_trial
from telecam.station.config import StationConfig
from telecam.station.outbound import Error
from telecam.station.service import Station
from telecam.station.session import Session
from telecam.station.sessions import SessionHandle, SessionRegistry, new_handle
from telecam.station.streaming import Outbox
from telecam.study.design import TrialSpec, make_design

__all__ = ["NotSavedYet", "StepConflict", "StudyDesk", "check_study", "plan_for"]

log = logging.getLogger("telecam.lab.web")

Record = Callable[[ControlSequence, Outbox | None], None]


class StepConflict(TelecamError):
    """The page acted on a step that is not the participant's current one (``state``: where they are)."""

    def __init__(self, message: str, state: StudyState) -> None:
        super().__init__(message)
        self.state = state


class NotSavedYet(TelecamError):
    """The database refused a write (a full disk); ``kept``: it is kept and retried (the step
    completes once it is stored); ``state``: where the participant is now (None: not begun)."""

    def __init__(self, message: str, state: StudyState | None, kept: bool) -> None:
        super().__init__(message)
        self.state, self.kept = state, kept


def plan_for(study: StudyConfig, participant: str) -> StudyPlan:
    """A new plan for ``participant`` in ``study`` (its ``trials`` and ``conditions`` shorten it);
    a ConfigError for a bad ID.

    >>> plan_for(StudyConfig("study1", trials=1), "P02").order
    ('dynamic', 'auto', 'random', 'manual')
    """
    return make_plan(study.design, participant, seed=study.seed, trials=study.trials, conditions=study.conditions)


def check_study(study: StudyConfig, station: StationConfig | None = None) -> StudyPlan:
    """Refuse, before anything is served, a ``station`` that cannot serve a study
    (:func:`~telecam.lab.web.config.check_station`), a bad ``study.participant`` or a shortened
    plan that cannot be (``trials`` beyond the design's): the plan of the participant, or of
    ``P1`` (the shape of a plan does not depend on the ID).

    >>> check_study(StudyConfig("study2", trials=9))
    Traceback (most recent call last):
    ...
    telecam.errors.ConfigError: make_plan: trials must be an integer 1..4, got 9
    """
    if station is not None:
        check_station(station)
    return plan_for(study, study.participant if study.participant is not None else "P1")


class StudyDesk:
    """The study ``study`` on ``station``'s database; the station's serving model (fixed during a
    study) and its ``record`` (commits a demonstration) serve the participants' sessions. A bad
    ``study.participant``, a shortened plan that cannot be or a station that trains online is a
    ConfigError here, at start (:func:`check_study`)."""

    def __init__(self, study: StudyConfig, station: Station) -> None:
        config = station.config
        self.study = study
        self.config = config
        self.design = make_design(check_study(study, config).design, seed=study.seed)
        self.serving = station.serving
        self.run_id = station.run_id
        self._record: Record = station.record
        self._videos = station.videos
        self.store = StudyStore(config.db)
        self.registry = SessionRegistry(max_sessions=config.max_sessions, ttl_s=config.session_ttl_s)  # open_step's
        self._lock = threading.RLock()
        self._sids: dict[str, str] = {}
        self._sessions_made = 0
        self.unsaved = study_unsaved(config.db)
        self._retrier = Retrier(self.retry_unsaved)

    def close(self) -> None:
        self.registry.close_all()
        self._retrier.stop()
        self.retry_unsaved()  # a last try; what the database still refuses goes to a file beside it
        self.unsaved.spill()
        self.store.close()

    # -- plans and states -----------------------------------------------------------------------------
    def begin(self, participant: str) -> StudyState:
        """Start ``participant``'s plan (:func:`plan_for`), or resume the stored one; their state."""
        plan = plan_for(self.study, participant)
        with self._lock:
            try:
                self.store.begin(plan)
            except sqlite3.Error as e:
                raise NotSavedYet(f"cannot begin {participant}: the database refused it ({e}); try again",
                                  None, kept=False) from None  # fmt: skip
            return self.state(participant)

    def state(self, participant: str) -> StudyState:
        """Where ``participant`` is (see :func:`~telecam.lab.web.pages.state_message`)."""
        with self._lock:
            plan, index = self.store.plan(participant), self.store.progress(participant)
        return state_message(plan, index, mask=self.design.mask)

    def participants(self) -> list[dict[str, Any]]:
        """Every participant of this study in the database, in the order they began, for the
        experimenter: ``participant``, ``order``, ``progress`` (the next step's index), ``steps``,
        ``finished``, ``next_kind``, ``started_at`` (Unix seconds)."""
        with self._lock:
            table = self.store.progress_table()
        rows = table[table["design"] == self.study.design].drop(columns=["design", "number"])
        records = rows.to_dict("records")
        return [{k: v.item() if isinstance(v, np.generic) else v for k, v in r.items()} for r in records]

    def _current(self, participant: str, step: int) -> tuple[StudyPlan, Step]:
        plan, index = self.store.plan(participant), self.store.progress(participant)
        if step != index:
            current = plan.step(min(index, plan.done_index))
            raise StepConflict(f"step {step} is not {participant}'s current step {index} ({current.kind})",
                               self.state(participant))  # fmt: skip
        return plan, plan.step(step)

    # -- the page's steps ---------------------------------------------------------------------------------
    def submit(self, request: Submit) -> StudyState:
        """Finish the current step from the page (answers validated and stored first); the new state.
        A trial cannot be finished from the page, nor the final ``done`` step."""
        p = request.participant
        with self._lock:
            plan, step = self._current(p, request.step)
            where = f"participant {p} step {step.index}"
            given = "answers" if request.answers is not None else "a ranking" if request.ranking is not None else ""
            if step.kind in ("trial", "done"):
                what = "ends with its final action in the video" if step.kind == "trial" else "is the end of the study"
                raise DataError(f"a {step.kind} step {what}; it is not submitted", where=where)
            if step.kind in ("questionnaire", "demographics"):
                if request.answers is None:
                    raise DataError(f"a {step.kind} step needs answers", where=where)
                data = {"questionnaire": step.questionnaire or "demographics", "answers": dict(request.answers)}
            elif step.kind == "ranking":
                if request.ranking is None:
                    raise DataError("the ranking step needs a ranking (the conditions, best first)", where=where)
                data = {"questionnaire": "ranking", "answers": {"ranking": list(request.ranking)}}
            elif given:
                raise DataError(f"a {step.kind} step takes no {given}", where=where)
            else:
                data = {}
            state = self._write(StudyWrite("answers" if data else "complete", p, step.index, data), None)
            log.info("study %s: %s finished step %d (%s)", plan.design, p, step.index, step.kind)
            return state

    # -- writes -----------------------------------------------------------------------------------------
    def _store(self, w: StudyWrite) -> StudyState:
        """Store ``w`` and complete its step (both only for the current step); the new state."""
        with self._lock:
            self._current(w.participant, w.step)
            store_write(self.store, w)
            return self.state(w.participant)

    def _write(self, w: StudyWrite, post: Any) -> StudyState:
        """Store ``w`` now; if the database refuses it, keep it (replacing an older write of the same
        step), tell ``post`` (a trial's page) and raise :class:`NotSavedYet`."""
        with self._lock:
            self.unsaved.discard(lambda old: (old.participant, old.step) == (w.participant, w.step))
            try:
                return self._store(w)
            except sqlite3.Error as e:
                self.unsaved.keep(w, post, e)
                self._retrier.start()
                raise NotSavedYet(f"{w.describe()} not saved yet ({e}); kept, retried every second",
                                  self.state(w.participant), kept=True) from None  # fmt: skip

    def retry_unsaved(self) -> int:
        """Store the kept writes, oldest first, while the database takes them; how many were stored."""
        with self._lock:
            return self.unsaved.retry(self._store, self._saved_late)

    def _saved_late(self, w: StudyWrite, state: StudyState, post: Any) -> None:
        if w.kind == "trial" and post is not None:  # the trial's page is told, as at once
            post(self._trial_message(w, state))

    def _trial_message(self, w: StudyWrite, state: StudyState) -> dict[str, Any]:
        shown = ShownMeasures(**{k: w.data.get(k) for k in ShownMeasures.model_fields})
        return TrialDone.of(w.step, shown, state).dump()

    # -- trials ---------------------------------------------------------------------------------------------
    def setup(self, plan: StudyPlan, step: Step) -> TrialSetup:
        """What the session runs for tutorial or trial ``step`` of ``plan``."""
        view = None if step.initial_view is None else Viewpoint.from_degrees(*step.initial_view)
        spec = TrialSpec(str(step.task), step.repeat or 1, view, step.layout_seed)
        return TrialSetup(plan.participant, step.index, step.kind, str(step.condition), spec, self.design.mask)

    def open_step(self, participant: str, step: int) -> tuple[SessionHandle, bool]:
        """The session of ``participant``, set to run their current tutorial or trial ``step`` from its
        start, and whether it was already open; :class:`StepConflict` when ``step`` is not current."""
        with self._lock:
            plan, s = self._current(participant, step)
            if s.kind not in SETUP_KINDS:
                raise StepConflict(f"step {step} is a {s.kind} step; it has no video", self.state(participant))
            setup = self.setup(plan, s)
            handle, resumed = self.registry.open(self._sids.get(participant), partial(self._new_handle, setup))
            self._sids[participant] = handle.id
        if resumed:
            session = handle.session
            session.assign(StudyTrial(setup, study_trial(session).on_trial, self.study.design))
        return handle, resumed

    def hello(self, handle: SessionHandle) -> dict[str, Any]:
        """What the study adds to (and changes in) the session's ``hello``: the step it runs, and
        whether ``Enter`` starts a new trial (a tutorial's practice only)."""
        session = handle.session
        s = study_trial(session).setup
        task = s.spec.task
        study = StudyHello(participant=s.participant, step=s.step, kind=s.kind, mode=s.mode, task=task)
        restarts = s.kind == "tutorial"  # a trial ends with its final action: Enter is refused
        return {"study": study.dump(), "task": task, "mode": s.mode, "alternatives": session.alternatives,
                "new_trial": restarts}  # fmt: skip

    def _new_handle(self, setup: TrialSetup, sid: str) -> SessionHandle:
        """A new session (id ``sid``) that starts with ``setup``; seeded by the participant's number."""
        self._sessions_made += 1
        number = self.store.plan(setup.participant).number

        def build(outbox: Outbox, seed: int) -> Session:
            rules = StudyTrial(setup, lambda s, row: self._trial_done(s, row, outbox), self.study.design)
            video = None if self._videos is None else self._videos.recorder()
            return Session(sid, self.config, self.serving, rules=rules, seed=seed, run_id=self.run_id,
                           post=outbox.post, record=lambda r: self._record(r, outbox), video=video)  # fmt: skip

        return new_handle(self.config, build, number, self._sessions_made)

    def _trial_done(self, setup: TrialSetup, row: dict[str, Any], outbox: Outbox) -> None:
        """Store a finished trial's measures and complete its step (in the session's thread); tell the page."""
        p = setup.participant
        measures = {**row, "meta": {**row.get("meta", {}), "run": self.run_id}}
        w = StudyWrite("trial", p, setup.step, measures)
        try:
            state = self._write(w, lambda m: outbox.post(m, None))
        except NotSavedYet:
            return  # kept: the page was told, and hears the rest when it is stored
        except TelecamError as e:
            log.error("study: trial of %s at step %d not stored: %s", p, setup.step, e)
            outbox.post(Error(message=f"trial not stored: {e}").dump(), None)
            return
        log.info("study: %s finished trial step %d (%s, %s)", p, setup.step, setup.mode, setup.spec.task)
        outbox.post(self._trial_message(w, state), None)
