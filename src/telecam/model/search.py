"""Coarse-to-fine search over the candidates: score a spread-out subset, then refine around the best.

The predictor's cost is the trunk's hidden layers per scored candidate (two 256 x 256 by default,
512 x 512 in the paper's size, where a float32 CPU without AMX has a floor of about 2 ms for all
269 feasible candidates on 2 cores). The
scores vary smoothly over the sphere (a label covers ``D_T`` = 10 deg around a view, about two
candidate spacings), so most candidates need not be scored to find the best one: the search
scores a coarse subset (one in eight, spread by farthest-point sampling, about 13 deg apart),
then every candidate near the ``refine`` best coarse ones, and ranks what it scored: about a
quarter of the work; the figures for how often it finds the full scan's best view are in docs/model.md
(``telecam bench predict`` prints them for the model it times).

The best view returned is then refined off the candidate grid (:func:`mean_shift`): a label marks
every candidate within ``D_T`` of the operator's view as good, so the scores form a plateau of about
that radius, and its centre is a better estimate of the view than its highest candidate.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError

__all__ = ["REFINE_DEG", "REFINE_STEPS", "SEARCHES", "CoarseToFine", "farthest_points", "mean_shift"]

SEARCHES = ("coarse", "full")
"""How a predictor finds its best views: ``coarse`` (:class:`CoarseToFine`) or ``full`` (every candidate)."""


REFINE_DEG = 10.0
"""The radius (degrees) of :func:`mean_shift`'s window: a positive label's, ``D_T``
(:data:`telecam.training.labels.D_T_DEG`; a test keeps the two equal)."""
REFINE_STEPS = 2
"""Mean-shift steps: on the tuning families 1 step gave nearly all of the gain, more than 2 none
(docs/model.md)."""


def mean_shift(
    directions: NDArray[np.floating],
    probability: NDArray[np.floating],
    start: NDArray[np.floating],
    radius_deg: float = REFINE_DEG,
    steps: int = REFINE_STEPS,
) -> NDArray[np.float64]:
    """From each ``start`` ``(S, 3)``, ``steps`` moves to the probability-weighted mean direction of
    the candidates ``directions`` ``(N, 3)`` within ``radius_deg`` of it (``probability`` ``(S, N)``,
    in ``[0, 1]``; a window with no weight stays put). Returns unit directions ``(S, 3)``.

    Measured on the tuning families (5-fold cv, the same models, docs/model.md): 0.9-1.8 points
    more within 10 deg than the best candidate, and a mean error 0.2-0.5 deg lower.

    >>> d = np.array([[1.0, 0, 0], [0.985, 0.174, 0], [0.985, -0.174, 0], [0, 1.0, 0]])
    >>> p = np.array([[0.9, 0.9, 0.1, 0.9]])
    >>> x = mean_shift(d, p, d[:1])  # to the middle of the two good ones, 10 deg apart
    >>> round(float(np.degrees(np.arctan2(x[0, 1], x[0, 0]))), 1)  # (the third drops out of the window)
    5.0
    """
    d = np.asarray(directions, dtype=np.float64)
    p = np.atleast_2d(np.asarray(probability, dtype=np.float64))
    x = np.atleast_2d(np.asarray(start, dtype=np.float64))
    cos_r = float(np.cos(np.radians(radius_deg)))
    window = None
    for _ in range(steps):
        now = x @ d.T >= cos_r  # (S, N)
        if window is not None and np.array_equal(now, window):
            break  # the same window: the same mean
        window = now
        m = (p * now) @ d
        norm = np.sqrt((m * m).sum(1))
        x = np.where(norm[:, None] > 1e-12, m / np.maximum(norm, 1e-12)[:, None], x)
    return x


def farthest_points(directions: NDArray[np.float64], m: int) -> NDArray[np.intp]:
    """Indices of ``m`` of the unit ``directions`` ``(N, 3)`` spread by greedy farthest-point
    sampling from index 0 (deterministic), in the order picked.

    >>> d = np.array([[1.0, 0, 0], [0.99, 0.14, 0], [0, 1.0, 0], [-1.0, 0, 0]])
    >>> farthest_points(d, 2).tolist()
    [0, 3]
    """
    n = len(directions)
    if not 1 <= m <= n:
        raise ConfigError(f"farthest points: need 1 <= m <= {n}, got {m}")
    picked = np.empty(m, dtype=np.intp)
    picked[0] = 0
    nearest = directions @ directions[0]  # the cosine to the nearest picked point
    for i in range(1, m):
        picked[i] = int(np.argmin(nearest))
        nearest = np.maximum(nearest, directions @ directions[picked[i]])
    return picked


@dataclass(frozen=True, eq=False)
class CoarseToFine:
    """The search plan over candidate ``directions`` ``(N, 3)``.

    ``stride``: about one coarse candidate per ``stride`` candidates. ``refine``: how many of the
    best coarse candidates have their neighbourhood scored. ``reach``: a neighbourhood is every
    candidate within ``reach`` times the coarse spacing (the largest angle from a candidate to
    its nearest coarse one). With fewer than ``4 * stride`` candidates, or ``stride`` 1, it scores all.

    >>> from telecam.geometry.candidates import CandidateSet
    >>> plan = CoarseToFine(CandidateSet().directions)
    >>> len(plan.coarse), len(plan.directions)
    (34, 269)
    >>> z = -np.linalg.norm(plan.directions - plan.directions[100], axis=1)  # a smooth score
    >>> int(plan.best(lambda idx: z[idx], top_k=1)[0][0])
    100
    """

    directions: NDArray[np.float64]
    stride: int = 8
    refine: int = 3
    reach: float = 1.25
    coarse: NDArray[np.intp] = field(init=False, repr=False)
    neighbours: tuple[NDArray[np.intp], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        d = np.asarray(self.directions, dtype=np.float64)
        if d.ndim != 2 or d.shape[1] != 3 or len(d) < 1:
            raise ConfigError(f"coarse-to-fine: directions must be (N, 3), got {d.shape}")
        if self.stride < 1 or self.refine < 1 or not self.reach > 0:
            raise ConfigError(
                "coarse-to-fine: need stride >= 1, refine >= 1, reach > 0; "
                f"got {self.stride}, {self.refine}, {self.reach}"
            )
        object.__setattr__(self, "directions", d)
        n = len(d)
        if self.stride == 1 or n < 4 * self.stride:
            coarse = np.arange(n, dtype=np.intp)
            neighbours: tuple[NDArray[np.intp], ...] = tuple(np.zeros(0, dtype=np.intp) for _ in range(n))
        else:
            coarse = np.sort(farthest_points(d, -(-n // self.stride)))
            cos = np.clip(d @ d[coarse].T, -1.0, 1.0)  # (N, M)
            spacing = float(np.arccos(cos.max(axis=1)).max())
            near = np.arccos(cos) <= self.reach * spacing
            near[coarse, :] = False  # the coarse ones are scored already
            neighbours = tuple(np.flatnonzero(near[:, j]) for j in range(len(coarse)))
        object.__setattr__(self, "coarse", coarse)
        object.__setattr__(self, "neighbours", neighbours)

    @property
    def exhaustive(self) -> bool:
        """Whether the coarse set is every candidate (the search is a full scan)."""
        return len(self.coarse) == len(self.directions)

    def best(
        self, score: Callable[[NDArray[np.intp]], NDArray[np.floating]], top_k: int = 1
    ) -> tuple[NDArray[np.intp], NDArray[np.float64], int]:
        """The ``top_k`` best candidates found, best first: their indices, their scores and how
        many candidates were scored. ``score(idx)`` returns the scores ``(len(idx),)`` of the
        candidates ``idx``, higher better."""
        z_coarse = np.asarray(score(self.coarse), dtype=np.float64)
        if self.exhaustive:
            idx, z = self.coarse, z_coarse
        else:
            if self.refine < len(z_coarse):
                top = np.argpartition(-z_coarse, self.refine - 1)[: self.refine]
            else:
                top = np.arange(len(z_coarse))
            extra = np.unique(np.concatenate([self.neighbours[j] for j in top]))
            idx = np.concatenate([self.coarse, extra])
            z = np.concatenate([z_coarse, np.asarray(score(extra), dtype=np.float64)]) if len(extra) else z_coarse
        k = max(1, min(int(top_k), len(idx)))
        order = np.argsort(-z, kind="stable")[:k]
        return idx[order], z[order], len(idx)
