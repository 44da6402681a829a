"""Fakes of the hardware: ur_rtde's two interfaces of one arm (recording every call), a video source,
the Robotiq gripper's socket."""

from __future__ import annotations

import socket
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from telecam.robots.interface import Frame


@dataclass
class FakeArm:
    """One arm's controller as the fakes see it: the calls, the joints, the faults to play."""

    host: str
    q: list[float] = field(default_factory=lambda: [0.0] * 6)
    calls: list[tuple[str, tuple[Any, ...]]] = field(default_factory=list)
    stamps: list[float] = field(default_factory=list)
    """``time.perf_counter()`` at each servo command."""
    connected: bool = True
    safety_bits: int = 0b1
    """RTDE's ``safety_status_bits`` now (bit 0: normal mode)."""
    script_running: bool = True
    lose_after: int | None = None
    """Lose the connection after this many servo commands (``None``: never)."""
    stop_after: int | None = None
    """Go into a safety stop (``stop_bits``) after this many servo commands."""
    stop_bits: int = 0b100
    """The safety status bits of that stop (bit 2: a protective stop)."""
    raise_after: int | None = None
    """Raise (as ur_rtde does when the script dies mid-call) on the servo command after this many."""
    move_s: float = 0.0
    """Seconds a ``moveJ`` takes (blocking, or in the background when asynchronous)."""
    stuck: bool = False
    """A ``moveJ`` ends where the arm was (a move that did not get there)."""
    watchdog_s: float | None = None
    """Once ``setWatchdog`` was called: the script stops when no command comes for this long
    (the robot's is 1 / 10 Hz; looser here, for a loaded test machine). ``None``: never."""
    moving: tuple[list[float], float] | None = None
    """An asynchronous move: its target and when it ends (``time.perf_counter()``)."""
    last_input: float | None = None
    """When the last command came, once the watchdog is set."""

    def settle(self) -> None:
        """An asynchronous move that has run its time ends at its target."""
        if self.moving is not None and time.perf_counter() >= self.moving[1]:
            self.q, self.moving = self.moving[0], None

    def servos(self, name: str = "servoJ") -> list[tuple[Any, ...]]:
        return [args for n, args in self.calls if n == name]


class FakeControl:
    """The methods of ``rtde_control.RTDEControlInterface`` the bridge uses."""

    def __init__(self, arm: FakeArm) -> None:
        self.arm = arm

    def _call(self, name: str, *args: Any) -> None:
        """A command: recorded, and heard by the watchdog (which may have fired since the last one)."""
        arm, now = self.arm, time.perf_counter()
        if arm.watchdog_s is not None and arm.last_input is not None and now - arm.last_input > arm.watchdog_s:
            arm.script_running, arm.moving = False, None
        if arm.last_input is not None or name == "setWatchdog":
            arm.last_input = now
        arm.calls.append((name, args))

    def setWatchdog(self, min_frequency: float) -> None:
        self._call("setWatchdog", min_frequency)

    def kickWatchdog(self) -> bool:
        self._call("kickWatchdog")
        return self.arm.script_running

    def isProgramRunning(self) -> bool:
        return self.arm.script_running

    def reuploadScript(self) -> bool:
        self._call("reuploadScript")
        self.arm.script_running, self.arm.last_input = True, None  # the script's watchdog is gone with it
        return True

    def setTcp(self, pose: list[float]) -> None:
        self._call("setTcp", pose)

    def _servo(self, name: str, target: list[float], *args: float) -> bool:
        if not self.arm.connected or (
            self.arm.raise_after is not None and len(self.arm.stamps) >= self.arm.raise_after
        ):
            raise RuntimeError("RTDE control script is not running!")
        self._call(name, list(target), *args)
        if not self.arm.script_running:
            return False
        self.arm.stamps.append(time.perf_counter())
        n = len(self.arm.servos(name))
        if self.arm.lose_after is not None and n >= self.arm.lose_after:
            self.arm.connected = False
        if self.arm.stop_after is not None and n >= self.arm.stop_after:
            self.arm.safety_bits = self.arm.stop_bits
        if name == "servoJ":
            self.arm.q = list(target)
        return True

    def servoJ(self, q: list[float], speed: float, acc: float, time: float, lookahead: float, gain: float) -> bool:
        return self._servo("servoJ", q, speed, acc, time, lookahead, gain)

    def servoL(self, pose: list[float], speed: float, acc: float, time: float, lookahead: float, gain: float) -> bool:
        return self._servo("servoL", pose, speed, acc, time, lookahead, gain)

    def moveJ(self, q: list[float], speed: float, acceleration: float, asynchronous: bool = False) -> bool:
        self._call("moveJ", list(q), speed, acceleration, asynchronous)
        if not self.arm.script_running:
            return False
        target = list(self.arm.q) if self.arm.stuck else list(q)
        if asynchronous:
            self.arm.moving = (target, time.perf_counter() + self.arm.move_s)
            return True
        time.sleep(self.arm.move_s)  # ur_rtde sends nothing meanwhile: the watchdog may fire
        self.arm.q = target
        return True

    def getAsyncOperationProgress(self) -> int:
        """0 while an asynchronous move runs, -1 once it has ended (its arm there)."""
        self.arm.settle()
        return -1 if self.arm.moving is None else 0

    def servoStop(self, a: float = 10.0) -> bool:
        self._call("servoStop", a)
        return True

    def stopJ(self, a: float = 2.0, asynchronous: bool = False) -> None:
        self._call("stopJ", a)
        self.arm.moving = None

    def isConnected(self) -> bool:
        return self.arm.connected

    def stopScript(self) -> None:
        self._call("stopScript")

    def disconnect(self) -> None:
        self._call("disconnect")
        self.arm.connected = False


