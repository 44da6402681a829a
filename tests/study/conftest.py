"""Fixtures of the study tests: a predictor that needs no training, small designs."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.data.state import ManipulationState
from telecam.geometry.reach import ViewReach
from telecam.geometry.spherical import Viewpoint
from telecam.model.api import ScoredView


class FixedPredictor:
    """A stand-in model: always the same view (theta, phi degrees) about the target."""

    def __init__(self, theta_deg: float = 60.0, phi_deg: float = 20.0) -> None:
        self.view = Viewpoint.from_degrees(theta_deg, phi_deg)
        self.calls = 0

    def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]:
        self.calls += 1
        return [ScoredView(self.view, self.view.position(state.target.position), 0.9)]


@pytest.fixture
def fixed_predictor() -> FixedPredictor:
    return FixedPredictor()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)
