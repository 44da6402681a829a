"""What every viewpoint predictor offers the rest of telecam (camera modes, station, study)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from telecam.data.state import ManipulationState
from telecam.geometry.reach import ViewReach
from telecam.geometry.spherical import Viewpoint

__all__ = ["Predictor", "ScoredView"]


@dataclass(frozen=True)
class ScoredView:
    """One predicted viewpoint, world-aligned about the target, with its score in ``[0, 1]``."""

    view: Viewpoint
    position: NDArray[np.float64]
    """Camera position in the world, shape ``(3,)``, metres."""
    score: float


@runtime_checkable
class Predictor(Protocol):
    """Scores the feasible candidates for a state and returns the best ``top_k``, best first;
    with ``reach`` (a robot's camera, :class:`~telecam.geometry.reach.ViewReach`) only views it can
    take (possibly fewer, or none)."""

    def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]: ...
