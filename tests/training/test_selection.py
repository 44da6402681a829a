"""Model selection: the held-out split, the curve, the kept epoch, early stopping; and the cv rows."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import torch

from telecam.errors import UnknownChoiceError
from telecam.model.config import ModelConfig
from telecam.operators import generate
from telecam.training.config import TrainConfig
from telecam.training.cv import cross_validate
from telecam.training.dataset import TrainingSet
from telecam.training.loop import train_model
from telecam.training.selection import MIN_VALIDATION, validation_measures, validation_split

SMALL = ModelConfig(hidden=(32, 32, 32), motion_hidden=16, motion_dim=8)


@pytest.fixture(scope="module")
def data() -> TrainingSet:
    return TrainingSet.build(generate(80, seed=5, style="novice"), SMALL, along=0)


def test_the_split_is_stratified_disjoint_and_seeded() -> None:
    rng = np.random.default_rng(0)
    task, ok = rng.integers(0, 2, 200), rng.random(200) < 0.7
    train, held = validation_split(task, ok, 0.15, seed=3)
    assert not set(train) & set(held) and len(train) + len(held) == 200
    for t in (0, 1):
        for s in (False, True):
            stratum = int(((task == t) & (ok == s)).sum())
            assert int(((task[held] == t) & (ok[held] == s)).sum()) == int(np.floor(0.15 * stratum + 0.5))
    assert np.array_equal(held, validation_split(task, ok, 0.15, seed=3)[1])
    assert not np.array_equal(held, validation_split(task, ok, 0.15, seed=4)[1])
    assert len(validation_split(task[:MIN_VALIDATION], ok[:MIN_VALIDATION], 0.15, seed=0)[1]) == 0


@pytest.mark.parametrize("select", ["loss", "error"])
def test_without_refit_the_kept_weights_are_the_best_epochs(data: TrainingSet, select: str) -> None:
    cfg = TrainConfig(epochs=6, validation=0.15, patience=0, select=select, progress=False, precision="fp32")
    result = train_model(data, SMALL, cfg)
    assert [r.epoch for r in result.curve] == list(range(1, 7))
    measures = [r.val_loss if select == "loss" else r.val_error_deg for r in result.curve]
    assert result.best_epoch == int(np.argmin(measures)) + 1
    _, held = validation_split(data.task.numpy(), data.success.numpy(), cfg.validation, cfg.seed)
    assert result.validation_sequences == len(held) and result.train_sequences == len(data) - len(held)
    got = validation_measures(result.network, data.subset(torch.from_numpy(held)))[0 if select == "loss" else 1]
    assert got == pytest.approx(min(measures), rel=1e-5)  # the returned network is the best epoch's
    info = result.info()
    assert info["best_epoch"] == result.best_epoch and len(info["curve"]) == 6 and info["precision"] == "fp32"
    assert info["refit"] is False


def test_refit_trains_on_everything_for_the_chosen_epochs(data: TrainingSet) -> None:
    """The refit is the run without a held-out split, for the chosen number of epochs."""
    cfg = TrainConfig(epochs=5, validation=0.15, patience=0, refit=True, progress=False, precision="fp32")
    result = train_model(data, SMALL, cfg)
    assert result.info()["refit"] is True and result.train_sequences == len(data)
    # bit for bit: a plain run on every sequence for the chosen epochs, on the 5-epoch schedule
    plain = _planned(data, cfg, result.best_epoch)
    assert all(
        torch.equal(a, b)
        for a, b in zip(result.network.state_dict().values(), plain.state_dict().values(), strict=True)
    )


def _planned(data: TrainingSet, cfg: TrainConfig, epochs: int) -> torch.nn.Module:
    from telecam.training.loop import _fit

    return _fit(
        data, None, SMALL, cfg, epochs=epochs, planned_epochs=cfg.epochs, precision="fp32",
        device=torch.device("cpu"), init=None, on_epoch=None, start_time=0.0, label="t",
    ).network  # fmt: skip


def test_early_stopping_and_no_split(data: TrainingSet) -> None:
    # a learning rate too small to change anything: no epoch beats the first, so it stops at the second
    cfg = TrainConfig(epochs=30, validation=0.15, patience=1, lr=1e-12, lr_final=1e-12, progress=False)
    result = train_model(data, SMALL, cfg)
    assert result.stopped_early and len(result.curve) == 2 and result.best_epoch == 1
    none = train_model(data, SMALL, replace(cfg, validation=0.0, epochs=2))
    assert none.validation_sequences == 0 and none.best_epoch == 2 and np.isnan(none.curve[0].val_loss)
    assert none.info()["refit"] is False


def test_regression_selects_on_its_own_measure(data: TrainingSet) -> None:
    result = train_model(
        data, replace(SMALL, variant="regression"), TrainConfig(epochs=3, validation=0.15, progress=False)
    )
    assert all(np.isfinite(r.val_error_deg) for r in result.curve)


def test_cv_has_the_papers_row_and_the_kept_epochs() -> None:
    seqs = generate(90, seed=1)  # 60 training sequences a fold: 9 held out
    tcfg = TrainConfig(epochs=3, validation=0.15, progress=False)
    rows = cross_validate(seqs, folds=3, variants=["contrastive-2s", "paper"], model_config=SMALL, train_config=tcfg)
    assert set(rows) == {"contrastive-2s", "paper"}
    assert all(1 <= r["best_epoch_mean"] <= 3 and r["n"] > 0 for r in rows.values())
    # two worker processes give the same table (to float32 round-off in the matmuls)
    parallel = cross_validate(seqs, folds=3, variants=["paper"], model_config=SMALL, train_config=tcfg, jobs=2)
    assert parallel["paper"]["n"] == rows["paper"]["n"]
    assert parallel["paper"]["best_epoch_mean"] == rows["paper"]["best_epoch_mean"]
    assert parallel["paper"]["mean_deg"] == pytest.approx(rows["paper"]["mean_deg"], abs=1.0)
    with pytest.raises(UnknownChoiceError, match="unknown cv row 'nope'"):
        cross_validate(seqs, folds=2, variants=["nope"])
