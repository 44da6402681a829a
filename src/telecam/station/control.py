"""Alternating control (paper Sec. 3.3): the page's held inputs and who has control of them.

Whichever trigger is held first (the gripper's or the camera's) has control until it is released,
and the other is ignored meanwhile. Held inputs the page stops confirming for
:data:`HOLD_TIMEOUT_S` are released (a dead man's switch). The gripper counts as stationary
(the model may be asked) while nobody drives it and its TCP moves slower than
:data:`STATIONARY_SPEED`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from telecam.sim import GripperCommand
from telecam.station.protocol import Control

__all__ = ["HOLD_TIMEOUT_S", "STATIONARY_SPEED", "AlternatingControl", "Owner"]

HOLD_TIMEOUT_S = 1.0
"""A held trigger the page has not confirmed for this long is released, seconds."""
STATIONARY_SPEED = 0.01
"""Below this TCP speed (m/s) the gripper counts as stationary (the model may be asked)."""

Owner = Literal["gripper", "camera"]


class AlternatingControl:
    """The held inputs of one session; ``clock``: monotonic seconds (tests pass a fake one)."""

    def __init__(self, clock: Callable[[], float]) -> None:
        self._clock = clock
        self.held = Control(0)
        """The newest held inputs the page sent."""
        self._held_at = clock()
        self.owner: Owner | None = None
        """Who has control: ``"gripper"``, ``"camera"`` or nobody."""
        self._tcp: NDArray[np.float64] | None = None
        self._speed = 0.0

    def take(self, message: Control) -> None:
        """The page's inputs as of ``message`` (an older one than those held is ignored)."""
        if message.seq >= self.held.seq:
            self.held, self._held_at = message, self._clock()

    def release(self) -> None:
        """The page went away: nothing is held any more (the next page counts from 0 again)."""
        self.held, self._held_at = Control(0), self._clock()

    def release_stale(self) -> str | None:
        """Release held triggers the page has not confirmed for :data:`HOLD_TIMEOUT_S`; the reason, if so."""
        held = self.held
        if (held.gripper.hold or held.camera.hold) and self._clock() - self._held_at > HOLD_TIMEOUT_S:
            self.held = Control(held.seq)
            return f"inputs released: no word from the page for {HOLD_TIMEOUT_S:g} s"
        return None

    def arbitrate(self, *, can_grip: bool) -> tuple[bool, bool]:
        """Hand control on: a released trigger gives it up, then a held one takes it (the gripper's
        first, where ``can_grip``). Whether the gripper ``(released, taken)`` control this step."""
        g, c = self.held.gripper, self.held.camera
        released = taken = False
        if self.owner == "gripper" and not g.hold:
            self.owner, released = None, True
        elif self.owner == "camera" and not c.hold:
            self.owner = None
        if self.owner is None:
            if g.hold and can_grip:
                self.owner, taken = "gripper", True
            elif c.hold:
                self.owner = "camera"
        return released, taken

    def gripper_command(
        self, dt: float, speed: float, yaw_rate: float, to_view: NDArray[np.float64] | None = None
    ) -> GripperCommand | None:
        """The gripper's command for ``dt`` seconds at ``speed`` m/s and ``yaw_rate`` rad/s at full
        input, in the viewing frame, or ``None`` while it is held still. ``to_view`` ``(3, 3)``
        turns the inputs' frame (:mod:`telecam.station.motion`) into the viewing frame (``None``:
        they are in it)."""
        g = self.held.gripper
        if not g.moving:
            return None
        move = np.asarray(g.move) if to_view is None else to_view @ np.asarray(g.move)
        return GripperCommand(move * speed, g.yaw * yaw_rate, dt)

    @property
    def trackpad(self) -> NDArray[np.float64] | None:
        """The trackpad ``(right, up)`` while the camera has control and it is pushed, else ``None``."""
        c = self.held.camera
        return np.asarray(c.dir) if self.owner == "camera" and c.pushed else None

    def forget_motion(self) -> None:
        """A new trial: the gripper's speed is measured afresh."""
        self._tcp, self._speed = None, 0.0

    def measure(self, tcp: NDArray[np.float64], dt: float) -> None:
        """The TCP ``(3,)`` at the end of a step of ``dt`` seconds (for :attr:`stationary`)."""
        if self._tcp is not None:
            self._speed = float(np.linalg.norm(tcp - self._tcp)) / dt
        self._tcp = tcp

    @property
    def stationary(self) -> bool:
        return self.owner != "gripper" and self._speed < STATIONARY_SPEED
