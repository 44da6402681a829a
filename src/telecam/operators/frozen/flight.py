"""Flying the camera from the current view to the final one: waypoints, timing, sampling.

A flight passes through optional waypoints (an assistant's proposal the operator then
corrects, a detour to a wrong view, an overshoot past the final view), each leg eased in and
out on the (theta, phi, r) box of the arm's reach, then hovers at the final view with a small
tremor until the final action. Rows are sampled at an irregular rate around a nominal one,
3 to 300 rows; the last row is exactly the final view.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from telecam.geometry.region import DEFAULT_REGION
from telecam.operators.frozen.views import View, clamp_view, move_angle, perturb

__all__ = ["MAX_ROWS", "MIN_ROWS", "FlightStyle", "fly", "plan"]

MIN_ROWS = 3
MAX_ROWS = 300
DEG = math.pi / 180.0


@dataclass(frozen=True)
class FlightStyle:
    """How a family flies the camera.

    ``hz``: nominal sampling rate range of the trajectory (Hz); ``speed_deg_s``: turning speed
    range of a leg (deg/s); ``p_auto``: share of flights whose first leg is an assistant's
    proposal (``sources`` "auto") that the operator corrects; ``p_detour``: share that first
    heads for a wrong view; ``p_overshoot`` and ``overshoot_deg``: share that flies past the
    final view by that much and comes back; ``dwell_s``: hover before the final action (s);
    ``tremor_deg``: the hand's jitter while hovering (deg, per axis).
    """

    hz: tuple[float, float] = (15.0, 40.0)
    speed_deg_s: tuple[float, float] = (25.0, 50.0)
    p_auto: float = 0.0
    p_detour: float = 0.0
    p_overshoot: float = 0.0
    overshoot_deg: tuple[float, float] = (8.0, 25.0)
    dwell_s: tuple[float, float] = (0.2, 0.8)
    tremor_deg: float = 0.8


def _beyond(a: View, b: View, by: float) -> View:
    """The view ``by`` radians past ``b`` on the way from ``a`` (on the theta/phi box)."""
    s = math.sin(b.theta)
    d = np.array([b.theta - a.theta, (b.phi - a.phi) * s])
    n = float(np.linalg.norm(d))
    if n < 1e-9:
        return b
    d = d / n * by
    return clamp_view(b.theta + d[0], b.phi + d[1] / max(s, 0.3), b.r, margin=0.0)


def plan(rng: np.random.Generator, start: View, final: View, style: FlightStyle) -> tuple[list[View], bool]:
    """The waypoints between ``start`` and ``final`` (both excluded), and whether the first leg
    is an assistant's proposal ("auto")."""
    points: list[View] = []
    auto = rng.random() < style.p_auto
    if auto:
        points.append(perturb(final, float(rng.uniform(12.0, 30.0)) * DEG, 0.02, rng))
    elif rng.random() < style.p_detour:
        t, p = DEFAULT_REGION.sample(rng)
        points.append(clamp_view(float(t), float(p), final.r))
    last = points[-1] if points else start
    if rng.random() < style.p_overshoot and move_angle(last, final) > 10.0 * DEG:
        points.append(_beyond(last, final, float(rng.uniform(*style.overshoot_deg)) * DEG))
    return points, auto


def _times(rng: np.random.Generator, duration: float, hz: float) -> np.ndarray:
    rows = int(np.clip(round(duration * hz) + 1, MIN_ROWS, MAX_ROWS))
    dt = rng.uniform(0.6, 1.4, size=rows - 1)
    t = np.concatenate([[0.0], np.cumsum(dt)])
    return t * (duration / t[-1])


def fly(
    rng: np.random.Generator, start: View, waypoints: list[View], final: View, style: FlightStyle, auto: bool
) -> tuple[np.ndarray, list[str]]:
    """Camera offsets from the target along the flight, rows ``[t, dx, dy, dz]`` (shape
    ``(K + 1, 4)``, seconds and metres; row 0 is ``start`` at t = 0, the last row ``final``),
    and the source of each row ("auto" on the assistant's leg, else "manual")."""
    points = [start, *waypoints, final]
    legs = []
    for a, b in itertools.pairwise(points):
        speed = float(rng.uniform(*style.speed_deg_s)) * DEG
        legs.append(max(0.15, move_angle(a, b) / speed))
    ends = np.cumsum(legs)
    arrive = float(ends[-1])
    duration = arrive + float(rng.uniform(*style.dwell_s))
    t = _times(rng, duration, float(rng.uniform(*style.hz)))
    rows = np.zeros((t.size, 4))
    rows[:, 0] = t
    sources = []
    for i, ti in enumerate(t):
        if i == t.size - 1:
            view = final
        elif ti >= arrive:
            view = perturb(final, style.tremor_deg * DEG, 0.002, rng)
        else:
            k = int(np.searchsorted(ends, ti, side="right"))
            t0 = 0.0 if k == 0 else float(ends[k - 1])
            u = (ti - t0) / legs[k]
            e = u * u * (3.0 - 2.0 * u)
            a, b = points[k], points[k + 1]
            view = View(a.theta + e * (b.theta - a.theta), a.phi + e * (b.phi - a.phi), a.r + e * (b.r - a.r))
        rows[i, 1:] = view.r * view.direction
        first_leg = ti <= float(ends[0]) and len(points) > 2
        sources.append("auto" if auto and first_leg else "manual")
    return rows, sources
