"""One operator's session: a simulated workplace, a camera mode, the held inputs, the attempts.

A :class:`Session` is driven by one thread (its runner, see :mod:`telecam.station.runner`):
the websocket side only :meth:`Session.submit`\\ s validated messages; :meth:`Session.step`
applies them and advances the simulation by the wall-clock time that passed (in physics
steps, real time), :meth:`Session.render` gives the frame.

Control follows the paper (Sec. 3.3): **alternating** (:mod:`telecam.station.control`):
whichever trigger is held first (the gripper's or the camera's) has control until it is
released, and the other is ignored meanwhile; taking the gripper stops a camera flight. The
gripper moves in the viewing frame captured when its trigger was pressed; the camera mode
(``manual``, ``random``, ``dynamic``, ``auto``, ``assist``) answers the trackpad and the view
requests; the model is asked only while the gripper is stationary. ``toggle`` is the final
action (close to pick, open to place); each one ends an attempt, which becomes a
telecam-sequence v1 record. A pick that closed on the cube is recorded once the pick rule has
decided it (held off the table, or dropped: :mod:`telecam.sim.grasp`), at the step that shows it;
a dropped cube is told on the video (a :class:`~telecam.station.outbound.Notice`, "cube
dropped"). An attempt the operator never finished is never recorded. Held
inputs the page stops confirming for :data:`~telecam.station.control.HOLD_TIMEOUT_S` are
released (a dead man's switch).

How the trials go (which task and mode, what a new trial may switch, the lay-out, the camera
settings, what a record's ``meta`` adds, what follows a final action) is the session's
:class:`~telecam.station.rules.TrialRules`: the station's :class:`~telecam.station.rules.FreePlay`
unless given; :meth:`Session.assign` hands it others (a study's next step).

The module is one concept that needs its length (about 370 lines): the session's step, what
happens between two messages. What could be said apart already is: the held inputs and who has
control (:mod:`~telecam.station.control`), what other threads hand in (:mod:`~telecam.station.inbox`),
the trial's rules (:mod:`~telecam.station.rules`), the camera (:mod:`~telecam.station.camera_link`),
the records (:mod:`~telecam.station.reports`); what remains reads in the order of one step.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.camera.log import CameraSummary
from telecam.camera.settings import MODES
from telecam.data.record import ControlSequence
from telecam.errors import TelecamError, UnknownChoiceError
from telecam.geometry.spherical import Viewpoint
from telecam.lifecycle.serving import ServingModel, VersionedPredictor
from telecam.robots.bridge import RobotBridge
from telecam.sim import FinishedAttempt, Workplace
from telecam.sim.constants import TIMESTEP_S
from telecam.sim.tasks import TASKS
from telecam.station.camera_link import CameraLink
from telecam.station.config import StationConfig
from telecam.station.control import AlternatingControl, Owner
from telecam.station.inbox import Inbox
from telecam.station.motion import motion_axes
from telecam.station.outbound import Notice, Rejected, TrialStart
from telecam.station.protocol import Control, Message, NextView, Request, Reset, Toggle
from telecam.station.reports import attempt_meta, outcome_message, status_message
from telecam.station.robot_link import RobotLink
from telecam.station.rules import FreePlay, TrialRules
from telecam.station.video import VideoRecorder

__all__ = ["DROPPED", "Session"]

log = logging.getLogger("telecam.station.session")

MAX_STEP_S = 0.1
"""Most simulated time one step may take (after a stall the simulation does not race to catch up)."""

DROPPED = "cube dropped"
"""The notice on the video when the cube leaves the closed fingers."""

Post = Callable[[dict[str, Any], str | None], None]


class Session:
    """One operator: see the module docstring. Create in any thread; :meth:`open`, :meth:`step`,
    :meth:`render`, :meth:`status` and :meth:`close` belong to the session's own thread.

    ``record``: called with each finished attempt's record (the station commits it).
    ``post``: sends a JSON-ready message to the page (``key`` for replaceable ones).
    ``rules``: how the trials go (``None``: :class:`~telecam.station.rules.FreePlay`).
    ``robot``: the hardware bridge (``None``: the simulation is the robot; :mod:`~telecam.station.robot_link`).
    ``video``: records the operator's video of each attempt (``None``: none; :mod:`telecam.station.video`).
    """

    def __init__(
        self,
        sid: str,
        config: StationConfig,
        serving: ServingModel,
        *,
        record: Callable[[ControlSequence], None],
        post: Post,
        run_id: str = "local",
        seed: int = 0,
        clock: Callable[[], float] = time.monotonic,
        rules: TrialRules | None = None,
        robot: RobotBridge | None = None,
        video: VideoRecorder | None = None,
    ) -> None:
        self.id = sid
        self.robot = RobotLink(robot, sid=sid, post=post)
        self.config = config
        self.serving = serving
        self.predictor = VersionedPredictor(serving)
        self._record = record
        self._post = post
        self._run_id = run_id
        self._rng = np.random.default_rng(seed)
        self._clock = clock
        self.video = video
        self._inbox: Inbox[TrialRules] = Inbox()
        self.rules: TrialRules = rules if rules is not None else FreePlay(config)
        self.task = self.rules.task or config.task
        self.mode = self.rules.mode or config.mode
        self.wp: Workplace | None = None
        self.camera: CameraLink | None = None
        self.control = AlternatingControl(clock)
        self.applied_seq = 0
        """The last page input applied (stamped on every frame)."""
        self._axes: NDArray[np.float64] | None = None
        """The axes the gripper keys move along (world), captured when the gripper took control."""
        self._to_view: NDArray[np.float64] | None = None
        self._debt = 0.0
        self._request = False
        self._next = False
        self._lifting: tuple[tuple[float, float], dict[str, Any]] | None = None
        """The view (deg) before the close and the record's ``meta`` of a pick the pick rule decides later."""
        self.trial = 0
        self.recorded = 0
        self.rejected = 0

    # -- any thread -----------------------------------------------------------------------------
    def submit(self, message: Message) -> None:
        """Queue a validated message for the next step."""
        self._inbox.submit(message)

    def assign(self, rules: TrialRules) -> None:
        """Run ``rules`` from the next step on: a new trial starts (also when they are the same),
        with a new workplace or camera only where their task or mode differ."""
        self._inbox.assign(rules)

    @property
    def assigned(self) -> TrialRules:
        """The rules the session runs, or runs from its next step on (after :meth:`assign`)."""
        pending = self._inbox.pending()
        return pending if pending is not None else self.rules

    @property
    def alternatives(self) -> int:
        """How many alternative views a request offers under the assigned rules' camera settings."""
        rules = self.assigned
        return rules.camera_settings(rules.mode or self.mode).alternatives

    def release(self) -> None:
        """The page went away: drop its queued messages and release every held input (next step);
        the next page counts its inputs from 0 again."""
        self._inbox.release()

    # -- the session's thread ---------------------------------------------------------------------
    @property
    def workplace(self) -> Workplace:
        if self.wp is None:
            raise TelecamError(f"session {self.id[:8]}: not open")
        return self.wp

    @property
    def owner(self) -> Owner | None:
        """Who has control: ``"gripper"``, ``"camera"`` or nobody."""
        return self.control.owner

    @property
    def link(self) -> CameraLink:
        if self.camera is None:
            raise TelecamError(f"session {self.id[:8]}: not open")
        return self.camera

    def camera_summary(self) -> CameraSummary:
        """The camera mode's log of the current trial, summed up (r_Auto, MPaI)."""
        return self.link.controller.log.summary()

    @property
    def flying(self) -> bool:
        return self.wp is not None and self.camera is not None and self.camera.flying(self.wp.time)

    @property
    def masked(self) -> bool:
        """Whether the frame is to be shown black now (the mode masks automatic moves)."""
        return self.camera is not None and self.camera.masked

    def open(self) -> None:
        """Build the workplace and the camera mode, and start the first trial."""
        pending = self._inbox.take_rules()
        if pending is not None:
            self.rules = pending
            self.task, self.mode = pending.task or self.task, pending.mode or self.mode
        self.wp = self.robot.workplace(self.task, self.config)
        self._new_camera()
        self._start_trial()

    def close(self) -> None:
        if self.video is not None:
            self.video.restart()  # an attempt under way is never recorded, nor its video
        self.robot.close()
        if self.wp is not None:
            self.wp.close()
            self.wp = None

    def step(self, elapsed: float) -> None:
        """Apply the queued messages, then advance the simulation by ``elapsed`` wall-clock seconds
        (none once the robot halted the session)."""
        if self.robot.halted is not None:
            return
        batch = self._inbox.take()
        if batch.rules is not None:
            self.rules = batch.rules
            self._reset(batch.rules.task, batch.rules.mode)  # a new workplace or camera only where they change
        if batch.released:
            self.control.release()
            self.applied_seq = 0
        for message in batch.messages:
            try:
                self._handle(message)
            except TelecamError as e:
                self.reject(str(e))
            self.applied_seq = max(self.applied_seq, getattr(message, "seq", 0))
        self._debt = min(self._debt + max(float(elapsed), 0.0), MAX_STEP_S)
        steps = int(self._debt / TIMESTEP_S + 1e-9)
        if steps < 1:
            return
        dt = steps * TIMESTEP_S
        self._debt -= dt
        stale = self.control.release_stale()
        if stale is not None:
            self.reject(stale)
        self._arbitrate()
        try:
            self._advance(dt)
            self.robot.follow(self.workplace)
        except TelecamError as e:
            self.reject(str(e))
        self._grasp_events()
        self.control.measure(self.workplace.gripper().position, dt)

    def render(self) -> NDArray[np.uint8] | None:
        """The operator's frame ``(height, width, 3)``, or ``None`` while it is masked."""
        return None if self.masked else self.robot.frame(self.workplace)

    def reject(self, reason: str) -> None:
        """Tell the page (and the log) that something it asked for was refused."""
        self.rejected += 1
        log.info("session %s: refused: %s", self.id[:8], reason)
        self._post(Rejected(reason=reason).dump(), None)

    def status(self) -> dict[str, Any]:
        """The session now, for the page (see :func:`telecam.station.reports.status_message`)."""
        wp = self.workplace
        axes = self._axes if self._axes is not None else motion_axes(wp.camera_frame, self.config.motion_frame)
        return status_message(wp, self.link.view(wp), stationary=self.control.stationary,
                              frame=self.config.motion_frame, axes=axes, task=self.task,
                              mode=self.mode, trial=self.trial, owner=self.control.owner, flying=self.flying,
                              masked=self.masked, seq=self.applied_seq, model_version=self.serving.version,
                              recorded=self.recorded).dump()  # fmt: skip

    # -- messages -----------------------------------------------------------------------------------
    def _handle(self, message: Message) -> None:
        if isinstance(message, Control):
            self.control.take(message)
        elif isinstance(message, Toggle):
            self._final_action()
        elif isinstance(message, Request):
            if not self.link.takes_requests:
                raise TelecamError(f"view request: the {self.mode!r} camera mode has no view requests")
            if self.control.owner == "gripper":
                raise TelecamError("view request: release the gripper trigger first (alternating control)")
            self._request = True
        elif isinstance(message, NextView):
            if not self.link.offers_alternatives:
                raise TelecamError(f"next view: the {self.mode!r} camera mode offers no alternative views")
            self._next = True
        elif isinstance(message, Reset):
            self._reset(*self.rules.page_reset(self, message.task, message.mode))

    def _reset(self, task: str | None, mode: str | None) -> None:
        if task is not None and task not in TASKS:
            raise UnknownChoiceError("task", task, TASKS)
        if mode is not None and mode not in MODES:
            raise UnknownChoiceError("camera mode", mode, MODES)
        if task is not None and task != self.task:
            self.workplace.close()
            self.task = task
            self.wp = self.robot.workplace(task, self.config)
        if mode is not None and mode != self.mode:
            self.mode = mode
            self._new_camera()
        self._start_trial()

    def _new_camera(self) -> None:
        self.camera = CameraLink(self.mode, predictor=self.predictor, rng=self._rng, post=self._post,
                                 reject=self.reject, settings=self.rules.camera_settings(self.mode))  # fmt: skip

    def _start_trial(self) -> None:
        self.rules.lay_out(self.workplace, self._rng)
        self.robot.start(self.workplace)
        self.link.reset()
        self.control.owner, self._request, self._next = None, False, False
        self._axes = self._to_view = None
        self._lifting = None
        self.control.forget_motion()
        if self.video is not None:
            self.video.restart()
        self.trial += 1
        self.rules.started(self)
        self._post(TrialStart(trial=self.trial, task=self.task, mode=self.mode).dump(), None)

    def _final_action(self) -> None:
        wp = self.workplace
        if wp.done:
            raise TelecamError("final action: the trial is over; start a new trial (Enter)")
        view = Viewpoint.from_offset(wp.camera_position - wp.target().position).degrees
        self.link.stop()
        self.control.owner, self._axes, self._to_view = None, None, None
        meta = attempt_meta(self.mode, self.id[:8], self.trial, self.link.prediction, **self.rules.record_meta())
        attempt = wp.close_gripper() if wp.phase == "pick" else wp.open_gripper()
        if attempt is None and wp.phase == "lift":  # closed on the cube: the pick rule decides it later
            self._lifting = (view, meta)
            self.link.forget()
        elif attempt is not None:
            view, meta = self._lifting if self._lifting is not None and attempt.action == "pick" else (view, meta)
            self._finished(attempt, view, meta)

    def _grasp_events(self) -> None:
        """Tell what the pick rule decided in this step: a pick's attempt recorded, a drop shown."""
        for event in self.workplace.take_events():
            if event.kind == "dropped":
                self._post(Notice(text=DROPPED).dump(), None)
            if event.attempt is None:  # dropped after the hold: the trial is over, a failure, nothing recorded
                self._post(outcome_message(None, self.workplace.trial, None, None).dump(), None)
                self.rules.dropped(self)
            elif self._lifting is not None:
                self._finished(event.attempt, *self._lifting)

    def _finished(self, attempt: FinishedAttempt, view: tuple[float, float], meta: dict[str, Any]) -> None:
        """Record a decided ``attempt`` (``view``: the camera's before its final action, degrees;
        ``meta``: its record's, taken then) and tell the page."""
        wp = self.workplace
        if attempt.action == "pick":
            self._lifting = None
        record_id = f"station-{self._run_id}-{self.id[:8]}-t{self.trial}-{attempt.action}{len(wp.attempts)}"
        if self.video is not None:
            video = self.video.cut(record_id, attempt.request_time, (self.config.width, self.config.height))
            if video is not None:
                meta["video"] = video
        try:
            record = wp.record_attempt(attempt, id=record_id, meta=meta)
        except TelecamError as e:
            if self.video is not None and "video" in meta:
                self.video.store.discard(meta["video"])
            self.reject(f"attempt not recorded: {e}")
            self._post(outcome_message(attempt, wp.trial, None, meta.get("model_version")).dump(), None)
        else:
            self.recorded += 1
            self._record(record)
            self._post(outcome_message(attempt, wp.trial, record_id, meta.get("model_version")).dump(), None)
        self.link.forget()
        self.rules.finished(self, attempt, view)

    # -- control -------------------------------------------------------------------------------------
    def _arbitrate(self) -> None:
        wp = self.workplace
        released, taken = self.control.arbitrate(can_grip=not wp.done)
        if released:
            wp.end_gripper_hold()
            self._axes = self._to_view = None
        if taken:
            self.link.stop()
            self._request = self._next = False
            held = wp.begin_gripper_hold()
            self._axes = motion_axes(held, self.config.motion_frame)
            self._to_view = held.T @ self._axes  # the keys' axes in the viewing frame the workplace moves in

    def _advance(self, dt: float) -> None:
        """One step of ``dt`` seconds through the camera link (the one place the clock moves): the
        gripper's while it has control (the camera mode's log sees it move, which separates one
        camera movement from the next: MPaI), else the camera's while it is busy, else an idle one."""
        wp, control = self.workplace, self.control
        request, self._request = self._request, False
        next_view, self._next = self._next, False
        if control.owner == "gripper":
            command = control.gripper_command(dt, self.config.gripper_speed, self.config.yaw_rate, self._to_view)
            self.link.step(wp, dt, gripper=command, holding=True, next_view=next_view)  # no request: refused
            return
        busy = control.owner == "camera" or request or next_view or self.flying or self.link.follows_gripper
        if not busy:
            self.link.idle(wp, dt)
            return
        self.link.step(wp, dt, manual=control.trackpad, request=request, stationary=control.stationary,
                       next_view=next_view)  # fmt: skip
