"""Beyond the paper (its Limitations, Sec. 5): distinct alternative views, and reading a nudge.

- :func:`distinct_views`: the model scores many candidates, and its top few are usually
  neighbours of one another. Greedy non-maximum suppression by angular distance keeps the
  ranked views that are at least ``min_separation`` apart, so an operator stepping through
  alternatives sees different views, not near-duplicates.
- :func:`view_in_direction`: a manual nudge during an automatic move read as a hint of intent:
  the best-scored candidate that lies in the nudge's direction as seen from the current view.
- :func:`penalize_occlusion`: the views that would hide the target (behind the gripper, an arm,
  another cube) lose score in proportion to the share they hide, so a clear view of about the same
  score goes first.
- :func:`relative_confidence`: what a person can read of the alternatives' scores (each in
  ``[0, 1]``, often all near 0): how the model shares its confidence among them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.camera.settings import OCCLUSION_PENALTY_RANGE
from telecam.errors import ConfigError
from telecam.geometry.distance import angle_between
from telecam.geometry.reach import ViewReach, reachable_radius
from telecam.geometry.spherical import Viewpoint
from telecam.model.api import ScoredView

__all__ = [
    "SCORE_EPS",
    "distinct_views",
    "penalize_occlusion",
    "reachable_view",
    "relative_confidence",
    "tangent_direction",
    "view_in_direction",
]

SCORE_EPS = 1e-12
"""Scores are clipped into ``[SCORE_EPS, 1 - SCORE_EPS]`` before their log-odds are taken."""


def distinct_views(
    views: Sequence[ScoredView],
    min_separation: float,
    limit: int | None = None,
    admit: Callable[[ScoredView], ScoredView | None] | None = None,
) -> list[ScoredView]:
    """The best views, best first, each at least ``min_separation`` radians from every better one kept.
    ``admit``: asked of each view that would be kept, in turn (for example a robot's reach,
    :func:`reachable_view`): the view to keep in its place, or ``None`` to pass it over.

    >>> vs = [ScoredView(Viewpoint.from_degrees(50, p), np.zeros(3), s) for p, s in [(0, .9), (5, .8), (40, .7)]]
    >>> [round(v.view.degrees[1], 6) for v in distinct_views(vs, np.radians(20))]
    [0.0, 40.0]
    """
    if not np.isfinite(min_separation) or min_separation < 0:
        raise ConfigError(f"distinct views: min_separation must be finite radians >= 0, got {min_separation}")
    if limit is not None and limit < 1:
        raise ConfigError(f"distinct views: limit must be >= 1, got {limit}")
    kept: list[ScoredView] = []
    for v in sorted(views, key=lambda s: -s.score):
        if limit is not None and len(kept) >= limit:
            break
        if all(float(angle_between(v.view.direction, k.view.direction)) >= min_separation for k in kept):
            chosen = v if admit is None else admit(v)
            if chosen is not None:
                kept.append(chosen)
    return kept


def reachable_view(reach: ViewReach, target: NDArray[np.float64]) -> Callable[[ScoredView], ScoredView | None]:
    """An ``admit`` for :func:`distinct_views`: a view the camera can take about ``target`` ``(3,)``,
    at the radius of its band nearest the view's (:func:`~telecam.geometry.reach.reachable_radius`), or ``None``."""

    def admit(v: ScoredView) -> ScoredView | None:
        r = reachable_radius(reach, v.view.theta, v.view.phi, target, v.view.r)
        if r is None:
            return None
        if r == v.view.r:
            return v
        view = Viewpoint(v.view.theta, v.view.phi, r)
        return ScoredView(view, view.position(target), v.score)

    return admit


def penalize_occlusion(
    views: Sequence[ScoredView], visibility: Callable[[Viewpoint], float], penalty: float, measured: int
) -> list[ScoredView]:
    """``views`` (best first) with the first ``measured`` rescored ``score - penalty * (1 - visible)``
    (clipped to ``[0, 1]``; ``visible``, the target's share in ``[0, 1]`` that ``visibility(view)``
    says the view sees) and ranked again among themselves; the rest follow as they were.

    >>> vs = [ScoredView(Viewpoint.from_degrees(30, p), np.zeros(3), s) for p, s in [(0, .9), (40, .8), (80, .7)]]
    >>> hidden_at_0 = lambda v: 0.2 if abs(v.phi) < 1e-9 else 1.0  # the first view sees a fifth of the target
    >>> [(round(v.view.degrees[1]), round(v.score, 2)) for v in penalize_occlusion(vs, hidden_at_0, 0.5, 2)]
    [(40, 0.8), (0, 0.5), (80, 0.7)]
    """
    lo, hi = OCCLUSION_PENALTY_RANGE
    if not lo <= penalty <= hi:
        raise ConfigError(f"occlusion penalty must be in [{lo:g}, {hi:g}], got {penalty}")
    head = [
        replace(v, score=float(np.clip(v.score - penalty * (1.0 - float(visibility(v.view))), 0.0, 1.0)))
        for v in views[:measured]
    ]
    return sorted(head, key=lambda v: -v.score) + list(views[measured:])


