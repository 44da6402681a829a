"""The arms' limits and the UR controller's streaming settings, as named constants, and the one
rule that keeps a stream of joint targets within them (:meth:`JointLimits.step`).

Sources (Universal Robots): the e-Series controller runs its control loop, and takes RTDE
inputs, at 500 Hz (CB3: 125 Hz); the URScript manual's ``servoj``/``servol`` take a lookahead time
in ``[0.03, 0.2]`` s and a gain in ``[100, 2000]``; ``movej``'s default speed and acceleration are
1.05 rad/s and 1.4 rad/s^2; ur_rtde's ``servoStop`` and ``stopJ`` decelerate at 10 m/s^2 (the tool)
and 2 rad/s^2 (the leading joint) by default. The joint speed limits are the technical specifications' (120 deg/s
base and shoulder, 180 deg/s elbow and wrists: :mod:`telecam.sim.arms.ur`, written there once).
Universal Robots publish no joint acceleration limit (their ROS description sets none);
:data:`MAX_JOINT_ACCELERATION` is telecam's: above the simulated gripper arm's accelerations in
the recorded test session (about 10 rad/s^2), below the camera arm's flights (about 70 rad/s^2),
which it slows (docs/robots.md, "Measured"). Each joint is limited on its own, so while a limit
acts the arm leaves the workplace's path a little. Units: rad, rad/s, rad/s^2, seconds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError
from telecam.sim.arms.ur import UR10E, UR16E, URArm

__all__ = [
    "E_SERIES_RATE_HZ",
    "HOME_ACCELERATION",
    "HOME_POLL_S",
    "HOME_SPEED",
    "HOME_TIMEOUT_SLACK_S",
    "HOME_TOLERANCE_RAD",
    "MAX_JOINT_ACCELERATION",
    "SERVO_GAIN",
    "SERVO_GAIN_RANGE",
    "SERVO_LOOKAHEAD_RANGE_S",
    "SERVO_LOOKAHEAD_S",
    "STOP_DECELERATION",
    "STOP_JOINT_DECELERATION",
    "UR_LIMITS",
    "WATCHDOG_MIN_HZ",
    "JointLimits",
    "home_duration",
]

FloatArray = NDArray[np.float64]

E_SERIES_RATE_HZ: Final = 500.0
"""The e-Series controller's control rate, Hz: one servo command per period."""
SERVO_LOOKAHEAD_RANGE_S: Final = (0.03, 0.2)
"""The lookahead times ``servoj``/``servol`` accept, seconds."""
SERVO_LOOKAHEAD_S: Final = 0.1
"""The lookahead time streamed, seconds (smooths the stream; more lags more)."""
SERVO_GAIN_RANGE: Final = (100.0, 2000.0)
"""The proportional gains ``servoj``/``servol`` accept."""
SERVO_GAIN: Final = 300.0
"""The gain streamed (the low end: soft tracking)."""
HOME_SPEED: Final = 1.05
"""Joint speed of the blocking move to a trial's start posture (``movej``'s default), rad/s."""
HOME_ACCELERATION: Final = 1.4
"""Joint acceleration of that move (``movej``'s default), rad/s^2."""
HOME_TOLERANCE_RAD: Final = 0.01
"""Largest joint error at which an arm counts as at a start posture, rad: the stream starts from
that posture, so no servo command has to close a larger gap (telecam's)."""
HOME_POLL_S: Final = 0.02
"""Period at which both arms are checked and both watchdogs kicked while an arm moves to a start
posture, seconds (five per watchdog period, :data:`WATCHDOG_MIN_HZ`)."""
HOME_TIMEOUT_SLACK_S: Final = 2.0
"""Time a move to a start posture may take beyond :func:`home_duration`, seconds (telecam's)."""
STOP_DECELERATION: Final = 10.0
"""Deceleration of the tool when a stream stops (``servoStop``'s default in ur_rtde), m/s^2."""
STOP_JOINT_DECELERATION: Final = 2.0
"""Deceleration of the leading joint when a move to a start posture is stopped (``stopJ``'s
default in ur_rtde), rad/s^2."""
WATCHDOG_MIN_HZ: Final = 10.0
"""Least rate of commands the robot's control script waits for before it stops itself and so the
arm (ur_rtde's ``setWatchdog`` default, action "stop"), Hz: an arm that hears nothing for 0.1 s stops."""
MAX_JOINT_ACCELERATION: Final = 20.0
"""Largest joint acceleration streamed, rad/s^2 (telecam's: see the module docstring)."""


