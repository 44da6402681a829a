"""Measured figures of the planner and the modes (``telecam camera-bench``).

Every number in ``docs/camera.md`` comes from :func:`run_bench`: the time of a 60 deg move by
the planner and by hand (the manual mode holding the trackpad), and over random pairs of
feasible views: flight times, the fastest finite-difference speed against the limit, region
violations, arrival errors, the hand-over at a re-plan, accelerations and compute times.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.camera.context import CameraContext
from telecam.camera.modes import ManualCamera
from telecam.camera.path import CameraPath
from telecam.camera.planner import PathPlanner, PlannerConfig
from telecam.camera.profiles import PROFILES
from telecam.camera.settings import ModeConfig
from telecam.geometry.distance import angle_between
from telecam.geometry.spherical import Viewpoint, deg, spherical_to_directions

__all__ = ["MOVE_60", "manual_move_time", "run_bench"]

MOVE_60 = (Viewpoint.from_degrees(55.0, -30.0), Viewpoint.from_degrees(55.0, 45.235024))
"""A 60 deg move (great-circle angle) at 55 deg zenith: 75.235 deg of azimuth."""
FD_RATE_HZ = 1000.0
"""Sampling rate of the finite-difference checks."""


def manual_move_time(start: Viewpoint, goal: Viewpoint, speed_deg_s: float, rate_hz: float = 60.0) -> float:
    """Seconds the manual mode needs to fly ``start`` to ``goal`` (same zenith) holding "E" or "W".

    A lower bound for a person with the trackpad: perfect aim, no reaction time, no overshoot.
    """
    cam = ManualCamera(config=ModeConfig(manual_speed_deg_s=speed_deg_s))
    direction = "E" if goal.phi > start.phi else "W"
    view, t, dt = start, 0.0, 1.0 / rate_hz
    origin = np.zeros(3)
    while (goal.phi - view.phi) * (1 if direction == "E" else -1) > 0 and t < 60.0:
        view = cam.update(CameraContext(t, view, origin, origin, manual=direction), dt).view
        t += dt
    return t


def _directions(path: CameraPath, dt: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    ts = np.arange(0.0, path.duration + 2 * dt, dt)
    pos, _ = path.state(ts)
    return pos, spherical_to_directions(pos[:, 0], pos[:, 1])


def _checks(path: CameraPath, goal: Viewpoint, planner: PathPlanner) -> dict[str, float]:
    dt = 1.0 / FD_RATE_HZ
    pos, d = _directions(path, dt)
    fd = angle_between(d[1:], d[:-1]) / dt
    region = planner.region
    t0, t1, p0, p1 = region.bounds_rad
    out = np.maximum.reduce([t0 - pos[:, 0], pos[:, 0] - t1, p0 - pos[:, 1], pos[:, 1] - p1, np.zeros(len(pos))])
    acc = np.gradient(np.gradient(d, dt, axis=0), dt, axis=0)
    tangential = acc - np.sum(acc * d, axis=1, keepdims=True) * d
    return {
        "speed_ratio": float(fd.max() / planner.config.max_speed) if fd.size else 0.0,
        "outside_rad": float(out.max()),
        "arrival_rad": float(angle_between(d[-1], goal.direction)),
        "accel_deg_s2": float(deg(np.linalg.norm(tangential, axis=1)[3:-3].max())) if len(d) > 8 else 0.0,
    }


def _profile_bench(planner: PathPlanner, rng: np.random.Generator, pairs: int) -> dict[str, Any]:
    region = planner.region
    move = planner.plan(*MOVE_60)
    rows: dict[str, list[float]] = {k: [] for k in ("duration", "excess", "leaves", "plan_ms", "replan_ms", "jump")}
    plan_checks: list[dict[str, float]] = []
    replan_checks: list[dict[str, float]] = []
    for _ in range(pairs):
        theta, phi = region.sample(rng, 3)
        a, b, c = (Viewpoint(float(t), float(p), planner.config.radius) for t, p in zip(theta, phi, strict=True))
        t_start = time.perf_counter()
        path = planner.plan(a, b)
        rows["plan_ms"].append(1e3 * (time.perf_counter() - t_start))
        rows["duration"].append(path.duration)
        _, d = _directions(path, 1e-2)
        length = float(np.sum(angle_between(d[1:], d[:-1])))
        geodesic = float(angle_between(a.direction, b.direction))
        rows["excess"].append(length / geodesic - 1.0 if geodesic > 1e-3 else 0.0)
        arc = [
            np.sin((1 - s) * geodesic) * a.direction + np.sin(s * geodesic) * b.direction for s in np.linspace(0, 1, 65)
        ]
        g_theta = np.arccos(np.clip(np.array(arc)[:, 2] / np.linalg.norm(arc, axis=1), -1, 1))
        rows["leaves"].append(
            float(np.any(~region.contains(g_theta, np.arctan2(np.array(arc)[:, 1], np.array(arc)[:, 0]))))
        )
        plan_checks.append(_checks(path, b, planner))
        t_switch = float(rng.uniform(0.0, path.duration))
        t_start = time.perf_counter()
        new = planner.replan(path, t_switch, c)
        rows["replan_ms"].append(1e3 * (time.perf_counter() - t_start))
        (_, v_old), (_, v_new) = path.state(t_switch), new.state(0.0)
        rows["jump"].append(float(np.max(np.abs(v_new - v_old))))
        replan_checks.append(_checks(new, c, planner))

    def worst(checks: list[dict[str, float]], key: str) -> float:
        return max(c[key] for c in checks)

    accel = [c["accel_deg_s2"] for c in replan_checks]
    return {
        "move_60_s": round(move.duration, 4),
        "move_60_peak_speed_deg_s": round(float(deg(move.speed(np.linspace(0, move.duration, 2001)).max())), 3),
        "flight_s_mean": round(float(np.mean(rows["duration"])), 4),
        "flight_s_max": round(float(np.max(rows["duration"])), 4),
        "path_excess_over_great_circle_mean": round(float(np.mean(rows["excess"])), 4),
        "path_excess_over_great_circle_max": round(float(np.max(rows["excess"])), 4),
        "great_circle_leaves_region_share": round(float(np.mean(rows["leaves"])), 4),
        "max_speed_over_limit": round(max(worst(plan_checks, "speed_ratio"), worst(replan_checks, "speed_ratio")), 5),
        "max_outside_region_rad": max(worst(plan_checks, "outside_rad"), worst(replan_checks, "outside_rad")),
        "max_arrival_error_rad": max(worst(plan_checks, "arrival_rad"), worst(replan_checks, "arrival_rad")),
        "plan_accel_deg_s2_max": round(worst(plan_checks, "accel_deg_s2"), 1),
        "replan_accel_deg_s2_median": round(float(np.median(accel)), 1),
        "replan_accel_deg_s2_max": round(float(np.max(accel)), 1),
        "replan_velocity_jump_max": float(np.max(rows["jump"])),
        "plan_ms_mean": round(float(np.mean(rows["plan_ms"])), 3),
        "replan_ms_mean": round(float(np.mean(rows["replan_ms"])), 3),
    }


def run_bench(pairs: int = 300, seed: int = 0, config: PlannerConfig | None = None) -> dict[str, Any]:
    """All figures, as a JSON-ready dict: per profile, over ``pairs`` random feasible pairs."""
    base = config if config is not None else PlannerConfig()
    manual = {f"manual_move_60_s_at_{v:g}_deg_s": round(manual_move_time(*MOVE_60, v), 4) for v in (45.0, 60.0)}
    profiles = {
        name: _profile_bench(PathPlanner(replace(base, profile=name)), np.random.default_rng(seed), pairs)
        for name in PROFILES
    }
    settings = {
        "max_speed_deg_s": base.max_speed_deg_s,
        "max_accel_deg_s2": base.max_accel_deg_s2,
        "default_profile": base.profile,
        "pairs": pairs,
        "seed": seed,
    }
    return {"settings": settings, **manual, "profiles": profiles}
