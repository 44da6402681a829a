"""A station session that runs one participant's study trials (the study mode, ``telecam serve --study``).

A :class:`StudySession` is a :class:`~telecam.station.session.Session` whose trial is set by the
study, not by the page: :meth:`StudySession.assign` hands it a :class:`TrialSetup` (from any
thread; applied at the session thread's next step) with the step's camera mode, task, initial
view and cube layout, and every (re)start of that step lays the trial out again from the same
setup (an interrupted trial restarts). In a study

- the camera mode and the task cannot be switched from the page, and a trial cannot be
  restarted (a tutorial's practice trial can: ``Enter``);
- the camera is the study's: Study 1's black screen while ``auto`` and ``random`` fly
  (:func:`telecam.study.design.masks_flights`, as the simulated study), no alternative views;
- the final action that ends a trial (a failed pick, or the placement) hands the trial's row of
  measures (:func:`telecam.study.measures.trial_row`: success, IoU, task / camera /
  manipulation / pick / place time, ``t_auto``, ``t_manual``, ``r_auto``, MPaI from the camera
  mode's log) to ``on_trial``, once. Attempts are recorded as in any session, their ``meta``
  naming the ``study``, the ``participant``, the ``study_step`` and its ``study_kind``
  (``tutorial`` or ``trial``).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from telecam.camera.settings import MODES, ModeConfig
from telecam.data.record import ControlSequence
from telecam.errors import ConfigError, TelecamError, UnknownChoiceError
from telecam.geometry.spherical import Viewpoint
from telecam.lifecycle.serving import ServingModel
from telecam.sim import Workplace
from telecam.station.config import StationConfig
from telecam.station.protocol import Message, Reset
from telecam.station.session import Post, Session
from telecam.study.design import TrialSpec, masks_flights
from telecam.study.measures import trial_row
from telecam.study.runner import lay_out

__all__ = ["SETUP_KINDS", "StudySession", "TrialSetup"]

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
        if isinstance(self.step, bool) or not isinstance(self.step, int) or self.step < 0:
            raise ConfigError(f"study trial setup: step must be an integer >= 0, got {self.step!r}")
        if not isinstance(self.spec, TrialSpec):
            raise ConfigError(f"study trial setup: spec must be a TrialSpec, got {type(self.spec).__name__}")


OnTrial = Callable[[TrialSetup, dict[str, Any]], None]
"""Called (in the session's thread) with a finished trial's setup and its row of measures."""


class StudySession(Session):
    """One participant's session: see the module docstring. ``study``: the design (named in the
    records' ``meta``); ``setup``: the step it starts with; the other arguments are
    :class:`~telecam.station.session.Session`'s."""

    def __init__(
        self,
        sid: str,
        config: StationConfig,
        serving: ServingModel,
        *,
        study: str | None = None,
        setup: TrialSetup,
        on_trial: OnTrial,
        record: Callable[[ControlSequence], None],
        post: Post,
        run_id: str = "local",
        seed: int = 0,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        super().__init__(sid, config, serving, record=record, post=post, run_id=run_id, seed=seed, clock=clock)
        self.setup = setup
        self.study = study
        self.task, self.mode = setup.spec.task, setup.mode
        self._on_trial = on_trial
        self._setup_lock = threading.Lock()
        self._pending: TrialSetup | None = None
        self._finals: dict[str, tuple[float, tuple[float, float]]] = {}

    # -- any thread ---------------------------------------------------------------------------------
    def assign(self, setup: TrialSetup) -> None:
        """Run ``setup`` from the next step on: its trial starts afresh (also when it is the same step)."""
        with self._setup_lock:
            self._pending = setup

    @property
    def assigned(self) -> TrialSetup:
        """The setup the session runs, or runs from its next step on (after :meth:`assign`)."""
        with self._setup_lock:
            return self._pending if self._pending is not None else self.setup

    @property
    def alternatives(self) -> int:
        """How many alternative views a request offers: those of the study's camera settings (none)."""
        return self._camera_settings().alternatives

    # -- the session's thread --------------------------------------------------------------------------
    def open(self) -> None:
        with self._setup_lock:
            pending, self._pending = self._pending, None
        if pending is not None:
            self.setup, self.task, self.mode = pending, pending.spec.task, pending.mode
        super().open()

    def step(self, elapsed: float) -> None:
        with self._setup_lock:
            pending, self._pending = self._pending, None
        if pending is not None:
            self.setup = pending
            self._reset(pending.spec.task, pending.mode)  # a new workplace or camera only where they change
        super().step(elapsed)

    def measures(self) -> dict[str, Any]:
        """The current trial's row of measures (final once the trial is over), with a ``meta`` that
        names the attempts' records (their ``meta.session`` and ``meta.trial``)."""
        summary = self.link.controller.log.summary()
        row = trial_row(self.workplace, self.setup.spec, self.mode, self._finals, summary, {}, timed_out=False)
        return {**row, "meta": {"session": self.id[:8], "trial": self.trial}}

    # -- the hooks of Session -----------------------------------------------------------------------------
    def _handle(self, message: Message) -> None:
        if isinstance(message, Reset):
            if self.setup.kind == "trial":
                raise TelecamError("new trial: a study trial ends with its final action; it cannot be restarted")
            if message.task not in (None, self.task) or message.mode not in (None, self.mode):
                raise TelecamError(f"new trial: no switching in a study; this part is {self.mode!r} on {self.task!r}")
            message = Reset(message.seq)
        super()._handle(message)

    def _camera_settings(self) -> ModeConfig:
        return ModeConfig(mask_during_move=masks_flights(self.mode, self.setup.mask))

    def _record_meta(self) -> dict[str, Any]:
        s = self.setup
        study = {"study": self.study} if self.study is not None else {}
        return {**study, "participant": s.participant, "study_step": s.step, "study_kind": s.kind}

    def _lay_out(self, wp: Workplace) -> None:
        lay_out(wp, self.setup.spec)

    def _start_trial(self) -> None:
        self._finals = {}
        super()._start_trial()

    def _final_action(self) -> None:
        wp = self.workplace
        view = Viewpoint.from_offset(wp.camera_position - wp.target().position).degrees
        attempts = len(wp.attempts)
        super()._final_action()  # refuses once the trial is done, so it ends (and is reported) once
        if len(wp.attempts) > attempts:
            self._finals[wp.attempts[-1].action] = (wp.time, view)
        if wp.done and self.setup.kind == "trial":
            self._on_trial(self.setup, self.measures())
