"""Smoke runs of ``telecam study`` and ``telecam study-analyze`` (small: 2 participants, 1 task, 1 trial)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from telecam.cli import main

SMALL = ["--participants", "2", "--trials", "1", "--tasks", "top-place", "--demo-trials", "1", "--epochs", "1",
         "--workers", "1", "--quiet"]  # fmt: skip


@pytest.fixture(scope="module")
def study_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("study")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["study", *SMALL, "--json", "--out", str(out)]) == 0
    return json.loads(buf.getvalue()), out


def test_study_json_has_the_issue_schema(study_run: tuple[dict, Path]) -> None:
    result, _ = study_run
    assert list(result["modes"]) == ["manual", "random", "dynamic", "auto"]
    for s in result["modes"].values():
        assert {"success_rate", "iou", "task_time", "camera_time", "manipulation_time", "n"} <= set(s)
        assert s["n"] == 2 and 0.0 <= s["success_rate"] <= 100.0
    assert result["modes"]["dynamic"]["camera_time"] == 0.0
    tests = result["tests"]["task_time"]
    assert set(tests) == {"anova", "pairs"} and set(tests["pairs"]) == {
        "auto vs manual",
        "auto vs random",
        "auto vs dynamic",
    }
    assert result["model"]["records"] >= 1 and result["model"]["epochs"] == 1
    assert result["timing"]["trials"] == 8 and result["timing"]["demonstration_trials"] == 2
    assert result["perception"]["renders"] is False
    assert result["design"]["name"] == "study1" and result["seed"] == 0


def test_study_writes_table_records_model_figures_report(study_run: tuple[dict, Path]) -> None:
    _, out = study_run
    for name in ("trials.csv", "demonstrations.jsonl", "result.json", "fig7.png", "fig11.png", "report.html"):
        assert (out / name).is_file(), name
    assert (out / "model" / "config.json").is_file()
    table = pd.read_csv(out / "trials.csv")
    assert len(table) == 8 and set(table["participant"]) == {"P01", "P02"}
    # P01 and P02 ran the conditions in different counterbalanced orders
    orders = {p: tuple(g.sort_values("order")["condition"]) for p, g in table.groupby("participant")}
    assert orders["P01"] != orders["P02"]


def test_study_analyze_reproduces_the_result_from_the_table(
    study_run: tuple[dict, Path], tmp_path: Path, capsys
) -> None:
    result, out = study_run
    assert main(["study-analyze", str(out / "trials.csv"), "--json", "--out", str(tmp_path)]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["modes"] == result["modes"]
    assert again["tests"]["iou"]["anova"] == result["tests"]["iou"]["anova"]
    assert (tmp_path / "report.html").is_file()


def test_errors_are_one_line_exit_2(tmp_path: Path, capsys) -> None:
    assert main(["study", "--design", "study3"]) == 2
    assert "unknown study design 'study3'" in capsys.readouterr().err
    assert main(["study", *SMALL, "--modes", "auto", "--no-train-on-participants", "--no-files"]) == 2
    assert "need a model" in capsys.readouterr().err
    assert main(["study-analyze", str(tmp_path / "none.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such file" in err
