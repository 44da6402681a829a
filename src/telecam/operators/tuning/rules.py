"""The four tuning families' rules: the views an operator chooses among in a recorded state.

A rule reads only what a record holds (:class:`telecam.data.ManipulationState`: task, target,
gripper, history, current view) and returns raw candidate views ``(theta_deg, phi_deg, weight,
radius_m)``; :func:`finish` clamps them into the feasible region, merges near-duplicates and
turns the weights into probabilities. Angles are degrees in the convention of
:mod:`telecam.geometry.spherical` (zenith from +z, azimuth from +x towards +y), lengths metres,
speeds metres per second. The package docstring (:mod:`telecam.operators.tuning`) states each
rule as a spec.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from telecam.data.state import ManipulationState
from telecam.geometry import DEFAULT_REGION, angle_between, deg, quat_to_yaw, rad
from telecam.geometry.spherical import spherical_to_directions, wrap_angle

__all__ = [
    "DEPOT_XY",
    "MARGIN_DEG",
    "MERGE_DEG",
    "RULES",
    "Mode",
    "RawMode",
    "clamp_view",
    "courier",
    "finish",
    "halves",
    "history_speed",
    "two_stage",
    "view_angle",
    "wrist",
]

RawMode = tuple[float, float, float, float]
"""``(theta_deg, phi_deg, weight >= 0, radius_m)`` before clamping and normalising."""
Mode = tuple[float, float, float, float]
"""``(theta_deg, phi_deg, probability, radius_m)``: clamped, merged, most probable first."""

MARGIN_DEG = 1.0
"""Modes are clamped this far inside the feasible region's edges (degrees)."""
MERGE_DEG = 8.0
"""Candidate views closer than this (degrees) are one mode (their weights add)."""
MIN_PROBABILITY = 0.01
"""Modes less likely than this are dropped (then the rest renormalised)."""
RADIUS_M = 0.6
"""The usual camera distance (metres); only ``two_stage`` moves off it."""
DEPOT_XY = (-0.25, -0.30)
"""World x, y (metres) of the courier's bin: cubes it picks go there, cubes it places come from there."""


def _wrap_deg(a: float) -> float:
    return float(deg(wrap_angle(rad(a))))


def _dir(theta_deg: float, phi_deg: float) -> np.ndarray:
    return spherical_to_directions(rad(theta_deg), rad(phi_deg))


