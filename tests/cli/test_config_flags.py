"""``telecam serve``'s flags are made from the config dataclasses: each setting written once."""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

from telecam.cli import build_parser
from telecam.cli.fields import config_kwargs, flag_fields
from telecam.lab.web.config import StudyConfig
from telecam.station.config import StationConfig


def test_every_flag_field_is_a_flag_and_parses_into_the_config() -> None:
    args = build_parser().parse_args(["serve", "--width", "320", "--no-train", "--db", "x.db", "--randomize",
                                      "--study", "study2", "--study-conditions", "assist, manual"])  # fmt: skip
    station = StationConfig(**config_kwargs(StationConfig, args))
    assert (station.width, station.train, station.db, station.randomize, station.height) == (
        320, False, Path("x.db"), True, StationConfig.height)  # fmt: skip
    study = StudyConfig(**config_kwargs(StudyConfig, args))
    assert (study.design, study.conditions, study.trials) == ("study2", ("assist", "manual"), None)
    named = {f.name for f in flag_fields(StationConfig)}
    assert named == {f.name for f in fields(StationConfig)} - {"session_ttl_s", "gripper_speed", "yaw_rate"}


def test_the_help_shows_the_configs_defaults() -> None:
    serve = build_parser()._subparsers._group_actions[0].choices["serve"]  # type: ignore[union-attr]
    helps = {a.option_strings[0]: (a.help, a.metavar) for a in serve._actions}
    assert helps["--host"] == ("address to listen on (default 127.0.0.1; others need --token)", None)
    assert helps["--train-epochs"][0] == f"epochs per online training round (default {StationConfig.train_epochs})"
    assert helps["--study-conditions"][1] == "A,B" and "--no-train" in helps
