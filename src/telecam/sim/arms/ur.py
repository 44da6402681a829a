"""The published kinematics of the paper's two arms, the UR16e and the UR10e, and their forward
and closed-form inverse kinematics.

Sources (Universal Robots):

- *DH parameters for calculations of kinematics and dynamics* (universal-robots.com, support
  article; standard Denavit-Hartenberg, ``theta`` offsets all 0):
  UR10e ``d1 = 0.1807, a2 = -0.6127, a3 = -0.57155, d4 = 0.17415, d5 = 0.11985, d6 = 0.11655``;
  UR16e ``d1 = 0.1807, a2 = -0.4784, a3 = -0.36, d4 = 0.17415, d5 = 0.11985, d6 = 0.11655``;
  both ``alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)``, all other ``a``, ``d`` zero. Metres, radians.
- *UR10e / UR16e technical specifications* and user manuals (e-Series, 5.x): working range of
  every joint +-360 deg; maximum joint speeds base and shoulder 120 deg/s, elbow and the three
  wrists 180 deg/s (both arms). The elbow is limited to +-180 deg as in Universal Robots' ROS
  description (``ur_description/config/<arm>/joint_limits.yaml``): beyond that the forearm
  passes through the upper arm.

The DH frame 6 is the tool flange (``tool0``): its z axis points out of the flange.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError

__all__ = ["UR10E", "UR16E", "URArm", "dh_frames", "flange_pose", "inverse_kinematics"]

FloatArray = NDArray[np.float64]
_ALPHA = (np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0)
_FULL_TURN = 2 * np.pi


@dataclass(frozen=True)
class URArm:
    """One UR arm: its DH parameters (``d``, ``a``, ``alpha``, 6 each, metres and radians), joint
    position limits ``lower``/``upper`` (rad), joint speed limits ``max_speed`` (rad/s), and the
    radii of its simple link shapes (metres): ``big_radius`` (base, shoulder, elbow housings),
    ``wrist_radius``; ``shoulder_offset`` and ``forearm_offset`` place the upper arm and the
    forearm along the joint-2/3 axes (the real arm's shells are beside the DH plane, so that the
    forearm folds past the upper arm). ``mass`` kg (the manufacturer's figure)."""

    name: str
    d: tuple[float, ...]
    a: tuple[float, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    max_speed: tuple[float, ...]
    mass: float
    big_radius: float = 0.075
    upper_arm_radius: float = 0.062
    forearm_radius: float = 0.048
    wrist_radius: float = 0.046
    shoulder_offset: float = 0.176
    forearm_offset: float = 0.04
    alpha: tuple[float, ...] = _ALPHA

    def __post_init__(self) -> None:
        for field in ("d", "a", "alpha", "lower", "upper", "max_speed"):
            values = getattr(self, field)
            if len(values) != 6 or not all(np.isfinite(v) for v in values):
                raise ConfigError(f"arm {self.name!r}: {field} must be 6 finite numbers, got {values}")
        if not all(lo < hi for lo, hi in zip(self.lower, self.upper, strict=True)):
            raise ConfigError(f"arm {self.name!r}: every lower joint limit must be below its upper limit")
        if not all(s > 0 for s in self.max_speed) or not self.mass > 0:
            raise ConfigError(f"arm {self.name!r}: speeds and mass must be positive")
        if abs(self.a[0]) + abs(self.a[3]) + abs(self.a[4]) + abs(self.a[5]) + abs(self.d[1]) + abs(self.d[2]):
            raise ConfigError(f"arm {self.name!r}: not a UR geometry (a1, a4..a6, d2, d3 must be 0)")

    @property
    def reach(self) -> float:
        """Distance from the shoulder to the wrist centre, arm stretched, metres."""
        return abs(self.a[1]) + abs(self.a[2])


_SPEED = tuple(float(np.radians(v)) for v in (120, 120, 180, 180, 180, 180))
_LOWER = (-_FULL_TURN, -_FULL_TURN, -np.pi, -_FULL_TURN, -_FULL_TURN, -_FULL_TURN)
_UPPER = (_FULL_TURN, _FULL_TURN, np.pi, _FULL_TURN, _FULL_TURN, _FULL_TURN)
_E_SERIES_D = (0.1807, 0.0, 0.0, 0.17415, 0.11985, 0.11655)
"""The d parameters (m) the UR16e and UR10e share (Universal Robots' published DH tables); a differs."""

UR16E = URArm(
    "ur16e",
    d=_E_SERIES_D,
    a=(0.0, -0.4784, -0.36, 0.0, 0.0, 0.0),
    lower=_LOWER,
    upper=_UPPER,
    max_speed=_SPEED,
    mass=33.1,
)
"""The gripper's arm (paper Sec. 3.3): 900 mm reach, 16 kg payload."""
UR10E = URArm(
    "ur10e",
    d=_E_SERIES_D,
    a=(0.0, -0.6127, -0.57155, 0.0, 0.0, 0.0),
    lower=_LOWER,
    upper=_UPPER,
    max_speed=_SPEED,
    mass=33.5,
)
"""The camera's arm: 1300 mm reach, 12.5 kg payload."""


def _dh(theta: ArrayLike, d: float, a: float, alpha: float) -> FloatArray:
    """Standard DH transforms ``Rz(theta) Tz(d) Tx(a) Rx(alpha)``, shape ``(..., 4, 4)``."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    t = np.zeros((*np.shape(theta), 4, 4))
    t[..., 0, 0], t[..., 0, 1], t[..., 0, 2], t[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    t[..., 1, 0], t[..., 1, 1], t[..., 1, 2], t[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    t[..., 2, 1], t[..., 2, 2], t[..., 2, 3] = sa, ca, d
    t[..., 3, 3] = 1.0
    return t


def dh_frames(arm: URArm, q: ArrayLike) -> FloatArray:
    """The frames 1..6 of the DH chain in the arm's base frame, shape ``(..., 6, 4, 4)``, for joint
    angles ``q`` shape ``(..., 6)`` rad.

    >>> bool(np.allclose(dh_frames(UR10E, np.zeros(6))[-1][:3, 3], [-1.18425, -0.2907, 0.06085]))
    True
    """
    q = np.asarray(q, dtype=np.float64)
    if q.shape[-1:] != (6,):
        raise ConfigError(f"joint angles must have shape (..., 6), got {q.shape}")
    out = np.empty((*q.shape[:-1], 6, 4, 4))
    t = np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))
    for i in range(6):
        t = t @ _dh(q[..., i], arm.d[i], arm.a[i], arm.alpha[i])
        out[..., i, :, :] = t
    return out


def flange_pose(arm: URArm, q: ArrayLike) -> FloatArray:
    """The flange's pose in the base frame, ``(..., 4, 4)``, for joint angles ``q`` ``(..., 6)`` rad."""
    return dh_frames(arm, q)[..., -1, :, :]


def inverse_kinematics(arm: URArm, pose: ArrayLike) -> FloatArray:
    """Every joint solution ``(8, 6)`` rad that puts the flange at ``pose`` ``(4, 4)`` (base frame);
    rows without a solution are NaN. Angles come in ``(-pi, pi]``; the eight are the shoulder
    left/right, wrist up/down and elbow up/down branches (closed form, Hawkins 2013, *Analytic
    inverse kinematics for the Universal Robots UR-5/UR-10 arms*).

    >>> q = np.array([0.3, -1.2, 1.4, -0.7, 1.1, 0.2])
    >>> sols = inverse_kinematics(UR10E, flange_pose(UR10E, q))
    >>> bool(np.any(np.all(np.isclose(sols, q, atol=1e-7), axis=1)))
    True
    """
    t = np.asarray(pose, dtype=np.float64)
    if t.shape != (4, 4):
        raise ConfigError(f"a flange pose must have shape (4, 4), got {t.shape}")
    d1, d4, d5, d6 = arm.d[0], arm.d[3], arm.d[4], arm.d[5]
    a2, a3 = arm.a[1], arm.a[2]
    out = np.full((8, 6), np.nan)
    p05 = t @ np.array([0.0, 0.0, -d6, 1.0])
    rho = float(np.hypot(p05[0], p05[1]))
    if rho < abs(d4) or rho < 1e-12:
        return out
    psi = np.arctan2(p05[1], p05[0])
    phi = np.arccos(np.clip(d4 / rho, -1.0, 1.0))
    inv = np.linalg.inv(t)
    row = 0
    for s1 in (1.0, -1.0):
        q1 = psi + s1 * phi + np.pi / 2
        c1, n1 = np.cos(q1), np.sin(q1)
        c5 = (t[0, 3] * n1 - t[1, 3] * c1 - d4) / d6
        if abs(c5) > 1.0 + 1e-9:
            row += 4
            continue
        for s5 in (1.0, -1.0):
            q5 = s5 * np.arccos(np.clip(c5, -1.0, 1.0))
            s5v = np.sin(q5)
            if abs(s5v) < 1e-9:
                q6 = 0.0  # wrist singular: joints 4 and 6 are aligned; any split of the angle works
            else:
                q6 = np.arctan2((-inv[1, 0] * n1 + inv[1, 1] * c1) / s5v, (inv[0, 0] * n1 - inv[0, 1] * c1) / s5v)
            t01 = _dh(np.float64(q1), d1, 0.0, arm.alpha[0])
            t45 = _dh(np.float64(q5), d5, 0.0, arm.alpha[4])
            t56 = _dh(np.float64(q6), d6, 0.0, arm.alpha[5])
            t14 = np.linalg.inv(t01) @ t @ np.linalg.inv(t45 @ t56)
            p13 = t14 @ np.array([0.0, -d4, 0.0, 1.0]) - np.array([0.0, 0.0, 0.0, 1.0])
            n13 = float(np.hypot(p13[0], p13[1]))
            c3 = (n13 * n13 - a2 * a2 - a3 * a3) / (2 * a2 * a3)
            for s3 in (1.0, -1.0):
                if abs(c3) <= 1.0 + 1e-9:
                    q3 = s3 * np.arccos(np.clip(c3, -1.0, 1.0))
                    q2 = -np.arctan2(p13[1], -p13[0]) + np.arcsin(np.clip(a3 * np.sin(q3) / n13, -1.0, 1.0))
                    t12 = _dh(np.float64(q2), 0.0, a2, arm.alpha[1])
                    t23 = _dh(np.float64(q3), 0.0, a3, arm.alpha[2])
                    t34 = np.linalg.inv(t12 @ t23) @ t14
                    q4 = np.arctan2(t34[1, 0], t34[0, 0])
                    out[row] = [q1, q2, q3, q4, q5, q6]
                row += 1
    ok = np.isfinite(out[:, 0])
    out[ok] = np.angle(np.exp(1j * out[ok]))  # wrap into (-pi, pi]
    return out
