"""Tiny end-to-end runs of the real CLI: generate, train, predict, evaluate, cv."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from telecam.cli import main

FAST = ["--epochs", "2", "--quiet"]


@pytest.fixture(scope="module")
def data(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("cli") / "demo.jsonl"
    assert main(["generate", "--n", "60", "--seed", "3", "--out", str(path)]) == 0
    return path


@pytest.fixture(scope="module")
def model(data: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("model")
    assert main(["train", "--data", str(data), "--out", str(out), "--validation", "0.15", *FAST]) == 0
    return out


def test_train_writes_a_checkpoint(model: Path) -> None:
    assert (model / "model.safetensors").is_file()
    cfg = json.loads((model / "config.json").read_text())
    assert cfg["model"]["variant"] == "contrastive-2s" and cfg["info"]["sequences"] == 60
    rows = (model / "training_curves.csv").read_text().splitlines()
    assert len(rows) == 1 + len(cfg["info"]["training"]["curve"]) and (model / "training_curves.png").stat().st_size


def test_predict_prints_one_line_per_record(model: Path, data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["predict", "--model", str(model), "--data", str(data), "--top-k", "3"]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(rows) == 60
    views = rows[0]["views"]
    assert len(views) == 3 and set(views[0]) == {"theta", "phi", "position", "score"}
    assert [v["score"] for v in views] == sorted((v["score"] for v in views), reverse=True)
    assert all(30 <= v["theta"] <= 80 and -50 <= v["phi"] <= 90 for v in views)


def test_evaluate_json_and_table(model: Path, data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["evaluate", "--model", str(model), "--data", str(data), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result) == {"mean_deg", "sd_deg", "within_10", "within_20", "within_30", "n"}
    assert 0 <= result["within_10"] <= result["within_20"] <= result["within_30"] <= 100
    assert 0 < result["n"] <= 60
    assert main(["evaluate", "--model", str(model), "--data", str(data)]) == 0
    assert "Contrastive-2s" in capsys.readouterr().out


def test_evaluate_and_cv_write_their_plots(model: Path, data: Path, tmp_path: Path) -> None:
    assert main(["evaluate", "--model", str(model), "--data", str(data), "--json", "--plots", str(tmp_path / "e")]) == 0
    assert {"evaluation.csv", "error_histogram.png", "error_by_task.png", "error_by_phase.png"} <= {
        p.name for p in (tmp_path / "e").iterdir()
    }
    argv = ["cv", "--data", str(data), "--folds", "2", *FAST, "--variants", "contrastive-2s", "--json"]
    assert main([*argv, "--plots", str(tmp_path / "c")]) == 0
    rows = (tmp_path / "c" / "cv_curves.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2 and (tmp_path / "c" / "cv_curves.png").is_file()  # 2 folds x 2 epochs


def test_cv_reports_the_three_variants_and_the_papers_inputs(data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["cv", "--data", str(data), "--folds", "2", *FAST, "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert set(result) == {"regression", "contrastive-0s", "contrastive-2s", "paper"}
    assert all(r["n"] > 0 and 1 <= r["best_epoch_mean"] <= 2 for r in result.values())


def test_train_records_the_selection_and_the_precision(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from telecam.model.precision import cpu_capability, resolve_precision

    info = json.loads((model / "config.json").read_text())["info"]
    training = info["training"]
    assert training["precision"] == resolve_precision("auto", training=True)
    assert 1 <= training["best_epoch"] <= training["epochs_run"] <= 2
    assert [r["epoch"] for r in training["curve"]] == list(range(1, training["epochs_run"] + 1))
    assert training["validation_sequences"] > 0 and info["cpu"] == cpu_capability().summary()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["train", "--precision", "int8"], "argument --precision: invalid choice: 'int8'"),
        (["predict", "--precision", "fp16"], "argument --precision: invalid choice: 'fp16'"),
        (["cv", "--ablate", "colour"], "argument --ablate: invalid choice: 'colour'"),
    ],
)
def test_bad_precision_and_inputs_are_one_line_errors(
    data: Path, argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    extra = ["--data", str(data)] + (
        ["--out", "x"] if argv[0] == "train" else ["--model", "m"] if argv[0] == "predict" else []
    )
    with pytest.raises(SystemExit) as e:
        main([*argv, *extra])
    assert e.value.code == 2 and message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--validation", "0.6"], "validation must be a share in [0, 0.5), got 0.6"),
        (["--patience", "-1"], "patience must be >= 0 epochs, got -1"),
        (["--jobs", "0"], "--jobs must be >= 1, got 0"),
        (["--candidates", "1"], "candidates >= 2"),
        (["--weight-decay", "nan"], "weight_decay must be finite"),
        (["--input-noise", "-1"], "input_noise must be a standard deviation >= 0, got -1.0"),
        (["--ema", "1"], "ema must be a decay per step in [0, 1), got 1.0"),
        (["--fp32", "--precision", "bf16"], "--fp32 and --precision bf16 disagree"),
        (["--features", "paper", "--ablate", "yaw"], "--ablate applies to the telecam inputs only"),
    ],
)
def test_bad_training_settings_are_one_line_errors(
    data: Path, argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["cv", "--data", str(data), "--folds", "2", *FAST, *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1 and "Traceback" not in err


def test_predict_in_int8_and_full_search(model: Path, data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for argv in (["--precision", "int8"], ["--search", "full"]):
        assert main(["predict", "--model", str(model), "--data", str(data), *argv]) == 0
        rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
        assert len(rows) == 60 and len(rows[0]["views"]) == 1


def test_cv_table_shows_the_operators_ceiling(data: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """Simulated operators store their rule: the table ends with the oracle over the same sequences."""
    from telecam.data.jsonl import read_sequences
    from telecam.operators import ceiling

    assert main(["cv", "--data", str(data), "--folds", "2", *FAST, "--variants", "regression"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("Regression") and lines[2].startswith("Oracle (ceiling)")
    oracle = ceiling(read_sequences(data).sequences)
    assert f"{oracle['mean_deg']:.1f} ({oracle['sd_deg']:.1f})" in lines[2]
    assert lines[1].split()[-1] == lines[2].split()[-1] == str(oracle["n"])  # the same sequences
    assert re.search(r"world features chosen in [0-2] of 2 folds \(by contrastive-2s, for regression\)\)$", lines[-1])


def test_evaluate_shows_the_ceiling_for_simulated_records(
    model: Path, data: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["evaluate", "--model", str(model), "--data", str(data)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[1].startswith("Contrastive-2s") and lines[2].startswith("Oracle (ceiling)")
    assert "ceiling in practice" in lines[3]


@pytest.mark.parametrize("people", [60, 1])
def test_records_of_people_have_no_ceiling(
    model: Path, data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], people: int
) -> None:
    """All records of people, or one among simulated ones: the rule is not known for all, no oracle row."""
    mixed = tmp_path / "people.jsonl"
    rows = [json.loads(line) for line in data.read_text().splitlines()]
    rows[:people] = [{**r, "meta": {"operator": "P01"}} for r in rows[:people]]
    mixed.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert main(["evaluate", "--model", str(model), "--data", str(mixed)]) == 0
    out = capsys.readouterr().out
    assert "Contrastive-2s" in out and "Oracle" not in out


@pytest.mark.parametrize("variant", ["regression", "contrastive-0s"])
def test_train_other_variants(data: Path, tmp_path: Path, variant: str) -> None:
    assert main(["train", "--data", str(data), "--variant", variant, "--out", str(tmp_path), *FAST]) == 0
    assert json.loads((tmp_path / "config.json").read_text())["model"]["variant"] == variant


def test_bad_data_exits_2_with_one_line(data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.jsonl"
    lines = data.read_text().splitlines()
    lines.insert(1, lines[1].replace('"version":1', '"version":7'))
    bad.write_text("\n".join(lines) + "\n")
    assert main(["train", "--data", str(bad), "--out", str(tmp_path / "m"), *FAST]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "bad.jsonl:2" in err and "version" in err
    assert main(["train", "--data", str(bad), "--skip-invalid", "--out", str(tmp_path / "m"), *FAST]) == 0
    assert "skipped 1 invalid record" in capsys.readouterr().err


def test_usage_errors_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as e:
        main(["train", "--variant", "huge", "--out", "x"])
    assert e.value.code == 2
    assert "invalid choice" in capsys.readouterr().err
    assert main(["evaluate", "--model", "/nonexistent", "--data", "x.jsonl"]) == 2
    assert "not a telecam checkpoint" in capsys.readouterr().err


def test_bench_predict_names_the_machine_and_the_search(model: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from telecam.model.precision import describe

    assert main(["bench", "predict", "--repeats", "20", "--model", str(model), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["machine"] == describe("auto")
    p = out["predict"]
    assert p["search"] == "coarse" and p["scored_mean"] < p["candidates"] and p["p50_ms"] > 0
    assert p["agreement"]["states"] == 200 and 0 <= p["agreement"]["same_top1"] <= 100
    assert main(["bench", "predict", "--repeats", "20", "--search", "full", "--precision", "fp32"]) == 0
    text = capsys.readouterr().out
    assert "fp32, full search scoring 269 of 269" in text and "100.0 % of 200 states" in text


def test_ablate_alone_trains_with_every_feature(data: Path, tmp_path: Path) -> None:
    from telecam.model.checkpoint import load_checkpoint
    from telecam.model.features import DEFAULT_ABLATE

    for argv, want in (([], DEFAULT_ABLATE), (["--ablate"], ()), (["--ablate", "yaw"], ("yaw",))):
        out = tmp_path / f"m{len(argv)}"
        assert main(["train", "--data", str(data), "--out", str(out), "--epochs", "1", "--quiet", *argv]) == 0
        assert load_checkpoint(out)[1].ablate == want


def test_training_flags_are_made_from_train_configs_fields() -> None:
    """A setting is written once, on ``TrainConfig``: each field with a help text is a flag of
    ``train`` and ``cv`` and comes back into the config."""
    from telecam.cli import build_parser
    from telecam.cli.fields import flag_fields
    from telecam.cli.options import train_config
    from telecam.training.config import TrainConfig

    names = {f.name for f in flag_fields(TrainConfig)}
    assert {"epochs", "along", "refit", "validation", "seed"} <= names
    for command in (["train", "--out", "x"], ["cv", "--data", "d.jsonl"]):
        args = build_parser().parse_args([*command, "--epochs", "3", "--along", "2", "--refit", "--lr", "0.01"])
        tcfg = train_config(args)
        assert (tcfg.epochs, tcfg.along, tcfg.refit, tcfg.lr) == (3, 2, True, 0.01)
        defaults = train_config(build_parser().parse_args(command))
        assert all(getattr(defaults, n) == getattr(TrainConfig(), n) for n in names)
