"""Requests along the flight: what they are, and that they never reach a held-out or test fold."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from telecam.errors import ConfigError
from telecam.geometry import spherical_to_directions
from telecam.geometry.distance import angle_between
from telecam.model.config import ModelConfig
from telecam.operators import generate
from telecam.training.augment import MIN_FLIGHT_DEG, requests_along
from telecam.training.config import TrainConfig
from telecam.training.cv import cross_validate
from telecam.training.dataset import TrainingSet
from telecam.training.labels import D_T_DEG, contrastive_labels
from telecam.training.loop import train_model

TARGET = np.array([0.1, -0.05, 0.025])


def _flight(make_sequence, phis_deg, success=True):
    views = spherical_to_directions(np.radians([55.0] * len(phis_deg)), np.radians(phis_deg))
    traj = [[0.1 * i, *(TARGET + 0.6 * d).round(6).tolist()] for i, d in enumerate(views)]
    return make_sequence(trajectory=traj, sources=["manual"] * len(traj), success=success)


def test_requests_lie_on_the_flight_and_keep_everything_else(make_sequence) -> None:
    seq = _flight(make_sequence, list(range(0, 81, 5)))  # 80 deg of azimuth, 17 rows
    derived = requests_along(seq, 4)
    assert [r.id for r in derived] == ["seq-0@1", "seq-0@2", "seq-0@3", "seq-0@4"]
    for r in derived:
        k = len(seq.trajectory) - len(r.trajectory)
        assert np.allclose(r.trajectory[:, 1:], seq.trajectory[k:, 1:])  # the rest of the flight
        assert r.trajectory[0, 0] == 0.0 and np.allclose(np.diff(r.trajectory[:, 0]), 0.1)
        assert r.sources == seq.sources[k:]
        assert (r.task, r.success, r.meta) == (seq.task, seq.success, seq.meta)
        assert np.array_equal(r.history, seq.history) and r.gripper == seq.gripper
        assert np.allclose(r.final_offset, seq.final_offset)  # the same view answers it
    starts = [len(seq.trajectory) - len(r.trajectory) for r in derived]
    assert starts == sorted(starts) and len(set(starts)) == 4  # spread along the flight, none twice


def test_requests_are_about_the_target_wherever_it_is(make_sequence) -> None:
    """The flight is measured about the target: moving the target and the camera together changes nothing."""
    seq = _flight(make_sequence, list(range(0, 81, 5)))
    moved = _flight(make_sequence, list(range(0, 81, 5)))
    shift = np.array([0.4, -0.3, 0.0])
    traj = moved.trajectory.copy()
    traj[:, 1:] += shift
    target = {"position": (TARGET + shift).tolist(), "quaternion": [1.0, 0, 0, 0], "symmetry": 4}
    moved = make_sequence(trajectory=traj.tolist(), sources=["manual"] * len(traj), target=target)
    a, b = requests_along(seq, 6), requests_along(moved, 6)
    assert [r.id for r in a] == [r.id for r in b] and len(a) == 6
    assert all(np.allclose(x.camera_offsets, y.camera_offsets) for x, y in zip(a, b, strict=True))


def test_no_requests_from_short_flights_or_near_the_end(make_sequence) -> None:
    short = _flight(make_sequence, np.linspace(0.0, MIN_FLIGHT_DEG * 0.9 / np.sin(np.radians(55.0)), 6).tolist())
    assert requests_along(short, 9) == []
    seq = _flight(make_sequence, list(range(0, 41, 2)))
    for r in requests_along(seq, 9):
        assert np.degrees(angle_between(r.camera_offsets[0], r.final_offset)) > D_T_DEG
    assert requests_along(seq, 0) == []


@pytest.mark.parametrize("n", [-1, 1.5, True])
def test_a_bad_count_is_a_clear_error(make_sequence, n) -> None:
    with pytest.raises(ConfigError, match="integer >= 0"):
        requests_along(_flight(make_sequence, [0, 20, 40, 60]), n)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.floats(-40.0, 80.0), min_size=2, max_size=40), st.integers(0, 12), st.booleans())
def test_derived_labels_are_the_recorded_ones_seen_from_later(make_sequence, phis, n, success) -> None:
    """A derived request's positives are the recorded positives, its seen candidates a subset
    (the factory is stateless, so sharing it between examples is safe)."""
    seq = _flight(make_sequence, phis, success)
    dirs = spherical_to_directions(np.radians(np.full(60, 55.0)), np.radians(np.linspace(-50, 90, 60)))
    full = contrastive_labels(seq, dirs)
    for r in requests_along(seq, n):
        lab = contrastive_labels(r, dirs)
        assert np.array_equal(lab.target, full.target)
        assert not (lab.seen & ~full.seen).any()


def test_the_training_set_keeps_each_rows_origin() -> None:
    seqs = generate(12, seed=4)
    plain = TrainingSet.build(seqs, ModelConfig(), along=0)
    data = TrainingSet.build(seqs, ModelConfig(), along=5)
    assert len(plain) == 12 and not plain.derived.any() and plain.origin.tolist() == list(range(12))
    assert len(data) > 12 and data.derived[:12].sum() == 0 and data.derived[12:].all()
    assert torch.equal(data.recorded().state, plain.state)
    assert sorted(set(data.origin.tolist())) == list(range(12))
    part = data.from_origins(np.array([3, 7]))
    assert set(part.origin.tolist()) == {3, 7} and int((~part.derived).sum()) == 2
    assert len(data.from_origins(np.array([3, 7]), derived=False)) == 2


def test_held_out_and_test_folds_are_recorded_requests_of_their_own_sequences(monkeypatch) -> None:
    """Model selection holds out whole sequences (their derived requests go nowhere else), and cv
    tests on the test fold's recorded requests alone."""
    import telecam.training.loop as loop

    seen: list[tuple[set[int], set[int], bool]] = []
    fit = loop._fit

    def spy(data, held, *args, **kwargs):
        if held is not None:
            seen.append((set(data.origin.tolist()), set(held.origin.tolist()), bool(held.derived.any())))
        return fit(data, held, *args, **kwargs)

    monkeypatch.setattr(loop, "_fit", spy)
    seqs = generate(60, seed=5)
    data = TrainingSet.build(seqs, ModelConfig(hidden=(16,)), along=3)
    result = train_model(
        data, ModelConfig(hidden=(16,)), TrainConfig(epochs=1, validation=0.15, progress=False, seed=1)
    )
    trained, held, held_derived = seen[0]
    assert held and not (trained & held) and not held_derived
    trained_derived = int(data.from_origins(np.array(sorted(trained))).derived.sum())
    assert result.train_sequences == 60 - len(held) and result.extra["derived_requests"] == trained_derived
    assert 0 < trained_derived < int(data.derived.sum())  # the held-out sequences' derived rows are not trained

    import telecam.training.evaluate as evaluate

    tested: list[int] = []
    errors = evaluate.evaluate_network

    def count(network, config, test, precision="fp32"):
        assert not test.derived.any()
        tested.append(len(test))
        return errors(network, config, test, precision)

    monkeypatch.setattr("telecam.training.cv.evaluate_network", count)
    cross_validate(seqs, folds=3, variants=["contrastive-2s"], model_config=ModelConfig(hidden=(16,)),
                   train_config=TrainConfig(epochs=1, progress=False, along=3))  # fmt: skip
    assert sum(tested) == 60
