"""The ``ur_rtde`` backend: the paper's UR16e (gripper) and UR10e (camera) over RTDE.

One ``rtde_control.RTDEControlInterface`` and one ``rtde_receive.RTDEReceiveInterface`` per arm
(the ``ur-rtde`` package, ``pip install 'telecam[robots]'``, imported only when a
:class:`URRobot` is made). Each period :meth:`URRobot.servo` first reads both arms' states: an arm
whose connection is gone, whose safety system stops it (:func:`safety_stop`: a protective,
safeguard or emergency stop, a violation, a fault) or whose control script no longer runs stops
*both* (the other one gets ``servoStop``; the lost one's own control script stops it when its
watchdog, :data:`~telecam.robots.limits.WATCHDOG_MIN_HZ`, hears nothing) and raises a one-line
:class:`~telecam.errors.RobotError`. Otherwise it streams the targets: ``servoJ`` (joint targets,
the default), or ``servoL`` with the flange poses the same joints put the flanges at (the
published kinematics; the TCP is set to the flange), with the period as ``time`` and the
lookahead time and gain of :mod:`telecam.robots.limits`. ``servoJ``/``servoL`` ignore their speed
and acceleration arguments; the limits are kept by the stream (:mod:`telecam.robots.stream`).

The watchdog stops an arm's control script when no command comes for 0.1 s, and ur_rtde sends
none while a blocking ``moveJ`` runs; so :meth:`URRobot.move_to` moves one arm at a time with an
asynchronous ``moveJ``, kicking both watchdogs and checking both arms meanwhile, and returns only
once the arm is within :data:`~telecam.robots.limits.HOME_TOLERANCE_RAD` of its target. A script
the watchdog stopped after :meth:`URRobot.stop` ended the streams (a session closed) is uploaded
again by the next move; one stopped otherwise (on the pendant) is a fault.

``connect`` makes the two interfaces of one arm (``connect(host, rate_hz)``): by default
ur_rtde's (:func:`rtde_connect`); the tests hand in fakes that record the calls. Nothing here has run on a robot.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Any, Final

import numpy as np
from scipy.spatial.transform import Rotation

from telecam.errors import ConfigError, RobotError, UnknownChoiceError
from telecam.robots.interface import ARMS, RobotState, ServoTargets, flange_pose, reason_of
from telecam.robots.limits import (
    E_SERIES_RATE_HZ,
    HOME_ACCELERATION,
    HOME_POLL_S,
    HOME_SPEED,
    HOME_TIMEOUT_SLACK_S,
    HOME_TOLERANCE_RAD,
    SERVO_GAIN,
    SERVO_GAIN_RANGE,
    SERVO_LOOKAHEAD_RANGE_S,
    SERVO_LOOKAHEAD_S,
    STOP_DECELERATION,
    STOP_JOINT_DECELERATION,
    UR_LIMITS,
    WATCHDOG_MIN_HZ,
    home_duration,
)

__all__ = ["ARM_MODELS", "SAFETY_STOPS", "SERVO_MODES", "Connect", "URRobot", "rtde_connect", "safety_stop"]

log = logging.getLogger("telecam.robots.ur")

Connect = Callable[[str, float], tuple[Any, Any]]
"""Makes one arm's ``(control, receive)`` interfaces, given its host and the rate, Hz."""
SERVO_MODES: Final = ("joint", "pose")
"""``joint``: ``servoJ`` joint targets; ``pose``: ``servoL`` flange poses in the arm's base frame."""
ARM_MODELS: Final = {"gripper": "UR16e", "camera": "UR10e"}
"""Each arm's model, by its job (the names in the messages)."""
SAFETY_STOPS: Final = {
    7: "in an emergency stop", 5: "in a system emergency stop", 6: "in a robot emergency stop",
    9: "in a safety fault", 8: "in a safety violation", 10: "stopped by its safety system",
    2: "in a protective stop", 4: "in a safeguard stop", 3: "in recovery mode",
}  # fmt: skip
"""The bits of RTDE's ``safety_status_bits`` (ur_rtde's ``RTDEReceiveInterface.SafetyStatus``)
that stop an arm, gravest first; bit 0 (normal mode) or bit 1 (reduced mode) lets it move."""