def home_duration(distance: float) -> float:
    """Seconds a ``movej`` at :data:`HOME_SPEED` and :data:`HOME_ACCELERATION` takes for a largest
    joint distance of ``distance`` rad (a trapezoidal speed profile, or a triangular one when short).

    >>> round(home_duration(1.05), 3), round(home_duration(0.0), 3)
    (1.75, 0.0)
    """
    d, v, a = abs(float(distance)), HOME_SPEED, HOME_ACCELERATION
    return d / v + v / a if d >= v * v / a else 2.0 * float(np.sqrt(d / a))


@dataclass(frozen=True)
class JointLimits:
    """One arm's joint limits: positions ``lower``/``upper`` (rad), ``max_speed`` (rad/s) and
    ``max_acceleration`` (rad/s^2), 6 each, base to flange."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    max_speed: tuple[float, ...]
    max_acceleration: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("lower", "upper", "max_speed", "max_acceleration"):
            values = getattr(self, name)
            if len(values) != 6 or not all(np.isfinite(v) for v in values):
                raise ConfigError(f"joint limits: {name} must be 6 finite numbers, got {values}")
        if not all(lo < hi for lo, hi in zip(self.lower, self.upper, strict=True)):
            raise ConfigError(
                f"joint limits: every lower limit must be below its upper, got {self.lower}, {self.upper}"
            )
        if min(self.max_speed) <= 0 or min(self.max_acceleration) <= 0:
            raise ConfigError("joint limits: speeds and accelerations must be > 0")

    @classmethod
    def of(cls, arm: URArm, max_acceleration: float = MAX_JOINT_ACCELERATION) -> JointLimits:
        """The limits of ``arm`` (its published positions and speeds) with ``max_acceleration``."""
        return cls(arm.lower, arm.upper, arm.max_speed, (float(max_acceleration),) * 6)

    def step(self, target: ArrayLike, last: ArrayLike, speed: ArrayLike, dt: float) -> tuple[FloatArray, FloatArray]:
        """The next joint angles ``(6,)`` from ``last`` (moving at ``speed`` (6,) rad/s) towards
        ``target`` after ``dt`` seconds, and their speed: within the position limits, the speed
        limits and the acceleration limits, braking in time to stop at the target.

        >>> lim = JointLimits((-1.0,) * 6, (1.0,) * 6, (2.0,) * 6, (10.0,) * 6)
        >>> q, v = lim.step([0.5] * 6, [0.0] * 6, [0.0] * 6, 0.01)
        >>> float(v[0]), round(float(q[0]), 6)
        (0.1, 0.001)
        """
        target, last = np.asarray(target, np.float64), np.asarray(last, np.float64)
        speed, vmax, amax = np.asarray(speed, np.float64), np.array(self.max_speed), np.array(self.max_acceleration)
        error = np.clip(target, self.lower, self.upper) - last
        brake = np.sqrt(2.0 * amax * np.abs(error))  # the speed from which the joint can still stop at the target
        wanted = np.clip(error / dt, -np.minimum(brake, vmax), np.minimum(brake, vmax))
        v = np.clip(wanted, speed - amax * dt, speed + amax * dt)
        v = np.clip(v, -vmax, vmax)
        return np.clip(last + v * dt, self.lower, self.upper), v


UR_LIMITS: Final = {"gripper": JointLimits.of(UR16E), "camera": JointLimits.of(UR10E)}
"""The limits of the paper's arms, by their job: the UR16e (gripper) and the UR10e (camera)."""
