"""``telecam sim-demo`` and ``telecam sim-bench`` (tiny sizes: the real figures come from the command)."""

from __future__ import annotations

import json
from dataclasses import fields
from pathlib import Path

import pytest

from telecam.cli import main
from telecam.data import read_sequences
from telecam.sim.bench import BenchResult


def test_sim_demo_places_and_writes_records(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    records = tmp_path / "attempts.jsonl"
    assert main(["sim-demo", "--task", "side-place", "--records", str(records), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["iou"] > 0.3 and out["task_time"] >= out["manipulation_time"]
    seqs = read_sequences(records).sequences
    assert [s.task for s in seqs] == ["pick", "place"] and all(s.success for s in seqs)


def test_sim_demo_bad_task_is_one_line_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["sim-demo", "--task", "stack"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown task 'stack'" in err[0]


def test_sim_bench_prints_its_figures(capsys: pytest.CaptureFixture[str]) -> None:
    argv = [
        "sim-bench",
        "--width",
        "160",
        "--height",
        "90",
        "--frames",
        "5",
        "--seconds",
        "0.5",
        "--repeats",
        "1",
        "--json",
    ]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {f.name for f in fields(BenchResult)} | {"cpus", "load_average_1min"}  # and the machine's
    settings = ("task", "width", "height", "frames", "repeats", "sim_seconds", "video_fps")
    assert tuple(out[k] for k in settings) == ("top-place", 160, 90, 5, 1, 0.5, 30.0)  # what was asked
    # one window each: the best is the median; frames are streamed at the video's rate at most
    assert out["render_fps"] == out["render_fps_median"] > 0
    assert out["realtime_factor_rendering"] == out["realtime_factor_rendering_median"] > 0
    assert 0 < out["streamed_fps"] <= out["video_fps"] + 1 / (0.5 / 5)
    assert out["realtime_factor_physics"] > 0 and out["realtime_factor_streaming"] > 0