def safety_stop(bits: int) -> str | None:
    """Why an arm whose RTDE ``safety_status_bits`` are ``bits`` must stand, or ``None`` (it may move).

    >>> safety_stop(0b1), safety_stop(0b10101)
    (None, 'in a protective stop')
    >>> safety_stop(0)
    'in no normal or reduced safety mode (safety status bits 0x0)'
    """
    for bit, why in SAFETY_STOPS.items():
        if bits >> bit & 1:
            return why
    return None if bits & 0b11 else f"in no normal or reduced safety mode (safety status bits {bits:#x})"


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
        self._moving: str | None = None
        """The arm moving to a start posture now (a stop there is ``stopJ``), or ``None``."""
        self._stopped = False
        """:meth:`stop` ended the streams since the last move: the watchdogs stop the scripts."""
        for arm in ARMS:
            try:
                self.control[arm], self.receive[arm] = (connect or rtde_connect)(self.hosts[arm], self.rate_hz)
                self._set_up(arm)
            except (RuntimeError, OSError) as e:
                self.close()
                raise RobotError(f"robot: cannot connect to the {self._who(arm)}: {reason_of(e)}") from None

    def _who(self, arm: str) -> str:
        return f"{arm} arm ({ARM_MODELS[arm]} at {self.hosts[arm]})"

    def _set_up(self, arm: str) -> None:
        """The settings of arm ``arm``'s control script (made again with the script)."""
        self.control[arm].setWatchdog(WATCHDOG_MIN_HZ)
        if self.servo_mode == "pose":
            self.control[arm].setTcp([0.0] * 6)  # servoL's poses are the flange's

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
        self._restart_scripts()
        self._check()
        for arm in ARMS:
            q = targets.of(arm)
            self._moving = arm
            try:
                start = np.asarray(self.receive[arm].getActualQ(), dtype=np.float64)
                timeout = home_duration(float(np.abs(q - start).max())) + HOME_TIMEOUT_SLACK_S
                if self.control[arm].moveJ(q.tolist(), HOME_SPEED, HOME_ACCELERATION, True) is False:
                    self._fail(f"the {self._who(arm)} did not move to the trial's start posture")
                self._await(arm, q, time.monotonic() + timeout)
            except RobotError:
                raise  # both arms were stopped
            except (RuntimeError, OSError) as e:  # an interface failed (RobotError is a RuntimeError too)
                self._fail(f"the {self._who(arm)} failed on the way to the trial's start posture ({reason_of(e)})")
            finally:
                self._moving = None
        self._check()

    def _await(self, arm: str, q: np.ndarray, deadline: float) -> None:
        """Wait till arm ``arm``'s asynchronous move has ended at ``q``, feeding both watchdogs."""
        while True:
            for control in self.control.values():
                control.kickWatchdog()
            self._check()
            error = float(np.abs(np.asarray(self.receive[arm].getActualQ()) - q).max())
            if self.control[arm].getAsyncOperationProgress() < 0 and error <= HOME_TOLERANCE_RAD:
                return
            if time.monotonic() > deadline:
                self._fail(
                    f"the {self._who(arm)} did not reach the trial's start posture (a joint {error:.3f} rad off)"
                )
            time.sleep(HOME_POLL_S)

    def _restart_scripts(self) -> None:
        """Upload again the control scripts the watchdog stopped after :meth:`stop` ended the
        streams (a session closed); a script stopped otherwise (on the pendant) is a fault."""
        for arm in ARMS:
            control = self.control[arm]
            try:
                if not control.isConnected() or control.isProgramRunning():
                    continue
                if not self._stopped:
                    self._fail(f"the {self._who(arm)}'s control script stopped (on the pendant?)")
                log.info("uploading the control script of the %s again", self._who(arm))
                if control.reuploadScript() is False:
                    self._fail(f"the {self._who(arm)} did not take its control script again")
                self._set_up(arm)
            except RobotError:
                raise
            except (RuntimeError, OSError) as e:
                self._fail(f"the {self._who(arm)} did not take its control script again ({reason_of(e)})")
        self._stopped = False

    def stop(self, reason: str) -> None:
        self._stop_arms(reason)
        self._stopped = True

    def _stop_arms(self, reason: str) -> None:
        log.warning("stopping both arms: %s", reason)
        for arm, control in self.control.items():
            try:
                if control.isConnected():
                    if arm == self._moving:  # an asynchronous moveJ: servoStop would not end it
                        control.stopJ(STOP_JOINT_DECELERATION)
                    else:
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
            stop = safety_stop(int(receive.getSafetyStatusBits()))
            if stop is not None:
                return f"the {self._who(arm)} is {stop}"
            if not control.isProgramRunning():
                return f"the {self._who(arm)}'s control script stopped (its watchdog, or the pendant)"
        return None

    def _check(self) -> None:
        fault = self._fault()
        if fault is not None:
            self._fail(fault)

    def _fail(self, fault: str) -> None:
        self._stop_arms(fault)  # not :meth:`stop`: a fault does not license uploading a script again
        raise RobotError(f"robot: {fault}; both arms stopped")

    def _flange(self, arm: str, q: np.ndarray) -> list[float]:
        """``[x, y, z, rx, ry, rz]`` (metres, rotation vector) of the flange at joints ``q``, base frame."""
        t = flange_pose(arm, q)
        return [*t[:3, 3].tolist(), *Rotation.from_matrix(t[:3, :3]).as_rotvec().tolist()]
