"""Views about the target as the frozen operators think of them: modes, the arm's reach, noise.

A view is ``(theta, phi, r)``: zenith and azimuth in radians on world-aligned axes about the
target, distance in metres (the convention of :mod:`telecam.geometry.spherical`). The arm's
reach is the project's feasible region (:data:`telecam.geometry.region.DEFAULT_REGION`, the
paper's Sec. 4.1: theta 30-80 deg, phi -50-90 deg, r 0.6 +- 0.1 m).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from telecam.geometry.distance import angle_between
from telecam.geometry.region import DEFAULT_REGION
from telecam.geometry.spherical import directions_to_spherical, spherical_to_directions, wrap_angle

__all__ = [
    "MARGIN",
    "Mode",
    "View",
    "clamp_view",
    "move_angle",
    "normalise",
    "outside_by",
    "perturb",
]

REGION = DEFAULT_REGION
MARGIN = float(np.radians(3.0))
"""Operators aim this far (radians) inside the arm's limits, so a chosen view is reachable."""
MERGE = float(np.radians(2.0))
"""Options closer than this (radians) are one mode."""
MIN_PROBABILITY = 0.03
"""Options less likely than this are not considered at all."""


@dataclass(frozen=True)
class View:
    """A camera view about the target: ``theta``, ``phi`` radians, ``r`` metres."""

    theta: float
    phi: float
    r: float

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the target to the camera, shape ``(3,)``."""
        return spherical_to_directions(self.theta, self.phi)

    @classmethod
    def of_offset(cls, offset: np.ndarray) -> View:
        """The view of a camera at ``target + offset`` (``offset`` shape ``(3,)``, metres)."""
        t, p, r = directions_to_spherical(offset)
        return cls(float(t), float(p), float(r))


@dataclass(frozen=True)
class Mode:
    """One option an operator chooses among: a view and the probability of choosing it."""

    view: View
    p: float

    def to_meta(self) -> list[float]:
        """``[theta_deg, phi_deg, probability]`` as written in a record's ``meta["modes"]``."""
        return [
            round(float(np.degrees(self.view.theta)), 4),
            round(float(np.degrees(self.view.phi)), 4),
            round(float(self.p), 6),
        ]


def outside_by(phi: float) -> float:
    """How far (radians, >= 0) the azimuth ``phi`` lies outside the arm's azimuth limits."""
    _, _, p0, p1 = REGION.bounds_rad
    p = float(wrap_angle(phi))
    if p0 <= p <= p1:
        return 0.0
    return float(min(abs(wrap_angle(p - p0)), abs(wrap_angle(p - p1))))


def clamp_view(theta: float, phi: float, r: float, margin: float = MARGIN) -> View:
    """The nearest view ``margin`` radians inside the arm's limits (and ``r`` within reach)."""
    t0, t1, p0, p1 = REGION.bounds_rad
    t = float(np.clip(theta, t0 + margin, t1 - margin))
    p = float(wrap_angle(phi))
    if not p0 + margin <= p <= p1 - margin:
        d0 = abs(float(wrap_angle(p - p0)))
        d1 = abs(float(wrap_angle(p - p1)))
        p = p0 + margin if d0 <= d1 else p1 - margin
    rr = float(REGION.clamp_radius(r))
    return View(t, p, rr)


def move_angle(a: View, b: View) -> float:
    """Angle (radians) the camera turns about the target to go from ``a`` to ``b``."""
    return float(angle_between(a.direction, b.direction))


def perturb(view: View, sigma: float, sigma_r: float, rng: np.random.Generator) -> View:
    """``view`` moved by isotropic angular noise (``sigma`` radians per tangent axis) and
    ``sigma_r`` metres in distance, then kept within the arm's limits (no margin)."""
    d = view.direction
    e_theta = np.array(
        [np.cos(view.theta) * np.cos(view.phi), np.cos(view.theta) * np.sin(view.phi), -np.sin(view.theta)]
    )
    e_phi = np.array([-np.sin(view.phi), np.cos(view.phi), 0.0])
    a, b = rng.normal(0.0, sigma, size=2)
    off = a * e_theta + b * e_phi
    size = float(np.linalg.norm(off))
    if size > 0:
        d = np.cos(size) * d + np.sin(size) * off / size
    t, p, _ = directions_to_spherical(d)
    r = view.r + float(rng.normal(0.0, sigma_r))
    return clamp_view(float(t), float(p), r, margin=0.0)


def normalise(options: Iterable[tuple[View, float]]) -> list[Mode]:
    """Modes from weighted options: options within :data:`MERGE` of each other are merged (the
    heavier one's view kept), options under :data:`MIN_PROBABILITY` dropped, the rest normalised,
    most probable first. Raises ``ValueError`` when no option has a positive weight."""
    opts = sorted(((v, float(w)) for v, w in options if w > 0), key=lambda o: -o[1])
    views: list[View] = []
    weights: list[float] = []
    for view, w in opts:
        near = [k for k, v in enumerate(views) if move_angle(v, view) < MERGE]
        if near:
            weights[near[0]] += w
        else:
            views.append(view)
            weights.append(w)
    if not views:
        raise ValueError("no option with a positive weight")
    total = sum(weights)
    kept = [k for k, w in enumerate(weights) if w / total >= MIN_PROBABILITY] or [int(np.argmax(weights))]
    total = sum(weights[k] for k in kept)
    modes = [Mode(views[k], weights[k] / total) for k in kept]
    return sorted(modes, key=lambda m: -m.p)
