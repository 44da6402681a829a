"""Fixtures of the camera tests."""

from __future__ import annotations

import pytest

from telecam.geometry import Viewpoint
from tests.camera.camera_helpers import FixedPredictor


@pytest.fixture
def start_view() -> Viewpoint:
    return Viewpoint.from_degrees(60.0, 0.0)


@pytest.fixture
def predictor() -> FixedPredictor:
    """Three candidates: a best view, a near-duplicate of it (3.3 deg away), and a distinct one."""
    return FixedPredictor(
        [
            (Viewpoint.from_degrees(40.0, 60.0), 0.9),
            (Viewpoint.from_degrees(42.0, 63.0), 0.85),
            (Viewpoint.from_degrees(70.0, -30.0), 0.5),
        ]
    )
