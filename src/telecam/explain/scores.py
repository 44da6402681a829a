"""What the model thinks at one request: every feasible candidate's score and the views that matter.

:func:`explain` scores every candidate of a record's state through the public predictor
(:class:`telecam.model.api.Predictor` with the full scan, :class:`~telecam.model.predictor.ViewpointPredictor`),
and names the views a picture marks: the current view (the trajectory's first row), the chosen
view (the argmax, refined off the grid as ``predict`` refines it), the operator's final view
(its last row) and the distinct alternatives the station offers (:func:`telecam.camera.alternatives.distinct_views`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from telecam.camera.alternatives import distinct_views
from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.errors import ConfigError
from telecam.geometry.distance import angle_between
from telecam.geometry.spherical import Viewpoint, directions_to_spherical, unit
from telecam.model.api import ScoredView
from telecam.model.predictor import ViewpointPredictor

__all__ = ["Explanation", "equal_area", "explain"]


def equal_area(theta: NDArray[np.float64], phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Lambert's azimuthal equal-area projection about +z (straight above the target):
    ``(theta, phi)`` radians ``(N,)`` to plane points ``(N, 2)``, the radius ``2 sin(theta / 2)``
    (0 above the target, sqrt 2 at the horizon), the angle ``phi`` from +x towards +y.

    >>> np.round(equal_area(np.array([0.0, np.pi / 2]), np.array([0.0, np.pi / 2])), 6).tolist()
    [[0.0, 0.0], [0.0, 1.414214]]
    """
    rho = 2.0 * np.sin(np.asarray(theta, dtype=np.float64) / 2.0)
    p = np.asarray(phi, dtype=np.float64)
    return np.stack([rho * np.cos(p), rho * np.sin(p)], axis=-1)


@dataclass(frozen=True, eq=False)
class Explanation:
    """One request's scores. ``theta``, ``phi`` ``(N,)`` radians and ``scores`` ``(N,)`` in
    ``[0, 1]`` of the feasible candidates; ``chosen`` the argmax's index, ``alternatives`` the
    indices of the distinct views after it (best first); ``path`` the camera's flown viewpoints
    ``(K + 1, 2)`` rows ``(theta, phi)`` radians, row 0 the current view, the last the final view;
    ``view`` ``(theta, phi)`` radians the view the predictor returns: the argmax refined off the
    grid (:meth:`ViewpointPredictor.refine <telecam.model.predictor.ViewpointPredictor.refine>`)."""

    record_id: str
    task: str
    theta: NDArray[np.float64]
    phi: NDArray[np.float64]
    scores: NDArray[np.float64]
    chosen: int
    alternatives: tuple[int, ...]
    path: NDArray[np.float64]
    view: tuple[float, float]

    def __post_init__(self) -> None:
        n = len(self.scores)
        if self.theta.shape != (n,) or self.phi.shape != (n,) or n == 0:
            raise ConfigError(f"explanation: theta, phi and scores must be (N,) alike, got {self.theta.shape}")
        if not 0 <= self.chosen < n or any(not 0 <= a < n for a in self.alternatives):
            raise ConfigError(f"explanation: chosen and alternatives must index the {n} candidates")
        if self.path.ndim != 2 or self.path.shape[1] != 2 or len(self.path) == 0:
            raise ConfigError(f"explanation: path must be (K + 1, 2), got {self.path.shape}")

    @property
    def current(self) -> Viewpoint:
        """The view when the operator asked (radius 1: only the direction is drawn)."""
        return Viewpoint(float(self.path[0, 0]), float(self.path[0, 1]), 1.0)

    @property
    def final(self) -> Viewpoint:
        """The operator's view at the final action."""
        return Viewpoint(float(self.path[-1, 0]), float(self.path[-1, 1]), 1.0)

    @property
    def chosen_view(self) -> Viewpoint:
        """The view the predictor returns (``view``)."""
        return Viewpoint(self.view[0], self.view[1], 1.0)

    @property
    def error_deg(self) -> float:
        """Degrees between the chosen view and the operator's final view."""
        return float(np.degrees(angle_between(self.chosen_view.direction, self.final.direction)))


def explain(
    predictor: ViewpointPredictor,
    seq: ControlSequence,
    *,
    alternatives: int = 3,
    min_separation_deg: float = 20.0,
    state: ManipulationState | None = None,
) -> Explanation:
    """The scores of every candidate for ``seq``'s state (or ``state``, e.g. one along the flight)
    and the views to mark; ``alternatives`` distinct views at least ``min_separation_deg`` apart
    after the chosen one, as the station offers them (0: none)."""
    if alternatives < 0:
        raise ConfigError(f"alternatives must be >= 0, got {alternatives}")
    state = ManipulationState.of(seq) if state is None else state
    scores = np.asarray(predictor.scores(state), dtype=np.float64)
    chosen = int(np.argmax(scores))
    cands = predictor.candidates
    order = np.argsort(-scores, kind="stable")
    ranked = [
        ScoredView(Viewpoint(float(cands.theta[i]), float(cands.phi[i]), 1.0), cands.directions[i], float(scores[i]))
        for i in order
    ]
    where = {id(v): int(i) for v, i in zip(ranked, order, strict=True)}
    kept = distinct_views(ranked, float(np.radians(min_separation_deg)), limit=alternatives + 1)
    alts = tuple(where[id(v)] for v in kept if where[id(v)] != chosen)[:alternatives]
    t, p, _ = directions_to_spherical(unit(seq.camera_offsets))
    path = np.stack([t, p], axis=1)
    view = predictor.refine(np.arange(len(scores)), scores, chosen)[:2]
    return Explanation(seq.id, seq.task, cands.theta.copy(), cands.phi.copy(), scores, chosen, alts, path, view)
