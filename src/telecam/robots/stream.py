"""The workplace's joint trajectory played back at the robot's rate, within the arms' limits.

The station steps its workplace at the frame rate (about 30 Hz); the controller wants a servo
command every period (500 Hz on the e-Series). :class:`ServoStream` keeps the workplace's joint
samples ``(t, q)`` and, each period, advances a playback clock by one period and gives the
joint targets there: linearly interpolated between the two samples around it, held at the
newest sample when it gets there, and never further behind the newest than :data:`MAX_LAG_S`
(after a stall it skips ahead). Every target is then limited by
:meth:`telecam.robots.limits.JointLimits.step` from the last one sent, so that a jump in the
workplace (a new trial, a camera placed at once) becomes a motion within the speed and
acceleration limits. Times are the workplace's seconds; angles rad.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Mapping
from typing import Final

import numpy as np
from numpy.typing import NDArray

from telecam.errors import CommandError, ConfigError
from telecam.robots.interface import ARMS, ServoTargets, joint_vector
from telecam.robots.limits import JointLimits

__all__ = ["MAX_LAG_S", "ServoStream"]

FloatArray = NDArray[np.float64]
MAX_LAG_S: Final = 0.1
"""Longest the playback may trail the newest sample, seconds (the session's longest step)."""


class ServoStream:
    """Joint samples in, one period's limited targets out (see the module docstring).

    ``limits``: each arm's :class:`JointLimits`; ``rate_hz``: periods per second.

    >>> from telecam.robots.limits import UR_LIMITS
    >>> s = ServoStream(UR_LIMITS, 100.0)
    >>> s.reset(0.0, {"gripper": np.zeros(6), "camera": np.zeros(6)})
    >>> s.push(0.1, {"gripper": np.full(6, 0.01), "camera": np.zeros(6)})
    >>> [round(float(s.next().gripper[0]), 4) for _ in range(3)]
    [0.001, 0.002, 0.003]
    """

    def __init__(self, limits: Mapping[str, JointLimits], rate_hz: float) -> None:
        if not (np.isfinite(rate_hz) and rate_hz > 0):
            raise ConfigError(f"servo stream: rate must be > 0 Hz, got {rate_hz}")
        if set(limits) != set(ARMS):
            raise ConfigError(f"servo stream: need the limits of the arms {', '.join(ARMS)}, got {sorted(limits)}")
        self.limits = dict(limits)
        self.dt = 1.0 / float(rate_hz)
        self._samples: deque[tuple[float, dict[str, FloatArray]]] = deque()
        self._sent: dict[str, FloatArray] = {}
        self._speed: dict[str, FloatArray] = {}
        self.playback = 0.0
        """The workplace time of the last target given, seconds."""

    @property
    def started(self) -> bool:
        return bool(self._sent)

    @property
    def newest(self) -> float:
        """The time of the newest sample, seconds."""
        if not self._samples:
            raise ConfigError("servo stream: no sample yet; reset() it at the arms' posture")
        return self._samples[-1][0]

    def reset(self, t: float, joints: Mapping[str, FloatArray]) -> None:
        """Start again at time ``t`` with the arms at rest at ``joints`` (where they are)."""
        sample = self._checked(t, joints)
        self._samples = deque([(float(t), sample)])
        self._sent = {a: q.copy() for a, q in sample.items()}
        self._speed = {a: np.zeros(6) for a in ARMS}
        self.playback = float(t)

    def push(self, t: float, joints: Mapping[str, FloatArray]) -> None:
        """Add the workplace's joints at time ``t`` seconds (later than the newest sample; a sample
        at the same time replaces it). A bad sample is refused (``CommandError``) and the stream keeps
        what it had."""
        sample = self._checked(t, joints)
        newest = self.newest
        if t < newest:
            raise CommandError(f"robot stream: sample at t={t:.4f} s is older than the newest ({newest:.4f} s)")
        if t == newest:
            self._samples.pop()
        self._samples.append((float(t), sample))

    def next(self) -> ServoTargets:
        """The targets of the next period (the playback clock moves on by one period)."""
        newest = self.newest
        self.playback = min(max(self.playback + self.dt, newest - MAX_LAG_S), newest)
        while len(self._samples) > 1 and self._samples[1][0] <= self.playback:
            self._samples.popleft()
        t0, q0 = self._samples[0]
        if len(self._samples) > 1:
            t1, q1 = self._samples[1]
            w = (self.playback - t0) / (t1 - t0)
            wanted = {a: q0[a] + w * (q1[a] - q0[a]) for a in ARMS}
        else:
            wanted = q0
        for arm in ARMS:
            self._sent[arm], self._speed[arm] = self.limits[arm].step(
                wanted[arm], self._sent[arm], self._speed[arm], self.dt
            )
        return ServoTargets(self.playback, self._sent["gripper"].copy(), self._sent["camera"].copy())

    @staticmethod
    def _checked(t: float, joints: Mapping[str, FloatArray]) -> dict[str, FloatArray]:
        if not np.isfinite(t):
            raise CommandError(f"robot stream: sample time {t} is not finite; nothing was sent")
        missing = [a for a in ARMS if a not in joints]
        if missing:
            raise CommandError(f"robot stream: sample at t={t:.3f} s lacks the {', '.join(missing)} arm")
        return {a: joint_vector(joints[a], f"robot stream at t={t:.3f} s, {a} arm") for a in ARMS}
