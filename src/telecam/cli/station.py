"""``telecam serve | export | station-bench | station-soak``: the browser station, its database, its benchmarks."""

from __future__ import annotations

import argparse
import json
import os
import secrets
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from telecam.errors import ConfigError, DataError

if TYPE_CHECKING:
    from telecam.lab.web.config import StudyConfig
    from telecam.robots.config import RobotConfig
    from telecam.station.config import StationConfig

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    from telecam.cli.fields import add_config_flags
    from telecam.lab.web.config import StudyConfig
    from telecam.model.precision import DEVICES, PRECISIONS
    from telecam.robots.config import RobotConfig
    from telecam.station.bench import BenchSettings
    from telecam.station.benchmarks.soak import SoakSettings
    from telecam.station.config import StationConfig

    p = sub.add_parser("serve", help="the telemanipulation station in the browser (simulation, recording, learning)")
    add_config_flags(p, StationConfig, choices={"precision": PRECISIONS, "device": DEVICES})
    add_config_flags(p, StudyConfig)
    add_config_flags(p, RobotConfig)
    p.set_defaults(func=cmd_serve)

    p = sub.add_parser("export", help="write a station database's records as telecam-sequence v1 JSONL (or LeRobot)")
    p.add_argument("--db", required=True, metavar="FILE")
    p.add_argument("--out", required=True, metavar="FILE.jsonl|DIR")
    p.add_argument("--format", choices=("jsonl", "lerobot"), default="jsonl",
                   help="jsonl: telecam-sequence v1 (default); lerobot: a LeRobot v3.0 dataset folder "
                        "(as telecam export-lerobot, docs/export.md)")  # fmt: skip
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("station-bench", help="frames/s in a Chromium tab and the input-to-frame delay")
    add_config_flags(p, BenchSettings)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument(
        "--screenshots", metavar="DIR", help="instead: save screenshots of the page and the study pages to DIR"
    )
    p.add_argument("--panel", action="store_true", help="instead: time the live panel's scores per request")
    p.add_argument("--recording", action="store_true", help="instead: time each way of recording the video")
    p.set_defaults(func=cmd_station_bench)

    p = sub.add_parser("station-soak", help="N websocket sessions drive attempts for M minutes: frames/s, records, RSS")
    add_config_flags(p, SoakSettings)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_station_soak)


def cmd_serve(args: argparse.Namespace) -> int:
    from telecam.cli.fields import config_kwargs
    from telecam.lab.web.config import StudyConfig
    from telecam.robots.config import RobotConfig
    from telecam.station.config import StationConfig

    token = secrets.token_urlsafe(32) if args.token == "auto" else args.token
    station = config_kwargs(StationConfig, args)
    config = StationConfig(**{**station, "token": token, "train": args.train and args.design is None})
    robots = RobotConfig(**config_kwargs(RobotConfig, args))
    if args.design is not None and robots.robot != "sim":
        raise ConfigError("station: a study (--study) runs on the simulation; --robot ur serves the free station")
    if args.design is not None:  # a study serves a fixed model, as in the paper: no online training
        return _serve_study(config, StudyConfig(**config_kwargs(StudyConfig, args), seed=args.seed))
    for name in ("participant", "trials", "conditions"):
        if getattr(args, name) is not None:
            flag = name if name == "participant" else f"study_{name}"
            raise ConfigError(f"station: {flag} needs a study (--study study1|study2)")
    return _serve_on(config, robots)


def _serve_on(config: StationConfig, robots: RobotConfig) -> int:
    """``telecam serve`` on the simulation or (``--robot ur``) the robots: one session drives them."""
    from telecam.robots.config import open_bridge
    from telecam.station.server import serve

    if robots.robot == "sim":
        return serve(config)
    from telecam.robots.bridge import RobotBridge

    if config.rig != RobotBridge.rig:
        raise ConfigError(f"station: --robot {robots.robot} drives the two arms; it needs --rig {RobotBridge.rig}, "
                          f"got --rig {config.rig}")  # fmt: skip
    config = replace(config, max_sessions=1)
    bridge = open_bridge(robots, width=config.width, height=config.height, fps=config.fps)
    print(f"telecam station: on the robots (gripper arm {robots.gripper_ip}, camera arm {robots.camera_ip}, "
          f"video {robots.video_device}, servo {robots.servo}); one session at a time")  # fmt: skip
    try:
        return serve(config, robot=bridge)
    finally:
        if bridge is not None:
            bridge.close()


