"""The analysis of plain trial tables (no simulator): summaries, tests, assist groups, visit maps, files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from telecam.errors import DataError
from telecam.study.analysis import analyze, visit_map
from telecam.study.measures import assist_groups, condition_summary, participant_means, to_frame
from telecam.study.report import write_analysis


def table(n: int = 6, seed: int = 0) -> list[dict]:
    """A hand-made study: ``auto`` is faster than ``manual``; two trials per participant and mode."""
    rng = np.random.default_rng(seed)
    rows = []
    for p in range(n):
        for mode, base, views in (
            ("auto", 20.0, (60.0, 10.0)),
            ("manual", 30.0, (62.0, 14.0)),
            ("random", 25.0, (45.0, 70.0)),
        ):
            for trial in (1, 2):
                cam = {"auto": 3.0, "manual": 9.0, "random": 5.0}[mode]
                task = base + p + rng.normal(0, 1)
                rows.append({"participant": f"P{p}", "condition": mode, "task": "top-place", "trial": trial,
                             "success": bool(trial == 1 or p % 2), "iou": 0.5 + 0.05 * p, "task_time": task,
                             "camera_time": cam, "manipulation_time": task - cam, "pick_theta": views[0],
                             "pick_phi": views[1], "place_theta": views[0], "place_phi": views[1]})  # fmt: skip
    return rows


def test_condition_summary_means_sds_and_counts() -> None:
    rows = table()
    s = condition_summary(rows, ["auto", "manual"])
    frame = pd.DataFrame(rows)
    auto = frame[frame.condition == "auto"]
    assert s["auto"]["n"] == 12 and s["auto"]["participants"] == 6
    assert s["auto"]["success_rate"] == pytest.approx(100 * auto.success.mean(), abs=1e-3)
    assert s["auto"]["task_time"] == pytest.approx(auto.task_time.mean(), abs=1e-3)
    assert s["auto"]["task_time_sd"] == pytest.approx(auto.task_time.std(ddof=1), abs=1e-3)
    assert s["manual"]["camera_time"] == 9.0 and s["manual"]["camera_time_sd"] == 0.0


def test_analyze_gives_the_issue_schema() -> None:
    result = analyze(table())
    assert result["conditions"] == ["manual", "random", "auto"] and result["reference"] == "auto"
    for mode in ("auto", "manual", "random"):
        assert {"success_rate", "iou", "task_time", "camera_time", "manipulation_time", "n"} <= set(
            result["modes"][mode]
        )
    tests = result["tests"]["task_time"]
    assert set(tests["pairs"]) == {"auto vs manual", "auto vs random"}
    assert tests["anova"]["p"] < 0.001 and tests["pairs"]["auto vs manual"]["p_bonferroni"] < 0.01
    assert result["tests"]["camera_time"]["anova"]["F"] is None  # no within-participant variance: a note
    assert result["visits"]["place_intersection"] == pytest.approx(1.0)  # auto and manual share one 10-deg cell
    json.dumps(result)  # JSON-ready


def test_participant_means_drop_incomplete_participants() -> None:
    rows = [r for r in table() if not (r["participant"] == "P0" and r["condition"] == "manual")]
    pm = participant_means(to_frame(rows), "task_time", ["auto", "manual"])
    assert list(pm.columns) == ["auto", "manual"] and "P0" not in pm.index and len(pm) == 5


def test_assist_groups_split_at_the_median_r_auto() -> None:
    rows = []
    for p, share in enumerate([0.9, 0.8, 0.7, 0.3, 0.2, 0.1]):
        for mode in ("assist", "manual"):
            t_auto = 10 * share if mode == "assist" else 0.0
            slower = 20 * (1 - share) * (mode == "assist")
            rows.append({"participant": f"P{p}", "condition": mode, "t_auto": t_auto, "t_manual": 10 - t_auto,
                         "r_auto": share if mode == "assist" else 0.0, "task_time": 50 + slower,
                         "pick_time": 20.0 + p, "place_time": 25.0, "success": True})  # fmt: skip
    g = assist_groups(to_frame(rows))
    assert g["median"] == pytest.approx(0.5) and g["G_A"] == ["P0", "P1", "P2"] and g["G_M"] == ["P3", "P4", "P5"]
    result = analyze(rows)
    a = result["assist"]
    assert a["group_test"]["p"] < 0.01
    assert a["table4"]["G_A"]["manual_share"]["mean"] == pytest.approx(0.2)
    assert a["table3"]["All"]["task_time"]["manual"] == pytest.approx(50.0)


def test_visit_map_shares() -> None:
    frame = to_frame(table())
    share, t_edges, p_edges = visit_map(frame, "random", "pick")
    assert share.sum() == pytest.approx(1.0) and share.shape == (len(t_edges) - 1, len(p_edges) - 1)
    i, j = np.unravel_index(np.argmax(share), share.shape)
    assert t_edges[i] <= 45.0 < t_edges[i + 1] and p_edges[j] <= 70.0 < p_edges[j + 1]
    assert visit_map(frame, "nobody", "pick")[0].sum() == 0.0


def test_missing_columns_are_data_errors() -> None:
    with pytest.raises(DataError, match="no column 'condition'"):
        to_frame([{"participant": "P1"}])


def test_figures_and_report_are_written(tmp_path: Path) -> None:
    rows = table()
    result = analyze(rows)
    files = write_analysis(result, rows, tmp_path)
    names = sorted(f.name for f in files)
    assert names == ["fig11.png", "fig7.png", "report.html", "result.json"]
    for png in ("fig7.png", "fig11.png"):
        assert (tmp_path / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    html = (tmp_path / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 2 and "Bonferroni" in html and "Auto-Cam" in html
    assert json.loads((tmp_path / "result.json").read_text())["modes"]["auto"]["n"] == 12


def test_the_analysis_needs_neither_the_simulator_nor_torch() -> None:
    import subprocess
    import sys

    code = (
        "import sys; from telecam.study import analyze, rm_anova; "
        "print('mujoco' in sys.modules, 'torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]
