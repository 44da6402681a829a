"""The predictor under a robot's reach: only views the camera can take, at a radius it reaches."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
import torch

from telecam.data.state import ManipulationState
from telecam.geometry import Viewpoint
from telecam.model.config import ModelConfig
from telecam.model.network import build_network
from telecam.model.predictor import MAX_REACH_TESTS, ViewpointPredictor


@dataclass
class Reach:
    """Views with ``phi <= limit_deg`` only, and only at ``radius``; counts its tests."""

    limit_deg: float
    radius: float = 0.5
    radii: tuple[float, ...] = (0.5, 0.6, 0.7)
    tests: int = 0

    def reachable(self, view: Viewpoint, target: np.ndarray) -> bool:
        self.tests += 1
        return view.degrees[1] <= self.limit_deg + 1e-9 and view.r == self.radius


@pytest.fixture(scope="module")
def predictor() -> ViewpointPredictor:
    cfg = ModelConfig(hidden=(32, 32, 32))
    torch.manual_seed(3)
    return ViewpointPredictor(build_network(cfg), cfg, precision="fp32", search="full")


def test_only_reachable_views_at_a_reachable_radius(predictor: ViewpointPredictor, make_sequence) -> None:
    state = ManipulationState.of(make_sequence())
    free = predictor.predict(state, 5)
    limit = sorted(v.view.degrees[1] for v in free)[0] - 1.0  # every one of the free best five out of reach
    views = predictor.predict(state, 5, reach=Reach(limit))
    assert len(views) == 5
    for v in views:
        assert v.view.degrees[1] <= limit + 1e-9 and v.view.r == 0.5
        assert v.position == pytest.approx(v.view.position(state.target.position))
    z = predictor.logits(state)
    ok = np.degrees(predictor.candidates.phi) <= limit + 1e-9
    best = int(np.flatnonzero(ok)[np.argmax(z[ok])])  # the best reachable candidate: the first view's score
    assert views[0].score == pytest.approx(0.5 * (1.0 + np.tanh(0.5 * z[best])))


def test_a_reach_that_takes_every_view_changes_nothing(predictor: ViewpointPredictor, make_sequence) -> None:
    state = ManipulationState.of(make_sequence())
    free = predictor.predict(state, 5)
    reached = predictor.predict(state, 5, reach=Reach(180.0, radius=0.6))
    assert [v.view for v in reached] == [v.view for v in free]
    assert np.allclose([v.position for v in reached], [v.position for v in free])


def test_no_reachable_view_gives_none_after_a_bounded_search(predictor: ViewpointPredictor, make_sequence) -> None:
    reach = Reach(-360.0)
    assert predictor.predict(ManipulationState.of(make_sequence()), 3, reach=reach) == []
    assert reach.tests == MAX_REACH_TESTS * len(reach.radii)
