"""The live panel's data: what the model thought at a request, sent with the ``prediction`` message.

At a request the camera mode asks the serving model for its best views; :class:`PanelFeed` then
has :func:`score_map` ask the same model, for the same state, in a thread of its own (the
session's thread and the stream do not wait for it), the score of every feasible candidate (the full scan
:func:`telecam.explain.explain` draws, :meth:`~telecam.model.predictor.ViewpointPredictor.scores`)
and places them on the sphere seen from above with explain's projection
(:func:`telecam.explain.equal_area`), with the current view and the request's distinct views
(:class:`~telecam.station.outbound.ScoreMap`, a ``scores`` message after the ``prediction``). The
page's ``panel.js`` draws it. A predictor that cannot score every candidate (one without
``scores``) gives no map.

The cost per request is one more pass of the network over every candidate (the request's own
search scores a coarse subset, docs/model.md) and the projection; ``ScoreMap.ms`` carries it, and
``telecam station-bench --panel`` measures it with the served model.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from telecam.data.state import ManipulationState
from telecam.explain import equal_area
from telecam.explain.figure import RINGS_DEG
from telecam.explain.recording import SCORE_PALETTE
from telecam.geometry.spherical import Viewpoint
from telecam.station.outbound import ScoreMap

__all__ = ["PanelFeed", "score_map", "time_score_map"]

log = logging.getLogger("telecam.station.panel")


def _point(view: Viewpoint) -> list[float]:
    x, y = equal_area(np.array([view.theta]), np.array([view.phi]))[0]
    return [round(float(x), 4), round(float(y), 4)]


def score_map(
    predictor: Any, state: ManipulationState, current: Viewpoint, views: Sequence[Viewpoint], index: int,
    request: int = 1,
) -> ScoreMap | None:  # fmt: skip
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
        request=request, x=xy[:, 0].tolist(), y=xy[:, 1].tolist(), score=np.round(s, 3).tolist(),
        current=_point(current), views=[_point(v) for v in views], index=index, rings=rings,
        palette=[list(c) for c in SCORE_PALETTE], ms=round(1e3 * (time.perf_counter() - t0), 2),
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


class PanelFeed:
    """A session's ``scores`` messages: each request's map made in a thread of its own and posted
    with ``post`` (the page keeps the newest ``request``); :meth:`moved` posts the last map again
    with the index of the alternative flown to."""

    def __init__(self, post: Callable[[dict[str, Any], str | None], None]) -> None:
        self._post = post
        self._lock = threading.Lock()
        self._requests = 0
        self._index = 0
        self._last: ScoreMap | None = None

    def request(self, last: tuple[Any, ManipulationState] | None, current: Viewpoint,
                views: Sequence[Viewpoint]) -> None:  # fmt: skip
        """A view request flew to ``views[0]`` from ``current``; ``last``: the predictor and state it asked."""
        with self._lock:
            self._requests += 1
            n, self._index, self._last = self._requests, 0, None
        if last is not None:
            threading.Thread(target=self._make, args=(n, *last, current, list(views)), daemon=True,
                             name="telecam-panel").start()  # fmt: skip

    def moved(self, index: int) -> None:
        """The camera flies to alternative ``index`` of the last request."""
        with self._lock:
            self._index = index
            last = self._last
        if last is not None:
            self._post(last.model_copy(update={"index": index}).dump(), None)

    def _make(self, n: int, predictor: Any, state: ManipulationState, current: Viewpoint,
              views: list[Viewpoint]) -> None:  # fmt: skip
        try:
            made = score_map(predictor, state, current, views, 0, n)
        except Exception:
            log.exception("live panel: the scores of request %d failed", n)
            return
        with self._lock:
            if made is None or n != self._requests:
                return  # a newer request came meanwhile
            self._last = made = made.model_copy(update={"index": self._index})
        self._post(made.dump(), None)
