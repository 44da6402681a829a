"""The layout chosen per operator on a held-out share: what takes part, what is kept, what is recorded."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.model.config import ModelConfig
from telecam.operators import generate
from telecam.training import layouts
from telecam.training.config import TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.layouts import CHOICE_SHARE, LayoutChoice, choose_layout, fit, layout_name, layout_options
from telecam.training.loop import train_model

SMALL = ModelConfig(hidden=(32, 32, 32), motion_hidden=16, motion_dim=8)
FAST = TrainConfig(epochs=1, along=0, validation=0.0, progress=False, precision="fp32")


@pytest.fixture(scope="module")
def sequences() -> list:
    return generate(100, seed=3, style="novice")


def test_the_options_are_the_config_and_the_same_with_the_world_features() -> None:
    default, world = layout_options(SMALL)
    assert "world" in default.ablate and "world" not in world.ablate
    assert replace(world, ablate=default.ablate) == default  # nothing else differs
    assert layout_options(world) == (world,) and layout_options(replace(SMALL, features="paper"))[0].features == "paper"


def test_the_choice_sees_only_the_given_sequences_and_keeps_the_lower_held_out_error(
    sequences: list, monkeypatch: pytest.MonkeyPatch
) -> None:
    sets = [(c, TrainingSet.build(sequences, c, along=2)) for c in layout_options(SMALL)]  # derived requests too
    assert all(bool(d.derived.any()) for _, d in sets)
    origins = np.flatnonzero(np.arange(100) % 5)  # a cv fold's training part: the others are its test fold
    trained_on: list[set[int]] = []

    def spy(data: TrainingSet, *args: object, **kwargs: object):  # type: ignore[no-untyped-def]
        trained_on.append(set(data.origin.tolist()))
        assert not data.derived.any()  # the choice trains on the recorded requests alone
        return train_model(data, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(layouts, "train_model", spy)
    choice, model = choose_layout(sets, origins, replace(FAST, along=2))
    assert model is not None and model.network.config == choice.config
    assert choice.how == "held-out error" and len(trained_on) == 2 and trained_on[0] == trained_on[1]
    assert trained_on[0] < set(origins.tolist())  # never the test fold; the held-out ones not either
    assert choice.held_out == len(origins) - len(trained_on[0]) == pytest.approx(CHOICE_SHARE * len(origins), abs=2)
    names = [n for n, _, _, _ in choice.scores]
    means = [m for _, m, _, _ in choice.scores]
    assert names == ["default", "world"] and choice.name == names[int(np.argmin(means))]
    assert choice.scores[0][3] == 0.0 and choice.info()["options"]["world"]["t"] == choice.scores[1][3]
    assert choice.info()["chosen"] == choice.name and set(choice.info()["options"]) == {"default", "world"}
    assert choice.name in choice.summary() and "held-out" in choice.summary()


def test_the_paired_t_says_how_sure_a_choice_is() -> None:
    rng = np.random.default_rng(0)
    first = rng.uniform(5.0, 40.0, 40)
    assert abs(layouts.paired_t(first, first - 0.5 + rng.normal(0.0, 8.0, 40))) < 2.0  # within the noise
    assert layouts.paired_t(first, first - 10.0 + rng.normal(0.0, 8.0, 40)) > 5.0
    assert layouts.paired_t(first, first + 3.0) == -np.inf and layouts.paired_t(first, first) == 0.0


def test_too_few_sequences_keep_the_given_layout(sequences: list) -> None:
    sets = [(c, TrainingSet.build(sequences[:12], c, along=0)) for c in layout_options(SMALL)]
    choice, model = choose_layout(sets, np.arange(12), FAST)
    assert model is None and choice.config == SMALL and not choice.scores
    assert choice.how == "too few sequences to choose"


def test_fit_records_the_choice_and_a_warm_start_keeps_its_layout(sequences: list) -> None:
    sequences = sequences[:60]
    result, choice = fit(sequences, SMALL, FAST)
    assert result.network.config == choice.config and result.extra["layout"]["chosen"] == choice.name
    assert result.seconds > 0 and result.train_sequences == len(sequences)  # trained again on all of them
    again, kept = fit(sequences, choice.config, FAST, init=result.network)
    assert kept.how == "given" and kept.config == choice.config and again.extra["layout"]["how"] == "given"
    _, off = fit(sequences, SMALL, replace(FAST, choose_layout=False))
    assert off.how == "given" and layout_name(off.config) == "default"


def test_an_unknown_way_of_choosing_is_refused() -> None:
    with pytest.raises(UnknownChoiceError, match="held-out error"):
        LayoutChoice(SMALL, "by hand")


def test_in_cv_the_choice_never_sees_the_test_fold(sequences: list, monkeypatch: pytest.MonkeyPatch) -> None:
    from telecam.training import cv
    from telecam.training.cv import cross_validate, fold_indices

    trained_on: list[set[int]] = []

    def spy(data: TrainingSet, *args: object, **kwargs: object):  # type: ignore[no-untyped-def]
        trained_on.append(set(data.origin.tolist()))
        return train_model(data, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(layouts, "train_model", spy)
    monkeypatch.setattr(cv, "train_model", spy)
    monkeypatch.setattr(layouts, "CHOICE_SHARE", 0.3)  # 20 of a fold's 66 held out: enough to choose in each
    result = cross_validate(sequences, folds=3, variants=["contrastive-2s"], model_config=SMALL,
                            train_config=replace(FAST, along=2))  # fmt: skip
    tests = [set(f.tolist()) for f in fold_indices(len(sequences), 3, 0)]
    assert len(trained_on) == 3 * 2 + 3 and 0 <= result["contrastive-2s"]["world_folds"] <= 3
    # in order: each fold's two trainings for the choice, then each fold's row
    owners = [0, 0, 1, 1, 2, 2, 0, 1, 2]
    for seen, k in zip(trained_on, owners, strict=True):
        assert not seen & tests[k] and len(seen) > len(sequences) // 3  # inside fold k's training part


def test_in_cv_one_choice_per_fold_serves_every_row(sequences: list, monkeypatch: pytest.MonkeyPatch) -> None:
    from telecam.training import cv

    chosen: list[str] = []
    calls = {"choice": 0, "row": 0}

    def choose(*args: object, **kwargs: object):  # type: ignore[no-untyped-def]
        calls["choice"] += 1
        choice = LayoutChoice(layout_options(SMALL)[len(chosen) % 2])  # world in the second fold only
        chosen.append(choice.name)
        return choice, None

    def count(*args: object, **kwargs: object):  # type: ignore[no-untyped-def]
        calls["row"] += 1
        return train_model(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(cv, "choose_layout", choose)
    monkeypatch.setattr(cv, "train_model", count)
    rows = ["contrastive-2s", "contrastive-0s", "regression", "paper"]
    result = cv.cross_validate(sequences, folds=2, variants=rows, model_config=SMALL, train_config=FAST)
    assert calls == {"choice": 2, "row": 2 * 4} and chosen == ["default", "world"]  # a choice per fold, not per row
    assert [result[r]["world_folds"] for r in rows] == [1, 1, 1, 0]  # the paper's inputs have no world features
    off = cv.cross_validate(sequences, folds=2, variants=rows[:1], model_config=SMALL,
                            train_config=replace(FAST, choose_layout=False))  # fmt: skip
    assert calls["choice"] == 2 and off["contrastive-2s"]["world_folds"] == 0  # no choice asked, none made


def test_only_the_default_layout_is_chosen_for_and_only_the_eligible_are_held_out(
    sequences: list, monkeypatch: pytest.MonkeyPatch
) -> None:
    by_hand = replace(SMALL, ablate=("world",))
    assert layout_options(by_hand) == (by_hand,)  # features left out by hand are kept as given
    sets = [(c, TrainingSet.build(sequences, c, along=0)) for c in layout_options(SMALL)]
    everything, records = np.arange(100), np.arange(40, 100)  # base data, then the operator's records
    trained_on: list[set[int]] = []

    def spy(data: TrainingSet, *args: object, **kwargs: object):  # type: ignore[no-untyped-def]
        trained_on.append(set(data.origin.tolist()))
        return train_model(data, *args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(layouts, "train_model", spy)
    choice, model = choose_layout(sets, everything, FAST, eligible=records)
    held = set(everything.tolist()) - trained_on[0]
    assert choice.how == "held-out error" and model is not None and len(held) == choice.held_out
    assert held <= set(records.tolist()) and set(range(40)) <= trained_on[0]  # the base data always trains


def test_a_warm_start_in_another_layout_is_refused(sequences: list) -> None:
    from telecam.model.network import build_network

    world = build_network(layout_options(SMALL)[1])
    with pytest.raises(ConfigError, match="warm start's layout \\(world\\) is not the one given \\(default\\)"):
        fit(sequences[:20], SMALL, FAST, init=world)


def test_a_worker_trains_each_row_in_the_layout_it_is_given(sequences: list) -> None:
    """What a worker process does with a fold's choice (the pool's workers run this same code)."""
    from telecam.training import cv

    configs = {r: cv.row_config(SMALL, r) for r in ("contrastive-0s", "paper")}
    threads = torch.get_num_threads()
    cv._start_worker(sequences, configs, cv.fold_indices(len(sequences), 2, 0), FAST, threads)
    try:
        assert cv._work((0, "contrastive-0s", "world"))[3] == "world"
        assert cv._work((0, "contrastive-0s", "default"))[3] == "default"
        assert cv._work((1, "paper", "world"))[3] == "default"  # the paper's inputs have no world features
        assert cv._choose(0) in ("default", "world")
    finally:
        cv._WORKER = None
