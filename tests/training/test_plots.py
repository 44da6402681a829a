"""The training curves and the evaluation plots: files written, CSV contents, refusals."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from telecam.errors import ConfigError
from telecam.operators import generate
from telecam.training.loop import EpochRecord
from telecam.training.plots import CURVE_COLUMNS, evaluation_labels, write_evaluation_plots, write_training_curves

PNG = b"\x89PNG\r\n\x1a\n"


def test_training_curves_csv_and_png(tmp_path) -> None:
    curve = [EpochRecord(e, 1.0 / e, 1.2 / e, 30.0 - e, 0.5 * e) for e in range(1, 6)]
    curve += [EpochRecord(e, 0.9 / e, math.nan, math.nan, 3 + 0.5 * e, run="refit") for e in range(1, 4)]
    csv_path, png = write_training_curves(curve, tmp_path / "ckpt", best_epoch=3)
    assert png.read_bytes()[:8] == PNG
    rows = list(csv.DictReader(csv_path.open()))
    assert tuple(rows[0]) == CURVE_COLUMNS and len(rows) == 8
    assert float(rows[1]["val_error_deg"]) == 28.0 and rows[5]["run"] == "refit" and rows[5]["val_loss"] == ""


def test_training_curves_from_a_checkpoints_json_without_a_split(tmp_path) -> None:
    curve = [EpochRecord(e, 1.0 / e, math.nan, math.nan, e).to_json() for e in range(1, 4)]
    _, png = write_training_curves(curve, tmp_path)
    assert png.stat().st_size > 5_000
    with pytest.raises(ConfigError, match="missing 'train_loss'"):
        write_training_curves([{"epoch": 1}], tmp_path)
    with pytest.raises(ConfigError, match="at least one epoch"):
        write_training_curves([], tmp_path)


def test_evaluation_plots(tmp_path) -> None:
    seqs = generate(40, seed=2)
    tasks, phases = evaluation_labels(seqs)
    assert len(tasks) == sum(s.success for s in seqs) and set(phases) <= {str(s.meta["phase"]) for s in seqs}
    errors = np.random.default_rng(0).gamma(2.0, 8.0, len(tasks))
    paths = write_evaluation_plots(errors, tasks, phases, tmp_path / "plots")
    assert [p.name for p in paths] == ["evaluation.csv", "error_histogram.png", "error_by_task.png",
                                       "error_by_phase.png"]  # fmt: skip
    assert all(p.read_bytes()[:8] == PNG for p in paths[1:])
    rows = list(csv.reader(paths[0].open()))
    assert rows[0] == ["error_deg", "task", "phase"] and len(rows) == len(tasks) + 1
    write_evaluation_plots(errors, tasks, None, tmp_path / "nophase")
    assert (tmp_path / "nophase" / "error_by_phase.png").exists()
    with pytest.raises(ConfigError, match="3 errors but 2 tasks"):
        write_evaluation_plots([1.0, 2.0, 3.0], ["pick", "place"], None, tmp_path)
    with pytest.raises(ConfigError, match="finite"):
        write_evaluation_plots([1.0, float("nan")], ["pick", "pick"], None, tmp_path)


def test_plots_command_draws_a_checkpoints_curve_and_errors(tmp_path, capsys) -> None:
    import torch

    from telecam.cli import main
    from telecam.data.jsonl import write_sequences
    from telecam.model.checkpoint import save_checkpoint
    from telecam.model.config import ModelConfig
    from telecam.model.network import build_network

    torch.manual_seed(0)
    cfg = ModelConfig(hidden=(16, 16, 16), motion_hidden=8, motion_dim=4)
    curve = [EpochRecord(e, 1.0 / e, 1.1 / e, 20.0 - e, e).to_json() for e in range(1, 4)]
    save_checkpoint(tmp_path / "m", build_network(cfg), cfg, {"training": {"curve": curve, "best_epoch": 2}})
    data = tmp_path / "r.jsonl"
    write_sequences(data, generate(12, seed=4))
    assert main(["plots", "--model", str(tmp_path / "m"), "--data", str(data), "--out", str(tmp_path / "p")]) == 0
    names = sorted(p.name for p in (tmp_path / "p").iterdir())
    assert names == ["error_by_phase.png", "error_by_task.png", "error_histogram.png", "evaluation.csv",
                     "training_curves.csv", "training_curves.png"]  # fmt: skip
    assert len(capsys.readouterr().out.splitlines()) == 6
    save_checkpoint(tmp_path / "bare", build_network(cfg), cfg)
    assert main(["plots", "--model", str(tmp_path / "bare")]) == 2
    assert "keeps no training curve" in capsys.readouterr().err


def test_cv_fills_the_folds_curves_and_they_are_drawn(tmp_path) -> None:
    from telecam.model.config import ModelConfig
    from telecam.training.config import TrainConfig
    from telecam.training.cv import cross_validate
    from telecam.training.plots import write_cv_curves

    curves: dict = {}
    tcfg = TrainConfig(epochs=2, validation=0.15, progress=False, along=0)
    cross_validate(generate(60, seed=5), folds=2, variants=["contrastive-2s", "contrastive-0s"],
                   model_config=ModelConfig(hidden=(16,)), train_config=tcfg, curves=curves)  # fmt: skip
    assert set(curves) == {"contrastive-2s", "contrastive-0s"}
    assert all(len(folds) == 2 and all(len(c) >= 1 for c in folds) for folds in curves.values())
    csv_path, png = write_cv_curves(curves, tmp_path)
    assert png.read_bytes()[:8] == PNG
    rows = list(csv.DictReader(csv_path.open()))
    assert set(rows[0]) == {"row", "fold", *CURVE_COLUMNS}
    assert {(r["row"], r["fold"]) for r in rows} == {(v, str(k)) for v in curves for k in range(2)}
    with pytest.raises(ConfigError, match="at least one row"):
        write_cv_curves({}, tmp_path)
