"""The live panel's data: what the model thought at a request, sent with the ``prediction`` message.

At a request the camera mode asks the serving model for its best views; :func:`score_map` then
asks the same model, for the same state, the score of every feasible candidate (the full scan
:func:`telecam.explain.explain` draws, :meth:`~telecam.model.predictor.ViewpointPredictor.scores`)
and places them on the sphere seen from above with explain's projection
(:func:`telecam.explain.equal_area`), with the current view and the request's distinct views
(:class:`~telecam.station.outbound.ScoreMap`). The page's ``panel.js`` draws it. A predictor that
cannot score every candidate (one without ``scores``) gives no map.

The cost per request is one more pass of the network over every candidate (the request's own
search scores a coarse subset, docs/model.md) and the projection; ``ScoreMap.ms`` carries it, and
``telecam station-bench --panel`` measures it with the served model.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from telecam.data.state import ManipulationState
from telecam.explain import equal_area
from telecam.explain.figure import RINGS_DEG
from telecam.explain.recording import SCORE_PALETTE
from telecam.geometry.spherical import Viewpoint
from telecam.station.outbound import ScoreMap

__all__ = ["score_map", "time_score_map"]


def _point(view: Viewpoint) -> list[float]:
    x, y = equal_area(np.array([view.theta]), np.array([view.phi]))[0]
    return [round(float(x), 4), round(float(y), 4)]


def score_map(
    predictor: Any, state: ManipulationState, current: Viewpoint, views: Sequence[Viewpoint], index: int
) -> ScoreMap | None:
    """The panel's map of ``predictor``'s scores for ``state`` (see the module docstring), or
    ``None`` when the predictor cannot score every candidate."""
    scores = getattr(predictor, "scores", None)
    candidates = getattr(predictor, "candidates", None)
    if scores is None or candidates is None:
        return None
    t0 = time.perf_counter()
    s = np.asarray(scores(state), dtype=np.float64)
    xy = np.round(equal_area(candidates.theta, candidates.phi), 4)
    radii = equal_area(np.radians(RINGS_DEG), np.zeros(len(RINGS_DEG)))[:, 0]
    rings = [[float(r), round(float(rho), 4)] for r, rho in zip(RINGS_DEG, radii, strict=True)]
    return ScoreMap(
        x=xy[:, 0].tolist(), y=xy[:, 1].tolist(), score=np.round(s, 3).tolist(), current=_point(current),
        views=[_point(v) for v in views], index=index, rings=rings, palette=[list(c) for c in SCORE_PALETTE],
        ms=round(1e3 * (time.perf_counter() - t0), 2),
    )  # fmt: skip


def time_score_map(predictor: Any, states: Sequence[ManipulationState]) -> list[float]:
    """Milliseconds of :func:`score_map` for each of ``states`` (after one warm-up call)."""
    views = [Viewpoint.from_degrees(40.0, 0.0)]
    score_map(predictor, states[0], views[0], views, 0)
    out = []
    for state in states:
        t0 = time.perf_counter()
        score_map(predictor, state, views[0], views, 0)
        out.append(1e3 * (time.perf_counter() - t0))
    return out
