"""The ``ur_rtde`` backend: the paper's UR16e (gripper) and UR10e (camera) over RTDE.

One ``rtde_control.RTDEControlInterface`` and one ``rtde_receive.RTDEReceiveInterface`` per arm
(the ``ur-rtde`` package, ``pip install 'telecam[robots]'``, imported only when a
:class:`URRobot` is made). Each period :meth:`URRobot.servo` first reads both arms' states: an arm
whose connection is gone, or that is in a protective or emergency stop, stops *both* (the other
one gets ``servoStop``; the lost one's own control script stops it when its watchdog,
:data:`~telecam.robots.limits.WATCHDOG_MIN_HZ`, hears nothing) and raises a one-line
:class:`~telecam.errors.RobotError`. Otherwise it streams the targets: ``servoJ`` (joint targets,
the default), or ``servoL`` with the flange poses the same joints put the flanges at (the
published kinematics; the TCP is set to the flange), with the period as ``time`` and the
lookahead time and gain of :mod:`telecam.robots.limits`. ``servoJ``/``servoL`` ignore their speed
and acceleration arguments; the limits are kept by the stream (:mod:`telecam.robots.stream`).

``connect`` makes the two interfaces of one arm (``connect(host, rate_hz)``): by default
ur_rtde's (:func:`rtde_connect`); the tests hand in fakes that record the calls. Nothing here has run on a robot.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from typing import Any, Final

import numpy as np
from scipy.spatial.transform import Rotation

from telecam.errors import ConfigError, RobotError, UnknownChoiceError
from telecam.robots.interface import ARMS, RobotState, ServoTargets, flange_pose, reason_of
from telecam.robots.limits import (
    E_SERIES_RATE_HZ,
    HOME_ACCELERATION,
    HOME_SPEED,
    SERVO_GAIN,
    SERVO_GAIN_RANGE,
    SERVO_LOOKAHEAD_RANGE_S,
    SERVO_LOOKAHEAD_S,
    STOP_DECELERATION,
    UR_LIMITS,
    WATCHDOG_MIN_HZ,
)

__all__ = ["ARM_MODELS", "SERVO_MODES", "Connect", "URRobot", "rtde_connect"]

log = logging.getLogger("telecam.robots.ur")

Connect = Callable[[str, float], tuple[Any, Any]]
"""Makes one arm's ``(control, receive)`` interfaces, given its host and the rate, Hz."""
SERVO_MODES: Final = ("joint", "pose")
"""``joint``: ``servoJ`` joint targets; ``pose``: ``servoL`` flange poses in the arm's base frame."""
ARM_MODELS: Final = {"gripper": "UR16e", "camera": "UR10e"}
"""Each arm's model, by its job (the names in the messages)."""


def rtde_connect(host: str, rate_hz: float) -> tuple[Any, Any]:
    """ur_rtde's control and receive interfaces of the arm at ``host`` (imported here, lazily)."""
    try:
        import rtde_control
        import rtde_receive
    except ImportError:
        raise ConfigError("robot: --robot ur needs the ur-rtde package: .venv/bin/pip install -e '.[robots]'") from None
    control = rtde_control.RTDEControlInterface(host, rate_hz)
    try:
        receive = rtde_receive.RTDEReceiveInterface(host, rate_hz)
    except BaseException:
        control.disconnect()
        raise
    return control, receive