def view_angle(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    """Angle (degrees) between two views given as ``(theta_deg, phi_deg, ...)``.

    >>> round(view_angle((90.0, 0.0), (90.0, 30.0)), 6)
    30.0
    """
    return float(deg(angle_between(_dir(a[0], a[1]), _dir(b[0], b[1]))))


def clamp_view(theta_deg: float, phi_deg: float, margin_deg: float = MARGIN_DEG) -> tuple[float, float, float]:
    """The nearest view inside the feasible region shrunk by ``margin_deg``, and how far
    (degrees of arc) the clamp moved it: ``(theta_deg, phi_deg, moved_deg)``.

    >>> [round(x, 3) for x in clamp_view(20.0, 120.0, margin_deg=0.0)]
    [30.0, 90.0, 15.867]
    """
    r = DEFAULT_REGION
    t = min(max(theta_deg, r.theta_min + margin_deg), r.theta_max - margin_deg)
    p = _wrap_deg(phi_deg)
    lo, hi = r.phi_min + margin_deg, r.phi_max - margin_deg
    if not lo <= p <= hi:
        p = lo if abs(_wrap_deg(p - lo)) <= abs(_wrap_deg(p - hi)) else hi
    return t, p, view_angle((theta_deg, phi_deg), (t, p))


def _clamped(theta_deg: float, phi_deg: float, weight: float, radius_m: float, soft_deg: float) -> RawMode:
    """A candidate clamped into the region, its weight scaled by ``exp(-moved / soft_deg)``."""
    t, p, moved = clamp_view(theta_deg, phi_deg)
    return t, p, weight * math.exp(-moved / soft_deg), radius_m


def finish(raw: list[RawMode]) -> list[Mode]:
    """Clamp, merge (closer than :data:`MERGE_DEG`), drop (below :data:`MIN_PROBABILITY`),
    normalise and sort (most probable first) the candidates; values rounded as stored
    (angles to 1e-3 deg, probabilities to 1e-4)."""
    kept: list[list[float]] = []
    for theta, phi, w, r in sorted(raw, key=lambda m: -m[2]):
        if w <= 0:
            continue
        t, p, _ = clamp_view(theta, phi)
        for k in kept:
            if view_angle((k[0], k[1]), (t, p)) < MERGE_DEG:
                k[2] += w
                break
        else:
            kept.append([t, p, w, r])
    total = sum(k[2] for k in kept)
    kept = [k for k in kept if k[2] / total >= MIN_PROBABILITY]
    total = sum(k[2] for k in kept)
    kept.sort(key=lambda k: (-k[2], k[0], k[1]))
    probs = [round(k[2] / total, 4) for k in kept]
    probs[0] = round(probs[0] + 1.0 - sum(probs), 4)
    return [(round(k[0], 3), round(k[1], 3), pr, k[3]) for k, pr in zip(kept, probs, strict=True)]


def _height(s: ManipulationState) -> float:
    """Gripper height above the target (metres)."""
    return float(s.gripper.position[2] - s.target.position[2])


def _misalign_deg(a_deg: float, b_deg: float) -> float:
    """|a - b| folded to a quarter turn: in ``[0, 45]`` degrees."""
    d = (a_deg - b_deg) % 90.0
    return min(d, 90.0 - d)


def wrist(s: ManipulationState) -> list[RawMode]:
    """Across the finger-closing axis, or high along it when the fingers are skewed to the faces."""
    c = float(deg(quat_to_yaw(s.gripper.quaternion)))
    h = _height(s)
    theta_x = min(max(74.0 - 100.0 * (h - 0.02), 52.0), 74.0) - (6.0 if s.task == "place" else 0.0)
    skew = _misalign_deg(c, float(deg(quat_to_yaw(s.target.quaternion))))
    along_w = 0.6 * min(1.0, skew / 30.0)
    along = min((_clamped(35.0, c + k, along_w, RADIUS_M, 15.0) for k in (0.0, 180.0)), key=lambda m: -m[2])
    return [
        _clamped(theta_x, c + 90.0, 1.0, RADIUS_M, 15.0),
        _clamped(theta_x, c - 90.0, 1.0, RADIUS_M, 15.0),
        along,
    ]


def courier(s: ManipulationState) -> list[RawMode]:
    """Side-on to the route between the target and the depot; behind a marker's arrow."""
    x, y = float(s.target.position[0]), float(s.target.position[1])
    rho = math.degrees(math.atan2(y - DEPOT_XY[1], x - DEPOT_XY[0]))
    low = min(max((0.08 - _height(s)) / 0.06, 0.0), 1.0)
    theta = (55.0 if s.task == "pick" else 62.0) + 12.0 * low
    out = [_clamped(theta, rho + k, 1.0, RADIUS_M, 15.0) for k in (90.0, -90.0)]
    if s.task == "place" and s.target.symmetry == 1:
        arrow = float(deg(quat_to_yaw(s.target.quaternion)))
        out.append(_clamped(55.0, arrow + 180.0, 1.2, RADIUS_M, 15.0))
    return out


def halves(s: ManipulationState) -> list[RawMode]:
    """From the outer side of the table half (world +y or -y) the target lies in."""
    x, y = float(s.target.position[0]), float(s.target.position[1])
    p_plus = 1.0 / (1.0 + math.exp(-y / 0.02))
    theta = min(max(48.0 + 40.0 * (x - 0.05), 38.0), 62.0) - (5.0 if s.task == "place" else 0.0)
    return [
        _clamped(theta, 62.0, 0.92 * p_plus, RADIUS_M, 15.0),
        _clamped(theta, -28.0, 0.92 * (1.0 - p_plus), RADIUS_M, 15.0),
        _clamped(66.0, 15.0, 0.08, RADIUS_M, 15.0),
    ]


def history_speed(history: np.ndarray, window_s: float = 1.5) -> float:
    """Net gripper speed (m/s) over the last ``window_s`` seconds of ``history`` rows
    ``[t, x, y, z, ...]``: displacement from the first row in the window to the last, over
    their time apart; 0 with fewer than two rows or under 0.05 s apart."""
    h = np.asarray(history, dtype=np.float64).reshape(-1, 8)
    if len(h) < 2:
        return 0.0
    w = h[h[:, 0] >= h[-1, 0] - window_s]
    dt = float(w[-1, 0] - w[0, 0])
    if len(w) < 2 or dt < 0.05:
        return 0.0
    return float(np.linalg.norm(w[-1, 1:4] - w[0, 1:4]) / dt)


def two_stage(s: ManipulationState) -> list[RawMode]:
    """A far overview while the gripper is high or fast, a close low check when low and slow."""
    z = (_height(s) - 0.10) / 0.015 + (history_speed(s.history) - 0.05) / 0.02
    p_far = 1.0 / (1.0 + math.exp(-min(max(z, -50.0), 50.0)))
    return [
        _clamped(36.0, 20.0, p_far, 0.68, 15.0),
        _clamped(74.0, -20.0 if s.task == "pick" else 55.0, 1.0 - p_far, 0.52, 15.0),
    ]


RULES: dict[str, Callable[[ManipulationState], list[RawMode]]] = {
    "wrist": wrist,
    "courier": courier,
    "halves": halves,
    "two_stage": two_stage,
}
"""Each family's rule by name."""
