"""The rules of one participant's study step in a station session (the study mode, ``telecam serve --study``).

A :class:`StudyTrial` is the :class:`~telecam.station.rules.TrialRules` of a
:class:`~telecam.station.session.Session` whose trial is set by the study, not by the page: it
holds a :class:`TrialSetup` with the step's camera mode, task, initial view and cube layout
(:meth:`Session.assign <telecam.station.session.Session.assign>` hands a session the next step's,
from any thread), and every (re)start of that step lays the trial out again from the same setup
(an interrupted trial restarts). In a study

- the camera mode and the task cannot be switched from the page, and a trial cannot be
  restarted (a tutorial's practice trial can: ``Enter``);
- the camera is the study's: Study 1's black screen while ``auto`` and ``random`` fly
  (:func:`telecam.study.design.masks_flights`, as the simulated study), no alternative views;
- the final action that ends a trial (a failed pick, or the placement), or a drop of the held
  cube (:meth:`StudyTrial.dropped`), hands the trial's row of
  measures (:func:`telecam.study.measures.trial_row`: success, IoU, task / camera /
  manipulation / pick / place time, ``t_auto``, ``t_manual``, ``r_auto``, MPaI from the camera
  mode's log) to ``on_trial``, once. Attempts are recorded as in any session, their ``meta``
  naming the ``study``, the ``participant``, the ``study_step`` and its ``study_kind``
  (``tutorial`` or ``trial``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telecam.camera.settings import MODES, ModeConfig
from telecam.checks import check_int
from telecam.errors import ConfigError, TelecamError, UnknownChoiceError
from telecam.sim import FinishedAttempt, Workplace
from telecam.station.rules import SessionState
from telecam.station.session import Session
from telecam.study.design import TrialSpec, lay_out, masks_flights
from telecam.study.measures import trial_row

__all__ = ["SETUP_KINDS", "OnTrial", "StudyTrial", "TrialSetup", "study_trial"]

SETUP_KINDS = ("tutorial", "trial")
"""The study steps that run the simulation: a tutorial's practice, and a measured trial."""


@dataclass(frozen=True)
class TrialSetup:
    """What one study step runs: ``participant``, the plan's ``step`` index, its ``kind`` (one of
    :data:`SETUP_KINDS`), the camera ``mode`` (the condition), the trial's ``spec`` (task, its
    ``repeat`` in the condition, initial view, cube layout: validated by
    :class:`~telecam.study.design.TrialSpec`) and ``mask`` (Study 1's black screen)."""

    participant: str
    step: int
    kind: str
    mode: str
    spec: TrialSpec
    mask: bool = False

    def __post_init__(self) -> None:
        if self.kind not in SETUP_KINDS:
            raise UnknownChoiceError("study step kind", self.kind, SETUP_KINDS)
        if self.mode not in MODES:
            raise UnknownChoiceError("camera mode", self.mode, MODES)
        check_int("study trial setup: step", self.step, 0)
        if not isinstance(self.spec, TrialSpec):
            raise ConfigError(f"study trial setup: spec must be a TrialSpec, got {type(self.spec).__name__}")


OnTrial = Callable[[TrialSetup, dict[str, Any]], None]
"""Called (in the session's thread) with a finished trial's setup and its row of measures."""


@dataclass
class StudyTrial:
    """The rules of ``setup`` in ``study`` (the design, named in the records' ``meta``; ``None``:
    not named); ``on_trial`` hears the measures of a finished trial (see the module docstring)."""

    setup: TrialSetup
    on_trial: OnTrial
    study: str | None = None
    finals: dict[str, tuple[float, tuple[float, float]]] = field(default_factory=dict)
    """The current trial's final actions so far: ``action -> (time s, view (theta, phi) degrees before it)``."""

    @property
    def task(self) -> str:
        return self.setup.spec.task

    @property
    def mode(self) -> str:
        return self.setup.mode

    def page_reset(self, session: SessionState, task: str | None, mode: str | None) -> tuple[str | None, str | None]:
        if self.setup.kind == "trial":
            raise TelecamError("new trial: a study trial ends with its final action; it cannot be restarted")
        if task not in (None, session.task) or mode not in (None, session.mode):
            raise TelecamError(f"new trial: no switching in a study; this part is {session.mode!r} on {session.task!r}")
        return None, None

    def camera_settings(self, mode: str) -> ModeConfig:
        return ModeConfig(mask_during_move=masks_flights(mode, self.setup.mask))

    def record_meta(self) -> dict[str, Any]:
        s = self.setup
        study = {"study": self.study} if self.study is not None else {}
        return {**study, "participant": s.participant, "study_step": s.step, "study_kind": s.kind}

    def lay_out(self, wp: Workplace, rng: np.random.Generator) -> None:
        lay_out(wp, self.setup.spec)

    def started(self, session: SessionState) -> None:
        self.finals = {}

    def finished(self, session: SessionState, attempt: FinishedAttempt, view: tuple[float, float]) -> None:
        wp = session.workplace
        self.finals[attempt.action] = (wp.time, view)
        if wp.done and self.setup.kind == "trial":  # a final action is refused once the trial is done: once
            self.on_trial(self.setup, self.measures(session))

    def dropped(self, session: SessionState) -> None:
        if self.setup.kind == "trial":
            self.on_trial(self.setup, self.measures(session))

    def measures(self, session: SessionState) -> dict[str, Any]:
        """``session``'s current trial's row of measures (final once the trial is over), with a
        ``meta`` that names the attempts' records (their ``meta.session`` and ``meta.trial``)."""
        summary = session.camera_summary()
        row = trial_row(session.workplace, self.setup.spec, session.mode, self.finals, summary, {}, timed_out=False)
        return {**row, "meta": {"session": session.id[:8], "trial": session.trial}}


def study_trial(session: Session) -> StudyTrial:
    """The rules ``session`` runs or runs next: a :class:`StudyTrial` (a study desk's session)."""
    rules = session.assigned
    if not isinstance(rules, StudyTrial):
        raise TelecamError(f"session {session.id[:8]}: not a study session")
    return rules
