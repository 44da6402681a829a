"""A session's trial rules: what a :class:`~telecam.station.session.Session` asks of the one
object that decides how its trials go.

The session owns the mechanics (inputs, alternating control, the simulation, the camera mode,
the records); the rules say

- which task and camera mode the trials run (:attr:`TrialRules.task`, :attr:`TrialRules.mode`;
  ``None``: the page chooses, starting from the station's);
- what a page's "new trial" may do (:meth:`TrialRules.page_reset`: switch, restart, or be refused);
- how a trial is laid out (:meth:`TrialRules.lay_out`), with which camera settings
  (:meth:`TrialRules.camera_settings`), and what every record's ``meta`` adds
  (:meth:`TrialRules.record_meta`);
- what follows a final action (:meth:`TrialRules.finished`), a drop that ends the trial
  (:meth:`TrialRules.dropped`) and a new trial (:meth:`TrialRules.started`).

:class:`FreePlay` is the station's own: the page switches task and mode at will, trials are laid
out as the task fixes them (or at random, ``randomize``). A study with people has its own
(:class:`telecam.lab.web.trial.StudyTrial`).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from telecam.camera.settings import ModeConfig
from telecam.station.camera_link import alternatives_settings

if TYPE_CHECKING:
    from telecam.camera.log import CameraSummary
    from telecam.sim import FinishedAttempt, Workplace
    from telecam.station.config import StationConfig

__all__ = ["FreePlay", "SessionState", "TrialRules"]


class SessionState(Protocol):
    """What the rules may read of their session (a :class:`~telecam.station.session.Session`):
    its ``id``, ``task``, camera ``mode``, ``trial`` number, :attr:`workplace` and the camera
    mode's log so far."""

    id: str
    task: str
    mode: str
    trial: int

    @property
    def workplace(self) -> Workplace: ...

    def camera_summary(self) -> CameraSummary:
        """The camera mode's log of the current trial, summed up (r_Auto, MPaI)."""
        ...


class TrialRules(Protocol):
    """See the module docstring. Called in the session's thread."""

    @property
    def task(self) -> str | None:
        """The task the trials run (``None``: the page's choice)."""
        ...

    @property
    def mode(self) -> str | None:
        """The camera mode the trials run (``None``: the page's choice)."""
        ...

    def page_reset(self, session: SessionState, task: str | None, mode: str | None) -> tuple[str | None, str | None]:
        """The page asked for a new trial (switching to ``task`` and ``mode`` where not ``None``):
        the switch to make; a :class:`~telecam.errors.TelecamError` refuses it."""
        ...

    def camera_settings(self, mode: str) -> ModeConfig:
        """The camera modes' settings (the mode takes the fields it has)."""
        ...

    def record_meta(self) -> dict[str, Any]:
        """Fields added to every record's ``meta`` (:func:`~telecam.station.reports.attempt_meta`)."""
        ...

    def lay_out(self, wp: Workplace, rng: np.random.Generator) -> None:
        """Reset ``wp`` for a new trial."""
        ...

    def started(self, session: SessionState) -> None:
        """A new trial of ``session`` started (laid out, its camera reset)."""
        ...

    def finished(self, session: SessionState, attempt: FinishedAttempt, view: tuple[float, float]) -> None:
        """A final action of ``session`` ended ``attempt`` (recorded already); ``view``: the camera's
        ``(theta, phi)`` about the target just before it, degrees. A pick that closed on the cube
        ends when the pick rule decides it (:mod:`telecam.sim.grasp`), at that step."""
        ...

    def dropped(self, session: SessionState) -> None:
        """The cube of ``session`` left the fingers after a held pick: the trial is over, a failure
        (no attempt: nothing is recorded)."""
        ...


class FreePlay:
    """The station's rules: the page picks the task and mode; the task's fixed state, or a random
    layout (``config.randomize``); the station's alternative views; nothing added to records."""

    task = None
    mode = None

    def __init__(self, config: StationConfig) -> None:
        self.config = config

    def page_reset(self, session: SessionState, task: str | None, mode: str | None) -> tuple[str | None, str | None]:
        return task, mode

    def camera_settings(self, mode: str) -> ModeConfig:
        return replace(alternatives_settings(self.config.alternatives), occlusion_penalty=self.config.occlusion_penalty)

    def record_meta(self) -> dict[str, Any]:
        return {}

    def lay_out(self, wp: Workplace, rng: np.random.Generator) -> None:
        seed = int(rng.integers(2**31)) if self.config.randomize else None
        wp.reset(seed, randomize=self.config.randomize)

    def started(self, session: SessionState) -> None:
        return None

    def finished(self, session: SessionState, attempt: FinishedAttempt, view: tuple[float, float]) -> None:
        return None

    def dropped(self, session: SessionState) -> None:
        return None
