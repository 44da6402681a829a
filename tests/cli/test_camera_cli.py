"""``telecam camera-bench``: runs, and its figures say what the docs claim."""

from __future__ import annotations

import argparse
import json

import pytest

from telecam.camera import PROFILES
from telecam.cli.camera import register


def run_command(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="telecam")
    register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return int(args.func(args))


def test_camera_bench_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert run_command(["camera-bench", "--pairs", "8", "--seed", "3", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["settings"]["pairs"] == 8 and set(result["profiles"]) == set(PROFILES)
    for figures in result["profiles"].values():
        assert figures["max_speed_over_limit"] <= 1.0
        assert figures["max_outside_region_rad"] == 0.0
        assert figures["max_arrival_error_rad"] < 1e-9
        assert figures["replan_velocity_jump_max"] < 1e-9
    default = result["profiles"][result["settings"]["default_profile"]]
    assert default["move_60_s"] <= result["manual_move_60_s_at_60_deg_s"] <= result["manual_move_60_s_at_45_deg_s"]


def test_camera_bench_table_and_bad_pairs(capsys: pytest.CaptureFixture[str]) -> None:
    from telecam.errors import ConfigError

    assert run_command(["camera-bench", "--pairs", "2"]) == 0
    out = capsys.readouterr().out
    assert "profile smooth-trapezoid (default)" in out and "move_60_s" in out
    with pytest.raises(ConfigError, match="--pairs"):
        run_command(["camera-bench", "--pairs", "0"])
