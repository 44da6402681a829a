"""Scenes for the tuning families: the target, the gripper at the request, the gripper's
history before it, the current view, and irregular sample times.

World frame, z up, metres, seconds; yaw in radians about +z (:mod:`telecam.geometry.rotations`).
The table top is ``z = 0``; a pick target is a 5 cm cube (centre at ``z = 0.025``, symmetry 4,
any yaw), a place target a flat marker (``z = 0``, symmetry 1 or 4). The gripper is a pure yaw
rotation (it points down, 4 degrees of freedom, as in the paper's Sec. 3.3), ``h`` = 2 to 25 cm
above the target (at least 3.5 cm when it carries a cube to a marker), up to 4 cm off it
horizontally. Every array is rounded to 6 decimals, as the format stores it, so a rule applied
to a record read back from a file sees exactly what it saw here.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from telecam.data.record import Gripper, Target
from telecam.data.state import ManipulationState
from telecam.geometry import DEFAULT_REGION, quat_from_yaw, spherical_to_directions

__all__ = [
    "CUBE_HALF_M",
    "TABLE_X",
    "TABLE_Y",
    "minimum_jerk",
    "sample_camera",
    "sample_scene",
    "sample_times",
]

FloatArray = NDArray[np.float64]
Task = Literal["pick", "place"]

TABLE_X = (-0.15, 0.25)
"""Range of target x on the table (metres)."""
TABLE_Y = (-0.25, 0.25)
"""Range of target y on the table (metres)."""
CUBE_HALF_M = 0.025
"""Half the edge of the cubes (metres)."""


def minimum_jerk(tau: FloatArray) -> FloatArray:
    """The minimum-jerk profile ``10 t^3 - 15 t^4 + 6 t^5`` of ``tau`` clipped to ``[0, 1]``.

    >>> minimum_jerk(np.array([0.0, 0.5, 1.0])).tolist()
    [0.0, 0.5, 1.0]
    """
    t = np.clip(tau, 0.0, 1.0)
    return t * t * t * (10.0 + t * (-15.0 + 6.0 * t))


def sample_times(rng: np.random.Generator, duration_s: float, rate_hz: float, p_drop: float) -> FloatArray:
    """Increasing sample times from 0 to ``duration_s`` (both kept) at about ``rate_hz``:
    3 to 300 of them, intervals jittered by 25 % (sd), interior samples dropped with
    probability ``p_drop`` (never below 3)."""
    n = int(np.clip(round(duration_s * rate_hz) + 1, 3, 300))
    gaps = np.clip(1.0 + rng.normal(0.0, 0.25, n - 1), 0.3, 2.5)
    t = np.concatenate([[0.0], np.cumsum(gaps)])
    t *= duration_s / t[-1]
    keep = np.ones(n, dtype=bool)
    keep[1:-1] = rng.random(n - 2) >= p_drop
    if keep.sum() < 3:
        keep[1] = True
    return np.round(t[keep], 6)


def _history(rng: np.random.Generator, position: FloatArray, yaw: float, *, moving_fraction: float = 0.8) -> FloatArray:
    """Gripper poses before the request, rows ``[t, x, y, z, qw, qx, qy, qz]``, ``t <= 0``.

    Empty 5 % of the time; otherwise 0.5 to 2.5 s at 10 to 90 Hz (irregular, 0 to 8 % dropped).
    The gripper moved from a start 2 to 30 cm away (up to 15 cm higher, yaw up to about 25 deg
    off) to ``position`` along a minimum-jerk profile of 0.8 to 3.5 s, coming to rest 0 to 0.6 s
    before the request; with probability ``1 - moving_fraction`` it had stopped before the
    history begins. The motion often started before the window, so the first row is moving.
    """
    if rng.random() < 0.05:
        return np.zeros((0, 8))
    span = rng.uniform(0.5, 2.5)
    rate = rng.uniform(10.0, 90.0)
    t = sample_times(rng, span, rate, rng.uniform(0.0, 0.08)) - span - rng.uniform(0.0, 1.0 / rate)
    t = np.minimum(t, 0.0)
    rest = -rng.uniform(0.0, 0.6) if rng.random() < moving_fraction else -span - rng.uniform(0.0, 1.0)
    move = rng.uniform(0.8, 3.5)
    a = rng.uniform(-np.pi, np.pi)
    reach = rng.uniform(0.02, 0.30)
    start = position + np.array([reach * np.cos(a), reach * np.sin(a), rng.uniform(0.0, 0.15)])
    start[2] = min(start[2], 0.45)
    yaw0 = yaw + rng.normal(0.0, 0.45)
    s = minimum_jerk((t - (rest - move)) / move)
    xyz = start + s[:, None] * (position - start) + rng.normal(0.0, 0.0004, (len(t), 3))
    q = quat_from_yaw(yaw0 + s * (yaw - yaw0))
    return np.round(np.column_stack([t, xyz, q]), 6)


def sample_scene(
    rng: np.random.Generator, task: Task, *, skew_wide: float = 0.3, low_fraction: float = 0.55
) -> tuple[Target, Gripper, FloatArray]:
    """A target, the gripper at the request and its history, for ``task`` ("pick"/"place").

    The gripper's yaw is the target's plus a multiple of 90 deg plus a skew: uniform in
    +-45 deg with probability ``skew_wide``, else normal with sd 8 deg. Its height above the
    target is uniform in 2 (3.5 for place) to 10 cm with probability ``low_fraction``, else in
    10 to 25 cm. Finger opening: 7 to 8.5 cm open (pick), 4.8 to 5.2 cm round a cube (place).
    """
    x, y = rng.uniform(*TABLE_X), rng.uniform(*TABLE_Y)
    t_yaw = rng.uniform(-np.pi, np.pi)
    if task == "pick":
        target = Target(np.round([x, y, CUBE_HALF_M], 6), np.round(quat_from_yaw(t_yaw), 6), 4)
        h_min, opening = 0.02, rng.uniform(0.07, 0.085)
    else:
        sym = 1 if rng.random() < 0.6 else 4
        target = Target(np.round([x, y, 0.0], 6), np.round(quat_from_yaw(t_yaw), 6), sym)
        h_min, opening = 0.035, rng.uniform(0.048, 0.052)
    h = rng.uniform(h_min, 0.10) if rng.random() < low_fraction else rng.uniform(0.10, 0.25)
    off = rng.uniform(0.0, 0.04) * np.array([np.cos(a := rng.uniform(-np.pi, np.pi)), np.sin(a)])
    position = np.array([x + off[0], y + off[1], float(target.position[2]) + h])
    skew = rng.uniform(-np.pi / 4, np.pi / 4) if rng.random() < skew_wide else rng.normal(0.0, np.radians(8.0))
    g_yaw = float(np.angle(np.exp(1j * (t_yaw + rng.integers(4) * np.pi / 2 + skew))))
    gripper = Gripper(np.round(position, 6), np.round(quat_from_yaw(g_yaw), 6), round(float(opening), 6))
    return target, gripper, _history(rng, gripper.position, g_yaw)


def sample_camera(
    rng: np.random.Generator,
    task: Task,
    target: Target,
    gripper: Gripper,
    history: FloatArray,
    near: tuple[float, float] | None = None,
) -> ManipulationState:
    """The state at the request with a current view drawn uniformly in the feasible region's
    theta and phi (``r`` 0.55 to 0.65 m), or within about 6 deg (sd per axis) of
    ``near = (theta_deg, phi_deg)``."""
    reg, m = DEFAULT_REGION, 0.05
    t0, t1, p0, p1 = reg.theta_min + m, reg.theta_max - m, reg.phi_min + m, reg.phi_max - m
    if near is None:
        theta, phi = rng.uniform(t0, t1), rng.uniform(p0, p1)
    else:
        theta = float(np.clip(near[0] + rng.normal(0.0, 6.0), t0, t1))
        phi = float(np.clip(near[1] + rng.normal(0.0, 6.0), p0, p1))
    r = rng.uniform(0.55, 0.65)
    camera = target.position + r * spherical_to_directions(np.radians(theta), np.radians(phi))
    return ManipulationState(task, target, gripper, history, np.round(camera, 6))
