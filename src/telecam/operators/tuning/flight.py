"""Camera flights of the tuning families: from the current view to the view of the final action.

A flight is a :class:`Plan`: legs between views ``(theta_deg, phi_deg, r_m)`` (minimum-jerk in
time, straight in ``(theta, phi, r)`` with an optional sideways bow, each flown by the assist
("auto") or by hand ("manual")), then a hold at the last view while the hand settles (a
jitter of 0.2 to 2 deg that decays to zero at the final action). Every row is clamped
:data:`EDGE_DEG` inside the feasible region and ``r`` into 0.505 to 0.695 m, so rows stay in
the region once rounded to micrometres. Times are seconds from the request.

Successful flights end exactly at the given final view. Failed ones follow the paper's
Assumption 2 (Sec. 3.2.2): no view within :data:`FAIL_CLEAR_DEG` of any of the operator's
modes is passed, and the last view is at least :data:`FAIL_END_DEG` from every mode.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from telecam.geometry import DEFAULT_REGION, angle_between, spherical_to_directions
from telecam.operators.tuning.rules import view_angle
from telecam.operators.tuning.scene import minimum_jerk, sample_times

__all__ = [
    "EDGE_DEG",
    "FAIL_CLEAR_DEG",
    "FAIL_END_DEG",
    "Leg",
    "Plan",
    "View",
    "clamp_row",
    "plan_failure",
    "plan_success",
    "record_rows",
]

FloatArray = NDArray[np.float64]
View = tuple[float, float, float]
"""``(theta_deg, phi_deg, r_m)`` about the target."""

EDGE_DEG = 0.02
"""Rows are clamped this far (degrees) inside the region's edges."""
R_LIMITS_M = (0.505, 0.695)
FAIL_CLEAR_DEG = 10.0
"""A failed flight passes no closer than this (degrees) to any mode."""
FAIL_END_DEG = 15.0
"""A failed flight ends at least this far (degrees) from every mode."""
NUDGE_DEG = 12.0
"""A success whose current view is this close (degrees) to its final view is a short nudge."""


@dataclass(frozen=True)
class Leg:
    """One stretch of a flight: to ``end`` in ``duration_s`` seconds, by ``source``, bowed
    sideways by ``bump_deg`` at its middle."""

    end: View
    duration_s: float
    source: str
    bump_deg: float = 0.0


@dataclass(frozen=True)
class Plan:
    """A whole flight: ``legs`` from ``start``, then a ``hold_s`` second settle at the last view
    with jitter ``hold_deg`` (decaying to 0) made of three sines ``jitter`` rows
    ``(freq_hz, phase_theta, phase_phi)``."""

    start: View
    legs: tuple[Leg, ...]
    hold_s: float
    hold_deg: float
    hold_source: str
    jitter: tuple[tuple[float, float, float], ...]

    @property
    def duration_s(self) -> float:
        return sum(leg.duration_s for leg in self.legs) + self.hold_s

    def views(self, t: FloatArray) -> tuple[FloatArray, list[str]]:
        """Views ``(N, 3)`` (deg, deg, m) and sources at times ``t`` (seconds)."""
        t = np.asarray(t, dtype=np.float64)
        dur = np.array([leg.duration_s for leg in self.legs])
        ends = np.cumsum(dur)
        a = np.array([self.start, *(leg.end for leg in self.legs[:-1])])
        b = np.array([leg.end for leg in self.legs])
        k = np.searchsorted(ends, t, side="left")
        held = k >= len(self.legs)
        kk = np.minimum(k, len(self.legs) - 1)
        s = minimum_jerk((t - (ends[kk] - dur[kk])) / dur[kk])
        d = (b - a)[kk, :2]
        n = np.hypot(d[:, 0], d[:, 1])
        bump = np.array([leg.bump_deg for leg in self.legs])[kk] * np.sin(np.pi * s) / np.where(n > 1e-9, n, np.inf)
        out = a[kk] + s[:, None] * (b - a)[kk]
        out[:, :2] += bump[:, None] * np.column_stack([-d[:, 1], d[:, 0]])
        u = np.clip((t - ends[-1]) / max(self.hold_s, 1e-6), 0.0, 1.0)
        u = np.where(t >= ends[-1] + self.hold_s - 1e-6, 1.0, u)
        wob = sum(
            np.column_stack([np.sin(2 * np.pi * f * t + p), np.sin(2 * np.pi * f * t + q)]) for f, p, q in self.jitter
        )
        hold = b[-1] + np.column_stack([self.hold_deg * (1.0 - u)[:, None] * wob / len(self.jitter), np.zeros(len(t))])
        out = np.where(held[:, None], hold, out)
        reg, e = DEFAULT_REGION, EDGE_DEG
        out[:, 0] = np.clip(out[:, 0], reg.theta_min + e, reg.theta_max - e)
        out[:, 1] = np.clip(out[:, 1], reg.phi_min + e, reg.phi_max - e)
        out[:, 2] = np.clip(out[:, 2], *R_LIMITS_M)
        sources = [self.hold_source if h else self.legs[i].source for h, i in zip(held, kk, strict=True)]
        return out, sources


