"""Coarse-to-fine search: it finds the best candidate of smooth scores while scoring a fraction."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.errors import ConfigError
from telecam.geometry.candidates import CandidateSet
from telecam.model.search import CoarseToFine, farthest_points

DIRS = CandidateSet().directions
PLAN = CoarseToFine(DIRS)


def _bumps(centres: np.ndarray, heights: np.ndarray, width_deg: float) -> np.ndarray:
    """Scores of every candidate: a sum of smooth bumps (von Mises) of the given angular width."""
    kappa = 1.0 / np.radians(width_deg) ** 2
    return (heights[None, :] * np.exp(kappa * (DIRS @ centres.T - 1.0))).sum(1)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 3))
def test_finds_the_best_of_smooth_scores(seed: int, bumps: int) -> None:
    """Scores as smooth as a trained model's (bumps 10 deg wide, the labels' D_T): with one mode
    the search finds its maximum; among two or three modes whose heights differ by 5-25 %, it
    finds a view scoring at least 93 % of the maximum (a near tie can go to the other mode,
    when its centre lies nearer a coarse candidate: the search's one kind of miss)."""
    rng = np.random.default_rng(seed)
    centres = DIRS[rng.choice(len(DIRS), size=bumps, replace=False)]
    heights = 1.0 + rng.uniform(0.05, 0.25) * np.arange(bumps)[::-1] + rng.uniform(0, 0.02, bumps)
    z = _bumps(centres, heights, 10.0)
    idx, scores, scored = PLAN.best(lambda i: z[i], top_k=3)
    if bumps == 1:
        assert idx[0] == int(np.argmax(z))
    assert z[idx[0]] >= 0.93 * z.max()
    assert list(scores) == sorted(scores, reverse=True) and scored < 0.4 * len(DIRS)


def test_a_full_plan_scores_everything() -> None:
    z = np.random.default_rng(0).normal(size=len(DIRS))
    full = CoarseToFine(DIRS, stride=1)
    idx, _, scored = full.best(lambda i: z[i], top_k=5)
    assert full.exhaustive and scored == len(DIRS)
    assert idx.tolist() == np.argsort(-z)[:5].tolist()


def test_the_coarse_set_is_spread_and_every_candidate_near_one() -> None:
    assert len(PLAN.coarse) == -(-len(DIRS) // 8)
    assert len(set(PLAN.coarse.tolist())) == len(PLAN.coarse)
    cover = np.degrees(np.arccos(np.clip(DIRS @ DIRS[PLAN.coarse].T, -1, 1).max(1))).max()
    assert cover < 15.0
    assert all(not set(n.tolist()) & set(PLAN.coarse.tolist()) for n in PLAN.neighbours)


def test_bad_plans_are_refused() -> None:
    with pytest.raises(ConfigError, match=r"directions must be \(N, 3\)"):
        CoarseToFine(np.zeros((4, 2)))
    with pytest.raises(ConfigError, match="need stride >= 1"):
        CoarseToFine(DIRS, stride=0)
    with pytest.raises(ConfigError, match="need 1 <= m <= 269"):
        farthest_points(DIRS, 0)
