"""A session's robot: the simulation itself, or the hardware bridge of :mod:`telecam.robots`.

Without a bridge the workplace is the robot and renders the frames, as always. With one the
session's workplaces have the two arms (the bridge's rig), the robot moves to each trial's start
posture and follows every step, and the frames are the camera's. A fault of the robot or the
camera (a :class:`~telecam.errors.RobotError`: the bridge has stopped both arms) halts the session
for good, and the page is told once, in one line.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.errors import RobotError
from telecam.robots.bridge import RobotBridge
from telecam.sim import Workplace
from telecam.station.config import StationConfig
from telecam.station.outbound import Error

__all__ = ["RobotLink"]

log = logging.getLogger("telecam.station.session")


class RobotLink:
    """Session ``sid``'s robot: ``bridge`` (``None``: the simulation); ``post`` tells the page."""

    def __init__(
        self, bridge: RobotBridge | None, *, sid: str, post: Callable[[dict[str, Any], str | None], None]
    ) -> None:
        self.bridge = bridge
        self.halted: str | None = None
        """Why the session stopped for good (the robot's fault), or ``None``."""
        self._sid = sid
        self._post = post

    def workplace(self, task: str, config: StationConfig) -> Workplace:
        """A new workplace of ``task`` for the session: of the station's rig, or the bridge's."""
        rig = config.rig if self.bridge is None else self.bridge.rig
        return Workplace(task, width=config.width, height=config.height, rig=rig)

    def start(self, wp: Workplace) -> None:
        """A trial starts: the arms go to ``wp``'s posture."""
        if self.bridge is not None:
            self._guard(self.bridge.start_trial, wp)

    def follow(self, wp: Workplace) -> None:
        """After a step: the robot follows ``wp`` (a bad sample: ``CommandError``, for the session to refuse)."""
        if self.bridge is not None:
            self._guard(self.bridge.follow, wp)

    def frame(self, wp: Workplace) -> NDArray[np.uint8] | None:
        """The operator's frame: the workplace's rendering, or the camera's (``None`` once it failed)."""
        if self.bridge is None:
            return wp.render()
        try:
            return self.bridge.frame(wp)
        except RobotError as e:
            self._halt(e)
            return None

    def close(self) -> None:
        """The session ends: both arms stop (the bridge stays open for the next session)."""
        if self.bridge is not None and self.halted is None:
            self.bridge.halt(f"session {self._sid[:8]} closed")

    def _guard(self, action: Callable[[Workplace], None], wp: Workplace) -> None:
        try:
            action(wp)
        except RobotError as e:
            self._halt(e)

    def _halt(self, error: RobotError) -> None:
        """Stop the session and both arms (again, where the bridge already did), and tell the page once."""
        if self.halted is None:
            self.halted = str(error)
            log.error("session %s: halted: %s", self._sid[:8], error)
            self._post(Error(message=f"{error}; the session is stopped").dump(), None)
            if self.bridge is not None:
                with contextlib.suppress(RobotError):
                    self.bridge.halt(str(error))