def _serve_study(config: StationConfig, study: StudyConfig) -> int:
    """``telecam serve --study``: check the study, print its link, serve."""
    from telecam.lab.web.config import study_url
    from telecam.lab.web.desk import check_study
    from telecam.lab.web.routes import StudyExtension
    from telecam.station.server import free_port, serve

    check_study(study, config)  # a bad ID or shortened plan ends here, before the link is printed
    if config.port == 0:
        config = replace(config, port=free_port(config.host))
    who = f"participant {study.participant}" if study.participant else "the page asks for the participant"
    print(f"telecam study: {study.design}, {who}: {study_url(config, study)}")
    return serve(config, parts=lambda station: [StudyExtension(study, station)], fixed_model=True)


def cmd_export(args: argparse.Namespace) -> int:
    from telecam.data.jsonl import write_sequences
    from telecam.data.sqlite import SequenceStore
    from telecam.data.video import relocate_video

    with SequenceStore(args.db, readonly=True) as store:
        seqs = store.sequences()
    if not seqs:
        raise DataError("no recorded sequences", where=args.db)
    if args.format == "lerobot":
        from telecam.export import export_lerobot

        done = export_lerobot(seqs, args.out, videos=Path(args.db).parent)
        print(f"wrote {done.episodes} episodes ({done.frames} frames, {done.fps} frames/s, {done.video_note}) "
              f"from {args.db} to {done.out} (LeRobot v3.0)")  # fmt: skip
        return 0
    out = Path(args.out)
    seqs = [relocate_video(s, Path(args.db).parent, out.parent) for s in seqs]  # the JSONL still finds the videos
    n = write_sequences(out, seqs)
    print(f"wrote {n} records from {args.db} to {args.out}")
    return 0


def _panel_bench(model: str | None) -> int:
    """``station-bench --panel``: the live panel's cost per request (the score of every candidate)."""
    import numpy as np

    from telecam.data.state import ManipulationState
    from telecam.lifecycle.default_model import ensure_default_model
    from telecam.lifecycle.serving import load_predictor
    from telecam.operators import generate
    from telecam.station.panel import time_score_map

    folder = model or str(ensure_default_model())
    predictor, _ = load_predictor(Path(folder))
    states = [ManipulationState.of(s) for s in generate(50, seed=5)]
    t0 = time.perf_counter()
    for state in states:
        predictor.predict(state, top_k=100)  # the request's own search, for comparison
    request_ms = 1e3 * (time.perf_counter() - t0) / len(states)
    ms = np.asarray(time_score_map(predictor, states))
    print(f"live panel over {len(ms)} requests ({len(getattr(predictor, 'candidates', []))} candidates): "
          f"p50 {np.percentile(ms, 50):.2f} ms, p95 {np.percentile(ms, 95):.2f} ms per request, beside "
          f"{request_ms:.2f} ms for the request's own search (top 100); {os.cpu_count()} CPUs, load average "
          f"{os.getloadavg()[0]:.2f}")  # fmt: skip
    return 0


def cmd_station_bench(args: argparse.Namespace) -> int:
    from telecam.cli.fields import config_kwargs
    from telecam.lab.web.screenshots import take_study_screenshots
    from telecam.station.bench import BenchSettings, format_result, run_bench
    from telecam.station.screenshots import take_screenshots

    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        raise ConfigError("station-bench needs Playwright: .venv/bin/pip install -e '.[dev]'") from None

    warmup = 8.0 if args.trainer else 2.0  # with the trainer: its first round under way first
    settings = BenchSettings(**config_kwargs(BenchSettings, args), warmup_s=warmup)
    if args.screenshots:
        for take in (take_screenshots, take_study_screenshots):
            for path in take(settings, args.screenshots):
                print(path)
        return 0
    if args.panel:
        return _panel_bench(settings.model)
    if args.recording:
        from telecam.station.video_bench import recording_costs

        print(f"recording {settings.width}x{settings.height} frames at {settings.fps:g} frames/s "
              f"({os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}):")  # fmt: skip
        for row in recording_costs(settings.width, settings.height, settings.fps):
            print(f"  {row['way']}: {row['ms_per_frame']:.2f} ms CPU per frame ({row['wall_ms_per_frame']:.2f} ms "
                  f"wall), {row['mb_per_minute']:.1f} MB per minute")  # fmt: skip
        return 0
    result = run_bench(settings)
    print(json.dumps(result) if args.json else format_result(result))
    return 0


def cmd_station_soak(args: argparse.Namespace) -> int:
    from telecam.cli.fields import config_kwargs
    from telecam.station.benchmarks.soak import SoakSettings, format_soak, run_soak

    result = run_soak(SoakSettings(**config_kwargs(SoakSettings, args)))
    print(json.dumps(result) if args.json else format_soak(result))
    return 0