def clamp_row(v: Sequence[float]) -> View:
    """A view clamped :data:`EDGE_DEG` inside the feasible region, ``r`` into 0.505 to 0.695 m."""
    reg, e = DEFAULT_REGION, EDGE_DEG
    return (
        float(np.clip(v[0], reg.theta_min + e, reg.theta_max - e)),
        float(np.clip(v[1], reg.phi_min + e, reg.phi_max - e)),
        float(np.clip(v[2], *R_LIMITS_M)),
    )


def _lerp(a: View, b: View, f: float) -> View:
    return clamp_row([a[i] + f * (b[i] - a[i]) for i in range(3)])


def _random_view(rng: np.random.Generator) -> View:
    reg = DEFAULT_REGION
    return clamp_row([rng.uniform(reg.theta_min, reg.theta_max), rng.uniform(reg.phi_min, reg.phi_max), 0.6])


def _jitter(rng: np.random.Generator) -> tuple[tuple[float, float, float], ...]:
    out = []
    for _ in range(3):
        f = float(rng.uniform(0.5, 4.0))
        a, b = rng.uniform(0.0, 2 * np.pi, 2)
        out.append((f, float(a), float(b)))
    return tuple(out)


def _leg(rng: np.random.Generator, a: View, b: View, omega: float, source: str, bow: float = 0.1) -> Leg:
    dist = view_angle(a, b)
    return Leg(b, max(0.12, dist / omega + rng.uniform(0.05, 0.2)), source, float(rng.normal(0.0, bow * dist)))


def _dwell(rng: np.random.Generator, at: View, lo: float, hi: float) -> Leg:
    return Leg(at, float(rng.uniform(lo, hi)), "manual")


def plan_success(
    rng: np.random.Generator,
    cam: View,
    final: View,
    others: Sequence[View],
    kinds: Sequence[tuple[str, float]],
    omega_deg_s: tuple[float, float],
) -> tuple[Plan, str]:
    """A flight from ``cam`` that ends at ``final``, and its kind.

    ``kinds``: ``(kind, weight)`` among "direct" (one leg, by the assist with probability 0.6),
    "corrected" (the assist heads for another mode or a random view, is interrupted after 30
    to 85 % of the way, and the operator flies on by hand, with probability 0.4 through a
    second correction 6 to 12 deg off), "overshoot" (past ``final`` by 6 to 15 deg, then
    back) and "survey" (by hand through one or two other views, dwelling 0.2 to 0.8 s at each).
    A current view within :data:`NUDGE_DEG` is a "nudge" of 0.06 to 0.4 s. Angular speed is
    drawn in ``omega_deg_s``.
    """
    omega = float(rng.uniform(*omega_deg_s))
    hold = (float(rng.uniform(0.15, 0.9)), float(rng.uniform(0.5, 2.0)))
    if view_angle(cam, final) < NUDGE_DEG:
        legs: list[Leg] = [Leg(final, float(rng.uniform(0.06, 0.4)), "manual")]
        kind, hold = "nudge", (float(rng.uniform(0.03, 0.25)), float(rng.uniform(0.2, 0.8)))
    else:
        names = [k for k, _ in kinds]
        w = np.array([x for _, x in kinds], dtype=np.float64)
        kind = names[int(rng.choice(len(names), p=w / w.sum()))]

        def elsewhere() -> View:
            if others and rng.random() < 0.5:
                return others[int(rng.integers(len(others)))]
            return _random_view(rng)

        if kind == "direct":
            legs = [_leg(rng, cam, final, omega, "auto" if rng.random() < 0.6 else "manual")]
        elif kind == "corrected":
            cut = _lerp(cam, elsewhere(), float(rng.uniform(0.3, 0.85)))
            legs = [_leg(rng, cam, cut, omega, "auto", 0.03), _dwell(rng, cut, 0.1, 0.4)]
            if rng.random() < 0.4:
                a = rng.uniform(0, 2 * np.pi)
                off = rng.uniform(6.0, 12.0) * np.array([np.cos(a), np.sin(a)])
                near = clamp_row([final[0] + off[0], final[1] + off[1], final[2]])
                legs += [_leg(rng, cut, near, omega, "manual"), _dwell(rng, near, 0.1, 0.3)]
            legs.append(_leg(rng, legs[-1].end, final, omega, "manual"))
        elif kind == "overshoot":
            d = np.array(final[:2]) - np.array(cam[:2])
            d = d / max(float(np.hypot(*d)), 1e-9) * rng.uniform(6.0, 15.0)
            over = clamp_row([final[0] + d[0], final[1] + d[1], final[2]])
            legs = [
                _leg(rng, cam, over, omega, "auto" if rng.random() < 0.6 else "manual"),
                _dwell(rng, over, 0.05, 0.3),
            ]
            legs.append(_leg(rng, over, final, 0.6 * omega, "manual"))
        else:
            legs, at = [], cam
            for _ in range(int(rng.integers(1, 3))):
                nxt = elsewhere()
                legs += [_leg(rng, at, nxt, omega, "manual"), _dwell(rng, nxt, 0.2, 0.8)]
                at = nxt
            legs.append(_leg(rng, at, final, omega, "manual"))
    plan = Plan(cam, tuple(legs), hold[0], hold[1], "manual", _jitter(rng))
    return plan, kind


