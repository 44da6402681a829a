"""The Robotiq 2F-85 on the UR16e's flange, through its URCap's socket (port 63352 of the arm's controller).

The Robotiq URCap serves a line protocol of ASCII commands, one per line: ``SET VAR n [VAR n ...]``,
answered ``ack``, and ``GET VAR``, answered ``VAR n``. The variables used here: ``ACT`` (1:
activate), ``ATR`` (0: no automatic release), ``GTO`` (1: go to the requested position), ``POS``
(the requested position, 0 open ... 255 closed),
``SPE`` and ``FOR`` (speed and force, 0-255), ``STA`` (3: activated), ``FLT`` (a fault code, 0:
none). The finger gap of the workplace (metres, ``0`` closed to :data:`telecam.sim.constants.GRIPPER_STROKE`
open, 85 mm) maps linearly onto ``POS``: :func:`position_of`.

Any socket error, a timeout, an answer outside the protocol or a fault code is a
:class:`~telecam.errors.RobotError` (the bridge then stops both arms). The protocol is the one of the
URCap's documentation and of the ``robotiq_gripper.py`` example shipped with ur_rtde; it has not
been run against a gripper here (docs/robots.md).
"""

from __future__ import annotations

import socket
import time
from collections.abc import Callable
from typing import Final

from telecam.errors import RobotError
from telecam.sim.constants import GRIPPER_STROKE

__all__ = ["ROBOTIQ_PORT", "RobotiqGripper", "position_of"]

ROBOTIQ_PORT: Final = 63352
"""The URCap's socket on the arm's controller."""
ACTIVATE_TIMEOUT_S: Final = 5.0
"""Longest wait for the activation (the fingers open and close once), seconds."""
POLL_S: Final = 0.05

Connect = Callable[[tuple[str, int], float], socket.socket]


def position_of(opening: float) -> int:
    """The ``POS`` (0 open ... 255 closed) of a finger gap ``opening`` metres (clipped to the stroke).

    >>> position_of(0.0), position_of(GRIPPER_STROKE), position_of(GRIPPER_STROKE / 2), position_of(1.0)
    (255, 0, 128, 0)
    """
    share = min(max(float(opening) / GRIPPER_STROKE, 0.0), 1.0)
    return round(255 * (1.0 - share))


class RobotiqGripper:
    """The 2F-85 at ``host`` (the UR16e's controller), ``port``; each answer within ``timeout_s``.
    ``speed`` and ``force``: 0-255 for every move. ``connect``: how the socket is opened
    (:func:`socket.create_connection`; tests give a fake's)."""

    def __init__(
        self,
        host: str,
        port: int = ROBOTIQ_PORT,
        *,
        timeout_s: float = 1.0,
        speed: int = 255,
        force: int = 100,
        connect: Connect = socket.create_connection,
    ) -> None:
        if not (0 <= speed <= 255 and 0 <= force <= 255):
            raise RobotError(f"robotiq: speed and force must be 0-255, got {speed}, {force}")
        self.where = f"the Robotiq gripper at {host}:{port}"
        self.speed, self.force = int(speed), int(force)
        self.last: int | None = None
        """The last ``POS`` requested (``None`` before the first move)."""
        try:
            self._sock: socket.socket | None = connect((host, port), timeout_s)
        except OSError as e:
            raise RobotError(f"robot: cannot connect to {self.where}: {e}") from None
        self._sock.settimeout(timeout_s)
        self._buffer = b""

    def activate(self, timeout_s: float = ACTIVATE_TIMEOUT_S) -> None:
        """Activate the gripper unless it is (``STA`` 3): reset it first (``ACT`` 0, ``ATR`` 0, until
        ``STA`` 0), then ``ACT`` 1 and wait for ``STA`` 3, as the URCap's example does; then check ``FLT``."""
        if self._get("STA") != 3:
            deadline = time.monotonic() + timeout_s
            self._set(("ACT", 0), ("ATR", 0))
            self._wait("STA", 0, deadline, "reset")
            self._set(("ACT", 1))
            self._wait("STA", 3, deadline, "activate")
        self._check_fault()

    def move(self, opening: float) -> None:
        """Request the finger gap ``opening`` metres (it moves meanwhile; no wait). A fault is raised."""
        pos = position_of(opening)
        self._set(("POS", pos), ("SPE", self.speed), ("FOR", self.force), ("GTO", 1))
        self.last = pos
        self._check_fault()

    def position(self) -> int:
        """The fingers' position now, 0 open ... 255 closed."""
        return self._get("POS")

    def close(self) -> None:
        if self._sock is not None:
            sock, self._sock = self._sock, None
            sock.close()

    def _check_fault(self) -> None:
        fault = self._get("FLT")
        if fault != 0:
            raise RobotError(f"robot: {self.where} reports fault {fault:02d}; both arms stopped")

    def _wait(self, var: str, value: int, deadline: float, what: str) -> None:
        while self._get(var) != value:
            if time.monotonic() > deadline:
                raise RobotError(f"robot: {self.where} did not {what} (no {var} {value}) in time")
            time.sleep(POLL_S)

    # -- the protocol ------------------------------------------------------------------------------
    def _set(self, *pairs: tuple[str, int]) -> None:
        command = "SET " + " ".join(f"{k} {v}" for k, v in pairs)
        answer = self._ask(command)
        if answer != "ack":
            raise RobotError(f"robot: {self.where} answered {answer!r} to {command!r}, not 'ack'")

    def _get(self, var: str) -> int:
        answer = self._ask(f"GET {var}")
        name, _, value = answer.partition(" ")
        if name != var or not value.strip().isdigit():
            raise RobotError(f"robot: {self.where} answered {answer!r} to 'GET {var}'")
        return int(value)

    def _ask(self, command: str) -> str:
        if self._sock is None:
            raise RobotError(f"robot: {self.where} is closed")
        try:
            self._sock.sendall(command.encode("ascii") + b"\n")
            while b"\n" not in self._buffer:
                chunk = self._sock.recv(1024)
                if not chunk:
                    raise RobotError(f"robot: {self.where} closed the connection; both arms stopped")
                self._buffer += chunk
        except OSError as e:
            raise RobotError(f"robot: lost {self.where} ({e}); both arms stopped") from None
        line, _, self._buffer = self._buffer.partition(b"\n")
        return line.decode("ascii", "replace").strip()