class FakeReceive:
    """The methods of ``rtde_receive.RTDEReceiveInterface`` the bridge uses."""

    def __init__(self, arm: FakeArm) -> None:
        self.arm = arm

    def getActualQ(self) -> list[float]:
        self.arm.settle()
        return list(self.arm.q)

    def getActualQd(self) -> list[float]:
        return [0.0] * 6

    def getTimestamp(self) -> float:
        return 0.002 * len(self.arm.servos())

    def isConnected(self) -> bool:
        return self.arm.connected

    def getSafetyStatusBits(self) -> int:
        return self.arm.safety_bits

    def disconnect(self) -> None:
        self.arm.connected = False


class FakeRTDE:
    """A ``connect`` for :class:`telecam.robots.ur.URRobot`: one :class:`FakeArm` per host."""

    def __init__(self, **arms: dict[str, Any]) -> None:
        self.arms: dict[str, FakeArm] = {}
        self.settings = arms
        self.rates: list[float] = []

    def __call__(self, host: str, rate_hz: float) -> tuple[FakeControl, FakeReceive]:
        arm = self.arms[host] = FakeArm(host, **self.settings.get(host, {}))
        self.rates.append(rate_hz)
        return FakeControl(arm), FakeReceive(arm)


class FakeVideo:
    """A camera that gives one grey frame, counting the reads."""

    def __init__(self, width: int, height: int) -> None:
        self.image = np.full((height, width, 3), 128, np.uint8)
        self.reads = 0
        self.closed = False

    def read(self) -> Frame:
        self.reads += 1
        return Frame(self.image, 0.04 * self.reads)

    def close(self) -> None:
        self.closed = True


class FakeRobotiq:
    """A Robotiq URCap's socket (the line protocol of :mod:`telecam.robots.robotiq`) on one end of a
    socket pair, served by a thread; called as the gripper's ``connect``. ``fault``: the ``FLT`` it
    reports; ``hang_up_after``: it closes the connection after this many commands."""

    def __init__(self, fault: int = 0, hang_up_after: int | None = None) -> None:
        self.fault = fault
        self.hang_up_after = hang_up_after
        self.commands: list[str] = []
        self.vars = {"ACT": 0, "ATR": 0, "GTO": 0, "POS": 0, "SPE": 0, "FOR": 0, "STA": 1, "FLT": 0, "OBJ": 0}
        self.address: tuple[str, int] | None = None

    def __call__(self, address: tuple[str, int], timeout: float) -> socket.socket:
        self.address = address
        ours, theirs = socket.socketpair()
        threading.Thread(target=self._serve, args=(theirs,), daemon=True).start()
        return ours

    def positions(self) -> list[int]:
        """The ``POS`` of every move asked for, in order."""
        return [int(c.split()[2]) for c in self.commands if c.startswith("SET POS")]

    def _serve(self, sock: socket.socket) -> None:
        with sock, sock.makefile("rwb") as f:
            for raw in f:
                line = raw.decode().strip()
                self.commands.append(line)
                if self.hang_up_after is not None and len(self.commands) > self.hang_up_after:
                    return
                words = line.split()
                if words[0] == "SET":
                    for k, v in zip(words[1::2], words[2::2], strict=True):
                        self.vars[k] = int(v)
                    self.vars["STA"] = 3 if self.vars["ACT"] == 1 else 0
                    f.write(b"ack\n")
                else:
                    value = self.fault if words[1] == "FLT" else self.vars[words[1]]
                    f.write(f"{words[1]} {value}\n".encode())
                f.flush()
