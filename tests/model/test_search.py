"""Coarse-to-fine search: it finds the best candidate of smooth scores while scoring a fraction."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.errors import ConfigError
from telecam.geometry.candidates import CandidateSet
from telecam.model.search import REFINE_DEG, REFINE_STEPS, CoarseToFine, farthest_points, mean_shift

DIRS = CandidateSet().directions
PLAN = CoarseToFine(DIRS)


def _bumps(centres: np.ndarray, heights: np.ndarray, width_deg: float) -> np.ndarray:
    """Scores of every candidate: a sum of smooth bumps (von Mises) of the given angular width."""
    kappa = 1.0 / np.radians(width_deg) ** 2
    return (heights[None, :] * np.exp(kappa * (DIRS @ centres.T - 1.0))).sum(1)


def _search_bumps(seed: int, bumps: int) -> tuple[np.ndarray, np.ndarray]:
    """Random bumps 10 deg wide (the labels' D_T, as smooth as a trained model's scores), two or
    three of them with heights 5-25 % apart; the scores and the search's top 3."""
    rng = np.random.default_rng(seed)
    centres = DIRS[rng.choice(len(DIRS), size=bumps, replace=False)]
    heights = 1.0 + rng.uniform(0.05, 0.25) * np.arange(bumps)[::-1] + rng.uniform(0, 0.02, bumps)
    z = _bumps(centres, heights, 10.0)
    idx, scores, scored = PLAN.best(lambda i: z[i], top_k=3)
    assert list(scores) == sorted(scores, reverse=True) and scored < 0.4 * len(DIRS)
    return z, idx


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000))
def test_finds_the_maximum_of_one_smooth_mode(seed: int) -> None:
    z, idx = _search_bumps(seed, 1)
    assert idx[0] == int(np.argmax(z))


def test_among_several_modes_it_rarely_takes_a_lower_one() -> None:
    """Among two or three modes, a near tie can go to the lower mode when its centre lies nearer
    a coarse candidate: the search's one kind of miss. Over 2000 fixed cases it scores under 93 %
    of the maximum in at most 1 % of them (measured: 0.2 % of 20 000), never under 85 %."""
    found = []
    for seed in range(1000):
        for bumps in (2, 3):
            z, idx = _search_bumps(seed, bumps)
            found.append(z[idx[0]] / z.max())
    found = np.array(found)
    assert np.mean(found < 0.93) <= 0.01 and found.min() >= 0.85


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


def test_the_refinement_window_is_a_labels_radius() -> None:
    from telecam.training.labels import D_T_DEG

    assert REFINE_DEG == D_T_DEG


def test_mean_shift_finds_the_centre_of_a_plateau_off_the_grid() -> None:
    """Scores high within D_T of views that lie between candidates (200 of them, inside the region):
    the best candidate is anywhere on the plateau (6.6 deg off on average); the mean shift's default
    2 steps land 2.3 deg from the view on average, 10 steps (converged) 1.3 deg."""
    rng = np.random.default_rng(0)
    near = (np.cos(np.radians(15.0)) <= DIRS @ DIRS.T).sum(1)
    interior = np.flatnonzero(near >= 0.9 * near.max())  # a whole plateau inside the region
    views = DIRS[rng.choice(interior, 200)] + rng.normal(0.0, 0.03, (200, 3))
    views /= np.linalg.norm(views, axis=1, keepdims=True)
    inside = np.degrees(np.arccos(np.clip(views @ DIRS.T, -1, 1))) <= REFINE_DEG
    p = np.where(inside, 0.8, 0.05) + rng.uniform(0.0, 0.05, inside.shape)
    start = DIRS[np.argmax(p, axis=1)]
    before = np.degrees(np.arccos(np.clip((start * views).sum(1), -1, 1)))
    for steps, mean, most in ((REFINE_STEPS, 3.0, 6.0), (10, 2.0, 4.0)):
        x = mean_shift(DIRS, p, start, steps=steps)
        assert np.linalg.norm(x, axis=1) == pytest.approx(np.ones(200))
        err = np.degrees(np.arccos(np.clip((x * views).sum(1), -1, 1)))
        assert err.mean() < mean and err.max() < most and before.mean() > 5.0


def test_a_predictors_best_view_is_the_refined_one(make_sequence) -> None:
    import torch

    from telecam.data.state import ManipulationState
    from telecam.model.config import ModelConfig
    from telecam.model.network import build_network
    from telecam.model.predictor import ViewpointPredictor

    cfg = ModelConfig(hidden=(32, 32, 32))
    torch.manual_seed(3)
    pred = ViewpointPredictor(build_network(cfg), cfg, precision="fp32", search="full")
    state = ManipulationState.of(make_sequence())
    z = pred.logits(state)
    sigmoid = 0.5 * (1.0 + np.tanh(0.5 * z.astype(np.float64)))
    want = cfg.region.project(mean_shift(DIRS, sigmoid[None], DIRS[[int(np.argmax(z))]]))[0]
    view = pred.predict(state, 3)
    got = (view[0].position - state.target.position) / cfg.region.radius
    assert got == pytest.approx(want, abs=1e-9) and bool(cfg.region.contains(view[0].view.theta, view[0].view.phi))
    assert view[0].score == pytest.approx(1.0 / (1.0 + np.exp(-z.max())))  # its candidate's score
    assert [v.view for v in view[1:]] == [v.view for v in pred.predict(state, 3)[1:]]  # the alternatives: candidates
