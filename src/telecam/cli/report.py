"""``telecam report``: analyse a study run with people from the station's database."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

__all__ = ["register"]


def register(subparsers: Any) -> None:
    """Add ``report`` to the ``telecam`` command."""
    p = subparsers.add_parser(
        "report",
        help="analyse a study run with people (telecam serve --study) from its database",
        description=(
            "The paper's analysis of a stored Study 1 or Study 2: the trial measures (Fig. 7, RM-ANOVA, "
            "Bonferroni-corrected paired t-tests; Study 2: the G_A / G_M split, Tables 3 and 4), the "
            "questionnaires (scale scores, Cronbach's alpha, the same tests; Figs. 6, 9, 10), the preference "
            "ranking (Fig. 8) and the demographics. Writes result.json, trials.csv, answers.csv, the figures "
            "(PNG) and report.html to --out."
        ),
    )
    p.add_argument("--db", type=Path, required=True, help="the station's SQLite database")
    p.add_argument("--out", type=Path, default=None, help="output folder (default: write nothing, only print)")
    p.add_argument("--design", default=None, choices=("study1", "study2"),
                   help="which study (needed only if the database holds both)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=_report)
    r = subparsers.add_parser(
        "study-restore",
        help="enter a study's unsaved writes (its fallback file, after a full disk) into its database",
        description=(
            "The study mode keeps what the database refused (a full disk) and, at shutdown, writes what is "
            "still unsaved to DB.study-unsaved-DATE.N-PID.jsonl beside the database. This enters those "
            "answers, trials and steps into the database in their order; a step already complete is skipped."
        ),
    )
    r.add_argument("files", type=Path, nargs="+", metavar="FILE.jsonl", help="the fallback files, oldest first")
    r.add_argument("--db", type=Path, required=True, help="the station's SQLite database")
    r.set_defaults(func=_restore)


def _restore(args: argparse.Namespace) -> int:
    from telecam.errors import ConfigError
    from telecam.lab.store import StudyStore
    from telecam.lab.web.pending import read_writes, restore

    for f in [args.db, *args.files]:
        if not f.is_file():
            raise ConfigError(f"{f}: no such file")
    writes = [w for f in args.files for w in read_writes(f)]
    with StudyStore(args.db) as store:
        done = restore(store, writes)
    print(f"study-restore: {done.stored} write{'' if done.stored == 1 else 's'} stored, {done.already} already there")
    return 0


def _report(args: argparse.Namespace) -> int:
    from telecam.lab.analysis import analyze_study, load_study
    from telecam.lab.report import prepare_out, write_study_report
    from telecam.lab.store import StudyStore

    out = prepare_out(args.out) if args.out is not None else None
    with StudyStore(args.db, readonly=True) as store:
        data = load_study(store, args.design)
    result = analyze_study(data)
    path = None
    if out is not None:
        path = write_study_report(result, out, trials=data.trials, answers=data.answers)
    if args.json:
        print(json.dumps(result))
        return 0
    _print(result)
    if path is not None:
        print(f"wrote {path} (and result.json, trials.csv, answers.csv, figures) to {out}")
    return 0


def _print(result: dict[str, Any]) -> None:
    conds = result["conditions"]
    n = len(result["progress"])
    print(f"{result['design']}: {n} participant{'' if n == 1 else 's'}, {result['finished']} finished, "
          f"{result['trials']} trial{'' if result['trials'] == 1 else 's'}")  # fmt: skip
    for p in result["progress"]:
        if not p["finished"]:
            print(f"  {p['participant']}: {p['progress']}/{p['steps']} steps, next {p['next']}")
    print(f"{'scale':<20} " + " ".join(f"{c:>14}" for c in conds) + "   tests (" + result["questionnaires"]["reference"]
          + " vs, p used)")  # fmt: skip
    for entry in result["questionnaires"]["scales"].values():
        cells = []
        for c in conds:
            s = entry["summary"][c]
            sd = "-" if s["sd"] is None else f"{s['sd']:.2f}"  # an SD of one value is undefined
            cells.append("-" if s["mean"] is None else f"{s['mean']:.2f} ({sd})")
        tests = ", ".join(
            f"{r['other']} {'-' if r.get(entry['p_used']) is None else format(r[entry['p_used']], '.3g')}"
            for r in entry["pairs"].values()
        )
        print(f"{entry['title']:<20} " + " ".join(f"{c:>14}" for c in cells) + f"   {tests}")
    for scale, a in result["questionnaires"]["alpha"].items():
        value = "- (undefined: too few responses, or no variance)" if a["alpha"] is None else f"{a['alpha']:.3f}"
        print(f"Cronbach's alpha {scale}: {value} ({a['items']} items, {a['responses']} responses)")
    ranking = result.get("ranking")
    if ranking and ranking["n"]:
        print("ranked first: " + ", ".join(f"{c} {n}" for c, n in ranking["first"].items()))
    for mode, s in result["modes"].items():
        rate = "-" if s.get("success_rate") is None else f"{s['success_rate']:.1f}%"
        time = "-" if s.get("task_time") is None else f"{s['task_time']:.1f} s"
        print(f"{mode:<8} {s['n']:>4} trial{'' if s['n'] == 1 else 's'}, success {rate}, task time {time}")
