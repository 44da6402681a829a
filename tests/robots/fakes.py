"""Fakes of the hardware: ur_rtde's two interfaces of one arm (recording every call), a video source."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from datetime import timedelta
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
    protective_stop: bool = False
    lose_after: int | None = None
    """Lose the connection after this many servo commands (``None``: never)."""
    stop_after: int | None = None
    """Go into a protective stop after this many servo commands."""
    raise_after: int | None = None
    """Raise (as ur_rtde does when the script dies mid-call) on the servo command after this many."""

    def servos(self, name: str = "servoJ") -> list[tuple[Any, ...]]:
        return [args for n, args in self.calls if n == name]


class FakeControl:
    """The methods of ``rtde_control.RTDEControlInterface`` the bridge uses."""

    def __init__(self, arm: FakeArm) -> None:
        self.arm = arm

    def _call(self, name: str, *args: Any) -> None:
        self.arm.calls.append((name, args))

    def setWatchdog(self, min_frequency: float) -> None:
        self._call("setWatchdog", min_frequency)

    def kickWatchdog(self) -> None:
        self._call("kickWatchdog")

    def setTcp(self, pose: list[float]) -> None:
        self._call("setTcp", pose)

    def _servo(self, name: str, target: list[float], *args: float) -> bool:
        if not self.arm.connected or (
            self.arm.raise_after is not None and len(self.arm.stamps) >= self.arm.raise_after
        ):
            raise RuntimeError("RTDE control script is not running!")
        self._call(name, list(target), *args)
        self.arm.stamps.append(time.perf_counter())
        n = len(self.arm.servos(name))
        if self.arm.lose_after is not None and n >= self.arm.lose_after:
            self.arm.connected = False
        if self.arm.stop_after is not None and n >= self.arm.stop_after:
            self.arm.protective_stop = True
        if name == "servoJ":
            self.arm.q = list(target)
        return True

    def servoJ(self, q: list[float], speed: float, acc: float, time: float, lookahead: float, gain: float) -> bool:
        return self._servo("servoJ", q, speed, acc, time, lookahead, gain)

    def servoL(self, pose: list[float], speed: float, acc: float, time: float, lookahead: float, gain: float) -> bool:
        return self._servo("servoL", pose, speed, acc, time, lookahead, gain)

    def moveJ(self, q: list[float], speed: float, acceleration: float) -> bool:
        self._call("moveJ", list(q), speed, acceleration)
        self.arm.q = list(q)
        return True

    def servoStop(self, a: float = 10.0) -> bool:
        self._call("servoStop", a)
        return True

    def isConnected(self) -> bool:
        return self.arm.connected

    def initPeriod(self) -> timedelta:
        return timedelta(0)

    def waitPeriod(self, start: timedelta) -> None:
        pass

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
        return list(self.arm.q)

    def getActualQd(self) -> list[float]:
        return [0.0] * 6

    def getTimestamp(self) -> float:
        return 0.002 * len(self.arm.servos())

    def isConnected(self) -> bool:
        return self.arm.connected

    def isProtectiveStopped(self) -> bool:
        return self.arm.protective_stop

    def isEmergencyStopped(self) -> bool:
        return False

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
