"""Weight swaps every N records, a broken checkpoint, the version that served each prediction."""

from __future__ import annotations

from pathlib import Path

import pytest

from telecam.data.state import ManipulationState
from telecam.errors import ConfigError
from telecam.geometry import Viewpoint
from telecam.lifecycle.serving import ServingModel, VersionedPredictor
from tests.station.station_helpers import FixedPredictor


def _predictor(theta: float) -> FixedPredictor:
    return FixedPredictor([(Viewpoint.from_degrees(theta, 0.0), 0.5)])


class Checkpoints:
    """A stand-in for the trainer's folder: ``latest`` and ``load`` as the serving model calls them."""

    def __init__(self) -> None:
        self.newest: int | None = None
        self.loads: list[int] = []
        self.broken = False

    def latest(self) -> tuple[int, Path] | None:
        return None if self.newest is None else (self.newest, Path(f"v{self.newest}"))

    def load(self, folder: Path) -> tuple[FixedPredictor, int]:
        if self.broken:
            raise ValueError("half-written")
        v = int(folder.name[1:])
        self.loads.append(v)
        return _predictor(30.0 + v), v


def test_swaps_happen_every_n_records_and_wait_for_newer_weights() -> None:
    ck = Checkpoints()
    serving = ServingModel(_predictor(30.0), 0, swap_every=5, latest=ck.latest, loader=ck.load)
    ck.newest = 1
    for _ in range(4):
        serving.recorded()
        assert serving.poll() is None  # not due before the 5th record
    serving.recorded()
    assert serving.due
    assert serving.poll() == 1 and serving.version == 1 and not serving.due
    for _ in range(5):
        serving.recorded()
    assert serving.poll() is None and serving.due  # due, but the trainer has nothing newer than v1
    ck.newest = 3
    assert serving.poll() == 3
    assert ck.loads == [1, 3] and serving.history == [(0, 0), (5, 1), (10, 3)]


def test_a_broken_checkpoint_keeps_the_old_model_serving() -> None:
    ck = Checkpoints()
    serving = ServingModel(_predictor(30.0), 0, swap_every=1, latest=ck.latest, loader=ck.load)
    ck.newest, ck.broken = 2, True
    serving.recorded()
    assert serving.poll() is None and serving.version == 0 and serving.due
    ck.broken = False
    assert serving.poll() == 2


def test_each_prediction_knows_the_version_that_served_it(make_sequence) -> None:
    ck = Checkpoints()
    serving = ServingModel(_predictor(30.0), 0, swap_every=1, latest=ck.latest, loader=ck.load)
    asker = VersionedPredictor(serving)
    state = ManipulationState.of(make_sequence())
    assert asker.last_version is None
    assert asker.predict(state)[0].view.degrees[0] == pytest.approx(30.0)
    assert asker.last_version == 0
    ck.newest = 4
    serving.recorded()
    serving.poll()
    assert asker.predict(state)[0].view.degrees[0] == pytest.approx(34.0) and asker.last_version == 4


def test_serving_model_checks_its_arguments() -> None:
    with pytest.raises(ConfigError, match="expected a Predictor"):
        ServingModel(object(), 0)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="swap_every"):
        ServingModel(_predictor(30.0), 0, swap_every=0)


def test_a_served_predictor_of_the_papers_interface_is_asked_without_a_reach(make_sequence) -> None:
    """``predict(state, top_k)`` only (no ``reach``): served as it is on the ideal camera; a predictor
    that takes a reach is handed it."""
    from telecam.model.api import ScoredView

    class Paper:
        def predict(self, state, top_k=1):  # type: ignore[no-untyped-def]
            v = Viewpoint.from_degrees(30.0, 0.0)
            return [ScoredView(v, v.position(state.target.position), 0.5)]

    state = ManipulationState.of(make_sequence())
    assert VersionedPredictor(ServingModel(Paper(), 0)).predict(state)[0].score == 0.5
    seen = []

    class Reaching(Paper):
        def predict(self, state, top_k=1, reach=None):  # type: ignore[no-untyped-def]
            seen.append(reach)
            return super().predict(state, top_k)

    marker = object()
    VersionedPredictor(ServingModel(Reaching(), 0)).predict(state, 1, reach=marker)  # type: ignore[arg-type]
    assert seen == [marker]
