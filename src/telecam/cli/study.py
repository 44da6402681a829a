"""``telecam study`` (run a simulated user study) and ``telecam study-analyze`` (analyse a trial table)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any

from telecam.errors import ConfigError, DataError
from telecam.training.config import TrainConfig

__all__ = ["register"]

DEFAULT_OUT = Path("study-out")


def register(subparsers: Any) -> None:
    """Add ``study`` and ``study-analyze`` to the ``telecam`` command."""
    p = subparsers.add_parser(
        "study",
        help="run a simulated user study (Study 1 or 2 of the paper) and report it",
        description=(
            "Simulated participants teleoperate the MuJoCo workplace in each camera mode, in a "
            "counterbalanced order; by default they first fly manual demonstrations on which the "
            "viewpoint model is trained. Prints the Fig. 7 measures and the statistics; writes the "
            "trial table, figures and an HTML report to --out."
        ),
    )
    p.add_argument("--design", default="study1", help="study1 (four modes, three tasks) or study2 (manual vs assist)")
    p.add_argument("--participants", type=int, default=None, help="participants (default: 24 study1, 18 study2)")
    p.add_argument("--trials", type=int, default=None, help="trials per task and mode (default: 2 study1, 4 study2)")
    p.add_argument("--modes", nargs="+", default=None, help="camera modes (default: the design's)")
    p.add_argument("--tasks", nargs="+", default=None, help="tasks (default: the design's)")
    p.add_argument("--seed", type=int, default=0, help="seed of the participants, layouts and noise (default 0)")
    p.add_argument("--rig", default=None,
                   help="floating (ideal gripper and camera) or ur (the arms); default: PipelineConfig's")  # fmt: skip
    p.add_argument(
        "--train-on-participants",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="collect manual demonstrations from the participants and train the model on them (default on; "
        "ignored with --model)",
    )
    p.add_argument("--model", type=Path, default=None, help="use this checkpoint folder instead of training one")
    p.add_argument("--demo-trials", type=int, default=None,
                   help="manual demonstration trials per participant (default: PipelineConfig's)")  # fmt: skip
    p.add_argument(
        "--epochs", type=int, default=None, help=f"training epochs (default {TrainConfig.epochs}, telecam train's)"
    )
    p.add_argument("--workers", type=int, default=None, help="worker processes (default: the CPU count)")
    p.add_argument("--max-trial-s", type=float, default=None,
                   help="a trial ends as failed after this many s (default: the runner's MAX_TRIAL_S)")  # fmt: skip
    p.add_argument("--out", type=Path, default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--no-files", action="store_true", help="write nothing, only print")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=_study)

    a = subparsers.add_parser(
        "study-analyze",
        help="analyse a trial table (CSV or JSONL, e.g. trials.csv of `telecam study`, or a real study's)",
        description="The statistics, figures and report of `telecam study` for a table of trials, one row each.",
    )
    a.add_argument("table", type=Path, help="trial table: .csv or .jsonl with participant, condition and measures")
    a.add_argument("--conditions", nargs="+", default=None, help="conditions to compare (default: all in the table)")
    a.add_argument("--reference", default=None, help="condition tested against the others (default auto, else assist)")
    a.add_argument("--out", type=Path, default=None, help="write result.json, figures and report.html here")
    a.add_argument("--json", action="store_true", help="print one JSON object")
    a.set_defaults(func=_analyze)


def _study(args: argparse.Namespace) -> int:
    from telecam.study.design import make_design
    from telecam.study.simulated.pipeline import PipelineConfig, run_study

    design = make_design(
        args.design,
        participants=args.participants,
        trials=args.trials,
        modes=tuple(args.modes) if args.modes else None,
        tasks=tuple(args.tasks) if args.tasks else None,
        seed=args.seed,
    )
    if args.model is not None and not (args.model / "config.json").is_file():
        raise ConfigError(f"--model {args.model}: not a checkpoint folder (no config.json)")
    config = PipelineConfig(
        design,
        train=args.train_on_participants and args.model is None,
        model=args.model,
        **{k: v for k in ("demo_trials", "epochs", "max_trial_s", "rig") if (v := getattr(args, k)) is not None},
        workers=args.workers if args.workers is not None else max(1, os.cpu_count() or 1),
        out=None if args.no_files else args.out,
    )

    def progress(stage: str, done: int, total: int) -> None:
        print(f"{stage}: {done}/{total} participants", file=sys.stderr)

    run = run_study(config, progress=None if args.quiet else progress)
    if args.json:
        print(json.dumps(run.result))
    else:
        _print(run.result)
        for f in run.files:
            if f.suffix in (".html", ".csv", ".png"):
                print(f"wrote {f}")
    return 0


def _print(result: dict[str, Any]) -> None:
    t = result.get("timing", {})
    if t:
        print(f"{result['participants']} participants, {result['trials']} trials, {t.get('total_s')} s wall-clock")
    print(f"{'mode':<8} {'n':>4} {'success %':>10} {'IoU':>6} {'task s':>7} {'camera s':>9} {'manip. s':>9}")
    for mode, s in result["modes"].items():
        cells = [s.get(k) for k in ("success_rate", "iou", "task_time", "camera_time", "manipulation_time")]
        text = ["-" if c is None else f"{c:.1f}" if i != 1 else f"{c:.3f}" for i, c in enumerate(cells)]
        print(f"{mode:<8} {s['n']:>4} {text[0]:>10} {text[1]:>6} {text[2]:>7} {text[3]:>9} {text[4]:>9}")
    for measure, tests in result["tests"].items():
        a = tests["anova"]
        pairs = ", ".join(
            f"{r['other']} p={'-' if r['p_bonferroni'] is None else format(r['p_bonferroni'], '.3g')}"
            for r in tests["pairs"].values()
        )
        f = "-" if a["F"] is None else f"F={a['F']:.2f}, p={a['p']:.3g}"
        print(f"{measure}: RM-ANOVA {f}; {result['reference']} vs {pairs} (Bonferroni)")


def _analyze(args: argparse.Namespace) -> int:
    import pandas as pd

    from telecam.study.analysis import analyze
    from telecam.study.report import write_analysis

    if not args.table.is_file():
        raise DataError("no such file", where=str(args.table))
    if args.table.suffix == ".csv":
        rows = pd.read_csv(args.table)
    elif args.table.suffix in (".jsonl", ".json"):
        rows = pd.read_json(args.table, lines=args.table.suffix == ".jsonl")
    else:
        raise DataError(f"unknown table format {args.table.suffix!r}; use .csv or .jsonl", where=str(args.table))
    result = analyze(rows, conditions=args.conditions, reference=args.reference)
    files = write_analysis(result, rows, args.out) if args.out is not None else []
    if args.json:
        print(json.dumps(result))
    else:
        _print(result)
        for f in files:
            print(f"wrote {f}")
    return 0
