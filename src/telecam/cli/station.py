"""``telecam serve | export | station-bench``: the browser station, its database, its benchmark."""

from __future__ import annotations

import argparse
import json
import secrets
from dataclasses import fields, replace
from pathlib import Path
from types import SimpleNamespace
from typing import TYPE_CHECKING

from telecam.errors import ConfigError, DataError

if TYPE_CHECKING:
    from telecam.lab.web.config import StudyConfig
    from telecam.station.config import StationConfig

__all__ = ["register"]


def register(sub: argparse._SubParsersAction) -> None:
    from telecam.model.precision import DEVICES, PRECISIONS
    from telecam.station.config import StationConfig

    d = SimpleNamespace(**{f.name: f.default for f in fields(StationConfig)})  # the defaults, without validating
    p = sub.add_parser("serve", help="the telemanipulation station in the browser (simulation, recording, learning)")
    p.add_argument("--host", default=d.host, help=f"address to listen on (default {d.host}; others need --token)")
    p.add_argument("--port", type=int, default=d.port, help=f"TCP port (default {d.port}; 0: any free one)")
    p.add_argument("--db", default=str(d.db), metavar="FILE", help=f"SQLite database of records (default {d.db})")
    p.add_argument("--model", metavar="DIR", help="checkpoint to serve (default: the default model, made once)")
    p.add_argument("--token", metavar="T", help="access token every request must carry; 'auto' makes one")
    p.add_argument("--task", default=d.task, help=f"task a new session starts with (default {d.task})")
    p.add_argument("--mode", default=d.mode, help=f"camera mode a new session starts with (default {d.mode})")
    p.add_argument("--width", type=int, default=d.width, help="video width, pixels")
    p.add_argument("--height", type=int, default=d.height, help="video height, pixels")
    p.add_argument("--fps", type=float, default=d.fps, help="video frames per second")
    p.add_argument("--quality", type=int, default=d.quality, help="JPEG quality, 1-100")
    p.add_argument("--swap-every", type=int, default=d.swap_every, metavar="N",
                   help="recorded interactions between swaps of the serving model's weights")  # fmt: skip
    p.add_argument("--no-train", action="store_true", help="no online training (the serving model stays)")
    p.add_argument(
        "--train-epochs",
        type=int,
        default=d.train_epochs,
        help=f"epochs per online training round (default {d.train_epochs})",
    )
    p.add_argument(
        "--precision",
        choices=PRECISIONS,
        default=d.precision,
        help="the serving model's precision (auto: bf16 where the CPU has it natively, else fp32)",
    )
    p.add_argument(
        "--device",
        choices=DEVICES,
        default=d.device,
        help="where the model predicts and the trainer trains (auto: CUDA when present)",
    )
    p.add_argument("--train-data", metavar="FILE.jsonl", help="records the trainer learns from besides the database")
    p.add_argument("--checkpoints", metavar="DIR", help="the trainer's checkpoint folder (default: DB.models)")
    p.add_argument("--max-sessions", type=int, default=d.max_sessions, help="browser tabs served at once")
    p.add_argument("--alternatives", type=int, default=d.alternatives, help="distinct views per request (N key)")
    p.add_argument("--randomize", action="store_true", help="random cube layouts at each trial (Study 2)")
    p.add_argument("--seed", type=int, default=d.seed, help="seed of the sessions' random generators (and a study's)")
    p.add_argument(
        "--study",
        choices=("study1", "study2"),
        help="run the paper's Study 1 or 2 with people at /study (the model stays fixed: no training)",
    )
    p.add_argument("--participant", metavar="ID", help="the participant the printed study link opens (e.g. P07)")
    p.add_argument("--study-trials", type=int, metavar="N", help="a shorter study: the first N trials per condition")
    p.add_argument("--study-conditions", metavar="A,B", help="a shorter study: only these conditions (camera modes)")
    p.set_defaults(func=cmd_serve)

    p = sub.add_parser("export", help="write a station database's records as telecam-sequence v1 JSONL")
    p.add_argument("--db", required=True, metavar="FILE")
    p.add_argument("--out", required=True, metavar="FILE.jsonl")
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("station-bench", help="frames/s in a Chromium tab and the input-to-frame delay")
    p.add_argument("--width", type=int, default=1280)
    p.add_argument("--height", type=int, default=720)
    p.add_argument("--fps", type=float, default=30.0, help="the stream rate asked for")
    p.add_argument("--seconds", type=float, default=10.0, help="how long to count frames")
    p.add_argument("--presses", type=int, default=30, help="key presses timed for the delay")
    p.add_argument("--model", metavar="DIR", help="checkpoint to serve (default: the default model)")
    p.add_argument("--chromium", default="/usr/bin/chromium", metavar="PATH")
    p.add_argument("--trainer", action="store_true", help="measure while the online trainer trains")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--screenshots", metavar="DIR", help="instead: save screenshots of the page (for the docs) to DIR")
    p.set_defaults(func=cmd_station_bench)


def cmd_serve(args: argparse.Namespace) -> int:
    from telecam.station.config import StationConfig
    from telecam.station.server import serve

    token = secrets.token_urlsafe(32) if args.token == "auto" else args.token
    train = not args.no_train and args.study is None  # a study serves a fixed model, as in the paper
    config = StationConfig(
        host=args.host, port=args.port, token=token, width=args.width, height=args.height, fps=args.fps,
        quality=args.quality, task=args.task, mode=args.mode, max_sessions=args.max_sessions,
        alternatives=args.alternatives, randomize=args.randomize, seed=args.seed, db=Path(args.db),
        model=Path(args.model) if args.model else None, swap_every=args.swap_every, train=train,
        train_epochs=args.train_epochs, precision=args.precision, device=args.device,
        train_data=Path(args.train_data) if args.train_data else None,
        checkpoints=Path(args.checkpoints) if args.checkpoints else None,
    )  # fmt: skip
    if args.study is not None:
        from telecam.lab.web.config import StudyConfig

        conditions = tuple(c.strip() for c in args.study_conditions.split(",")) if args.study_conditions else None
        study = StudyConfig(args.study, participant=args.participant, trials=args.study_trials, conditions=conditions,
                            seed=args.seed)  # fmt: skip
        return _serve_study(config, study)
    for name in ("participant", "study_trials", "study_conditions"):
        if getattr(args, name) is not None:
            raise ConfigError(f"station: {name} needs a study (--study study1|study2)")
    return serve(config)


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

    with SequenceStore(args.db, readonly=True) as store:
        seqs = store.sequences()
    if not seqs:
        raise DataError("no recorded sequences", where=args.db)
    n = write_sequences(args.out, seqs)
    print(f"wrote {n} records from {args.db} to {args.out}")
    return 0


def cmd_station_bench(args: argparse.Namespace) -> int:
    from telecam.station.bench import BenchSettings, format_result, run_bench, take_screenshots

    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        raise ConfigError("station-bench needs Playwright: .venv/bin/pip install -e '.[dev]'") from None

    settings = BenchSettings(width=args.width, height=args.height, fps=args.fps, seconds=args.seconds,
                             presses=args.presses, model=args.model, chromium=args.chromium,
                             trainer=args.trainer, warmup_s=8.0 if args.trainer else 2.0)  # fmt: skip
    if args.screenshots:
        for path in take_screenshots(settings, args.screenshots):
            print(path)
        return 0
    result = run_bench(settings)
    print(json.dumps(result) if args.json else format_result(result))
    return 0