class URRobot:
    """Both UR arms over RTDE (see the module docstring): ``hosts`` by arm (``"gripper"``,
    ``"camera"``), ``servo`` one of :data:`SERVO_MODES`."""

    name = "ur"

    def __init__(
        self,
        hosts: dict[str, str],
        *,
        servo: str = "joint",
        rate_hz: float = E_SERIES_RATE_HZ,
        lookahead_s: float = SERVO_LOOKAHEAD_S,
        gain: float = SERVO_GAIN,
        connect: Connect | None = None,
    ) -> None:
        if set(hosts) != set(ARMS) or not all(isinstance(h, str) and h.strip() for h in hosts.values()):
            raise ConfigError(f"robot: need a host for each arm ({', '.join(ARMS)}), got {hosts!r}")
        if servo not in SERVO_MODES:
            raise UnknownChoiceError("servo mode", servo, SERVO_MODES)
        lo, hi = SERVO_LOOKAHEAD_RANGE_S
        if not lo <= lookahead_s <= hi:
            raise ConfigError(f"robot: servo lookahead must be in [{lo}, {hi}] s, got {lookahead_s}")
        if not SERVO_GAIN_RANGE[0] <= gain <= SERVO_GAIN_RANGE[1]:
            raise ConfigError(
                f"robot: servo gain must be in [{SERVO_GAIN_RANGE[0]:g}, {SERVO_GAIN_RANGE[1]:g}], got {gain}"
            )
        self.hosts = dict(hosts)
        self.servo_mode = servo
        self.rate_hz = float(rate_hz)
        self.lookahead_s = float(lookahead_s)
        self.gain = float(gain)
        self.limits = UR_LIMITS
        self.control: dict[str, Any] = {}
        self.receive: dict[str, Any] = {}
        for arm in ARMS:
            try:
                self.control[arm], self.receive[arm] = (connect or rtde_connect)(self.hosts[arm], self.rate_hz)
                self.control[arm].setWatchdog(WATCHDOG_MIN_HZ)
                if servo == "pose":
                    self.control[arm].setTcp([0.0] * 6)  # servoL's poses are the flange's
            except (RuntimeError, OSError) as e:
                self.close()
                raise RobotError(f"robot: cannot connect to the {self._who(arm)}: {reason_of(e)}") from None

    def _who(self, arm: str) -> str:
        return f"{arm} arm ({ARM_MODELS[arm]} at {self.hosts[arm]})"

    # -- Robot --------------------------------------------------------------------------------------
    def state(self) -> RobotState:
        fault = self._fault()
        q = {a: np.asarray(self.receive[a].getActualQ(), dtype=np.float64) for a in ARMS}
        qd = {a: np.asarray(self.receive[a].getActualQd(), dtype=np.float64) for a in ARMS}
        return RobotState(float(self.receive["gripper"].getTimestamp()), q, qd, fault)

    def servo(self, targets: ServoTargets) -> None:
        self._check()
        dt = 1.0 / self.rate_hz
        for arm in ARMS:
            control, q = self.control[arm], targets.of(arm)
            try:
                control.kickWatchdog()
                if self.servo_mode == "joint":
                    ok = control.servoJ(q.tolist(), 0.0, 0.0, dt, self.lookahead_s, self.gain)
                else:
                    ok = control.servoL(self._flange(arm, q), 0.0, 0.0, dt, self.lookahead_s, self.gain)
            except (RuntimeError, OSError) as e:  # the connection went during the call
                self._fail(f"the {self._who(arm)} failed to take the servo command ({reason_of(e)})")
            if ok is False:
                self._fail(f"the {self._who(arm)} refused the servo command")

    def move_to(self, targets: ServoTargets) -> None:
        self._check()
        for arm in ARMS:
            if self.control[arm].moveJ(targets.of(arm).tolist(), HOME_SPEED, HOME_ACCELERATION) is False:
                self._fail(f"the {self._who(arm)} did not move to the trial's start posture")
        self._check()

    def stop(self, reason: str) -> None:
        log.warning("stopping both arms: %s", reason)
        for arm, control in self.control.items():
            try:
                if control.isConnected():
                    control.servoStop(STOP_DECELERATION)
            except (RuntimeError, OSError) as e:  # the arm cannot be told; its watchdog stops it
                log.error("could not stop the %s: %s", self._who(arm), reason_of(e))

    def close(self) -> None:
        self.stop("closing the connections")
        for interfaces in (self.control, self.receive):
            for arm, x in interfaces.items():
                try:
                    if interfaces is self.control:
                        x.stopScript()
                    x.disconnect()
                except (RuntimeError, OSError) as e:
                    log.error("closing the %s: %s", self._who(arm), reason_of(e))
        self.control, self.receive = {}, {}

    # -- faults -------------------------------------------------------------------------------------
    def _fault(self) -> str | None:
        """Why the arms must stand now (the first arm with a fault), or ``None``."""
        for arm in ARMS:
            control, receive = self.control.get(arm), self.receive.get(arm)
            if control is None or receive is None:
                return f"the {arm} arm is not connected"
            if not (control.isConnected() and receive.isConnected()):
                return f"the {self._who(arm)} lost its connection"
            if receive.isEmergencyStopped():
                return f"the {self._who(arm)} is in an emergency stop"
            if receive.isProtectiveStopped():
                return f"the {self._who(arm)} is in a protective stop"
        return None

    def _check(self) -> None:
        fault = self._fault()
        if fault is not None:
            self._fail(fault)

    def _fail(self, fault: str) -> None:
        self.stop(fault)
        raise RobotError(f"robot: {fault}; both arms stopped")

    def _flange(self, arm: str, q: np.ndarray) -> list[float]:
        """``[x, y, z, rx, ry, rz]`` (metres, rotation vector) of the flange at joints ``q``, base frame."""
        t = flange_pose(arm, q)
        return [*t[:3, 3].tolist(), *Rotation.from_matrix(t[:3, :3]).as_rotvec().tolist()]
