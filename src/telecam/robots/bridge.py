"""The bridge from the station's workplace to a :class:`~telecam.robots.interface.Robot` and the
operator's frames from a :class:`~telecam.robots.interface.VideoSource`.

The workplace (with the ``"ur"`` rig) stays what the station steps: it turns the operator's TCP
commands and the camera's path into both arms' joint motion (its inverse kinematics, within the
joint limits and clear of collisions) and keeps the task (the target, the phases, the attempts).
The bridge makes the robot do the same motion: at each trial's start it moves the arms to the
workplace's posture (:meth:`RobotBridge.start_trial`, slowly, waiting), then after each of the
station's steps it hands the workplace's joints to a :class:`~telecam.robots.stream.ServoStream`
(:meth:`RobotBridge.follow`), which a thread plays back to the robot at its rate within the
limits. A fault in the thread (a lost connection, a protective stop) stops both arms, ends the
stream, and is raised by the next :meth:`RobotBridge.follow` as a :class:`~telecam.errors.RobotError`.

``threaded=False`` runs no thread: :meth:`RobotBridge.follow` sends the periods the step covered
itself, in the workplace's time (tests, and a simulated robot, which has no clock of its own).
"""

from __future__ import annotations

import contextlib
import logging
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Final

import numpy as np
from numpy.typing import NDArray

from telecam.errors import RobotError
from telecam.robots.interface import Fingers, Robot, ServoTargets, VideoSource
from telecam.robots.stream import ServoStream

if TYPE_CHECKING:
    from telecam.sim import Workplace

__all__ = ["FINGER_STEP_M", "STREAM_JOIN_S", "RobotBridge"]

log = logging.getLogger("telecam.robots.bridge")
FINGER_STEP_M: Final = 0.5e-3
"""A change of the commanded finger gap below this (metres) is not sent (the 2F-85 resolves 85 mm in 255 steps)."""
STREAM_JOIN_S: Final = 5.0
"""Longest wait for the stream thread to end, seconds: longer than a command may block in
ur_rtde (3 s waiting for a controller ready for it). A thread still in a command after that is a
fault: nothing else may talk to the robot beside it."""


def _joints(wp: Workplace) -> dict[str, NDArray[np.float64]]:
    q = wp.arm_joints()
    return {"gripper": q[:6], "camera": q[6:]}


class RobotBridge:
    """``robot`` following the station's workplace, frames from ``video`` (see the module docstring)."""

    rig = "ur"
    """The workplace rig the bridge follows (the station builds its workplaces with it)."""

    def __init__(
        self, robot: Robot, video: VideoSource | None = None, *, fingers: Fingers | None = None, threaded: bool = True
    ) -> None:
        self.robot = robot
        self.video = video
        self.fingers = fingers
        self._opening: float | None = None
        self.threaded = threaded
        self.stream = ServoStream(robot.limits, robot.rate_hz)
        self.sent = 0
        """Servo periods sent so far."""
        self._fault: str | None = None
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._stop = threading.Event()
        self._closed = False

    @property
    def fault(self) -> str | None:
        """Why the arms were stopped (``None`` while they run)."""
        return self._fault

    def start_trial(self, wp: Workplace) -> None:
        """Move the arms to ``wp``'s posture (blocking) and stream from there."""
        self._raise_fault()
        self._pause()
        self._raise_fault()
        joints = _joints(wp)
        self._guard(lambda: self.robot.move_to(ServoTargets(wp.time, joints["gripper"], joints["camera"])))
        self._opening = None
        self._follow_fingers(wp)
        with self._lock:
            self.stream.reset(wp.time, joints)
        if self.threaded:
            self._stop.clear()
            self._thread = threading.Thread(target=self._run, name="telecam-robot-stream", daemon=True)
            self._thread.start()

    def follow(self, wp: Workplace) -> None:
        """After a station step: the workplace's joints now join the stream (``threaded=False``: the
        periods up to ``wp.time`` are sent now). A bad sample is refused (``CommandError``); a fault
        since the last call raises ``RobotError``."""
        self._raise_fault()
        self._follow_fingers(wp)
        with self._lock:
            self.stream.push(wp.time, _joints(wp))
        if not self.threaded:
            while self.stream.playback + 0.5 * self.stream.dt < wp.time and self._fault is None:
                self._send()
            self._raise_fault()

    def frame(self, wp: Workplace) -> NDArray[np.uint8]:
        """The operator's frame: the video source's latest, or the workplace's rendering without one."""
        return wp.render() if self.video is None else self.video.read().image

    def halt(self, reason: str) -> None:
        """Stop the stream and both arms (the station is done with them for now)."""
        self._pause()
        self.robot.stop(reason)

    def close(self) -> None:
        """Stop everything and let the robot and the video go (once; again: nothing)."""
        if self._closed:
            return
        self._closed = True
        self._pause()
        try:
            self.robot.close()
        finally:
            for part in (self.video, self.fingers):
                if part is not None:
                    with contextlib.suppress(Exception):
                        part.close()

    def _follow_fingers(self, wp: Workplace) -> None:
        """The fingers are sent the workplace's commanded gap when it changed (from the station's thread)."""
        if self.fingers is None:
            return
        opening = wp.finger_target()
        if self._opening is None or abs(opening - self._opening) > FINGER_STEP_M:
            fingers = self.fingers
            self._guard(lambda: fingers.move(opening))
            self._opening = opening

    # -- the stream ----------------------------------------------------------------------------------
    def _send(self) -> None:
        with self._lock:
            targets = self.stream.next()
        self._guard(lambda: self.robot.servo(targets))
        self.sent += 1

    def _run(self) -> None:
        period = self.stream.dt
        deadline = time.perf_counter()
        while not self._stop.is_set() and self._fault is None:
            try:
                self._send()
            except RobotError:
                break  # told by the next follow()
            except Exception as e:  # never a silent end of the stream: a fault like any other
                log.exception("the servo stream failed")
                self._fault = f"robot: the servo stream failed ({type(e).__name__}: {e}); both arms stopped"
                with contextlib.suppress(Exception):
                    self.robot.stop(self._fault)
                break
            deadline += period
            pause = deadline - time.perf_counter()
            if pause > 0:
                time.sleep(pause)
            else:
                deadline = time.perf_counter()  # late: do not race to catch up

    def _guard(self, action: Callable[[], None]) -> None:
        """Run ``action``; a fault stops both arms and is remembered (and raised)."""
        try:
            action()
        except RobotError as e:
            if self._fault is None:
                self._fault = str(e)
                log.error("%s", e)
                with contextlib.suppress(RobotError):  # both arms were told what they could be told
                    self.robot.stop(str(e))
            raise

    def _raise_fault(self) -> None:
        if self._fault is not None:
            raise RobotError(self._fault)

    def _pause(self) -> None:
        thread, self._thread = self._thread, None
        if thread is not None and thread is not threading.current_thread():
            self._stop.set()
            thread.join(STREAM_JOIN_S)
            if thread.is_alive() and self._fault is None:
                self._fault = (
                    f"robot: the servo stream did not end in {STREAM_JOIN_S:g} s (a command hangs); both arms stopped"
                )
                log.error("%s", self._fault)
                with contextlib.suppress(Exception):
                    self.robot.stop(self._fault)