def tangent_direction(current: Viewpoint, other: ArrayLike) -> tuple[float, float]:
    """Where the unit direction ``other`` ``(3,)`` lies as seen from ``current``, in trackpad axes.

    Returns ``(right, up)`` of the great-circle step from ``current`` towards ``other``,
    normalised (``(0, 0)`` when they coincide): right is +phi, up is -theta
    (see :mod:`telecam.camera.context`).

    >>> [round(x, 6) for x in tangent_direction(Viewpoint.from_degrees(60, 0), Viewpoint.from_degrees(40, 0).direction)]
    [0.0, 1.0]
    """
    d = current.direction
    o = np.asarray(other, dtype=np.float64)
    step = o - np.dot(o, d) * d
    right = np.array([-np.sin(current.phi), np.cos(current.phi), 0.0])
    ct, st = np.cos(current.theta), np.sin(current.theta)
    up = np.array([-ct * np.cos(current.phi), -ct * np.sin(current.phi), st])
    xy = np.array([np.dot(step, right), np.dot(step, up)])
    n = float(np.hypot(*xy))
    return (float(xy[0] / n), float(xy[1] / n)) if n > 1e-12 else (0.0, 0.0)


def view_in_direction(
    current: Viewpoint,
    candidates: Sequence[ScoredView],
    direction: ArrayLike,
    *,
    cone: float,
    min_step: float,
) -> ScoredView | None:
    """The best-scored candidate whose step from ``current`` is within ``cone`` radians of the
    trackpad ``direction`` ``(right, up)`` and at least ``min_step`` radians long; ``None`` if none.

    >>> here = Viewpoint.from_degrees(60, 0)
    >>> cands = [ScoredView(Viewpoint.from_degrees(60, p), np.zeros(3), s) for p, s in [(-30, .9), (30, .5)]]
    >>> pick = view_in_direction(here, cands, [1.0, 0.0], cone=np.radians(45), min_step=np.radians(5))
    >>> round(pick.view.degrees[1], 6)  # the better candidate lies to the left
    30.0
    """
    u = np.asarray(direction, dtype=np.float64)
    n = float(np.hypot(*u)) if u.shape == (2,) else 0.0
    if n == 0.0 or not np.isfinite(n):
        return None
    u = u / n
    best: ScoredView | None = None
    for c in candidates:
        if float(angle_between(current.direction, c.view.direction)) < min_step:
            continue
        step = np.asarray(tangent_direction(current, c.view.direction))
        if float(np.arccos(np.clip(np.dot(step, u), -1.0, 1.0))) <= cone and (best is None or c.score > best.score):
            best = c
    return best


def relative_confidence(scores: Sequence[float]) -> list[float]:
    """The softmax of the scores' log-odds: each view's share of the model's confidence among
    ``scores`` (probabilities in ``[0, 1]``, a sigmoid's), summing to 1; ``[]`` for none.

    A score ``p = sigmoid(z)`` gives back its raw score ``z``, so this is the softmax of the raw
    scores: ``0.002`` against ``0.001`` is about 2 to 1, however small both are.

    >>> [round(c, 3) for c in relative_confidence([0.002, 0.001, 0.001])]
    [0.5, 0.25, 0.25]
    >>> relative_confidence([0.3])
    [1.0]
    """
    raw = np.asarray(scores, dtype=np.float64)
    if raw.size == 0:
        return []
    if not np.all(np.isfinite(raw)):
        raise ConfigError(f"relative confidence: scores must be finite, got {list(scores)}")
    p = np.clip(raw, SCORE_EPS, 1.0 - SCORE_EPS)
    z = np.log(p) - np.log1p(-p)
    e = np.exp(z - z.max())
    return [float(x) for x in e / e.sum()]