def plan_failure(
    rng: np.random.Generator,
    cam: View,
    chosen: View,
    modes: Sequence[View],
    outcome: str,
    omega_deg_s: tuple[float, float],
) -> Plan | None:
    """A failed flight from ``cam``, or ``None`` when this draw would pass a mode.

    "early": the operator acts 25 to 70 % of the way to ``chosen``; "sloppy": acts 18 to 35
    deg off ``chosen`` (in a random direction); "lost": acts at a random view at least 25 deg
    from every mode; "hesitant": barely moves (at most 2 deg) before acting.
    """
    omega = float(rng.uniform(*omega_deg_s))
    src = "auto" if rng.random() < 0.5 else "manual"
    if outcome == "early":
        end = _lerp(cam, chosen, float(rng.uniform(0.25, 0.7)))
    elif outcome == "sloppy":
        a, mag = rng.uniform(0, 2 * np.pi), rng.uniform(18.0, 35.0)
        sin_t = max(np.sin(np.radians(chosen[0])), 0.3)
        end = clamp_row(
            [chosen[0] + mag * np.cos(a), chosen[1] + mag * np.sin(a) / sin_t, chosen[2] + rng.normal(0, 0.01)]
        )
        src = "manual"
    elif outcome == "lost":
        end = clamp_row([*_random_view(rng)[:2], rng.uniform(0.55, 0.65)])
    else:
        end = clamp_row([cam[0] + rng.uniform(-2, 2), cam[1] + rng.uniform(-2, 2), cam[2]])
    least = 25.0 if outcome == "lost" else FAIL_END_DEG
    if outcome != "hesitant" and min(view_angle(end, m) for m in modes) < least:
        return None
    legs = (
        (_leg(rng, cam, end, omega, src),)
        if outcome != "hesitant"
        else (Leg(end, float(rng.uniform(0.1, 0.3)), "manual"),)
    )
    plan = Plan(cam, legs, float(rng.uniform(0.05, 0.4)), float(rng.uniform(0.3, 1.5)), "manual", _jitter(rng))
    dense, _ = plan.views(np.linspace(0.0, plan.duration_s, 300))
    if outcome != "hesitant" and _closest_deg(dense, modes) < FAIL_CLEAR_DEG:
        return None
    return plan


def _closest_deg(views: FloatArray, modes: Sequence[View]) -> float:
    """The smallest angle (degrees) from any of ``views`` ``(N, 3)`` to any of ``modes``."""
    a = spherical_to_directions(np.radians(views[:, 0]), np.radians(views[:, 1]))
    m = np.array([spherical_to_directions(np.radians(v[0]), np.radians(v[1])) for v in modes])
    return float(np.degrees(angle_between(a[:, None, :], m[None, :, :]).min()))


def record_rows(
    rng: np.random.Generator, plan: Plan, target: FloatArray, rate_hz: float, p_drop: float
) -> tuple[FloatArray, list[str]]:
    """The trajectory rows ``[t, x, y, z]`` (metres, world frame) of ``plan`` sampled at about
    ``rate_hz`` (irregular, dropped samples; 3 to 300 rows) and each row's source."""
    t = sample_times(rng, plan.duration_s, rate_hz, p_drop)
    t[-1] = round(plan.duration_s, 6)
    views, sources = plan.views(t)
    pos = target + views[:, 2:3] * spherical_to_directions(np.radians(views[:, 0]), np.radians(views[:, 1]))
    rows: FloatArray = np.column_stack([t, pos]).astype(np.float64).round(6)
    return rows, sources
