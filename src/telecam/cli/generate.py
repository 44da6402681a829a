"""``telecam generate``: write simulated operators' demonstrations to a JSON Lines file.

Large runs are generated in parts of :data:`PART` records by ``--jobs`` worker processes,
each writing its part with :func:`telecam.data.write_sequences`; the parts are then joined
in order. Records depend only on the seed and their index, so the file is the same for any
``--jobs``.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

from telecam.data.jsonl import write_sequences
from telecam.errors import ConfigError

__all__ = ["PART", "register", "run"]

PART = 1024
"""Records per part handed to a worker process."""


def register(subparsers: Any) -> None:
    """Add the ``generate`` subcommand."""
    p = subparsers.add_parser(
        "generate",
        help="write simulated operators' demonstrations (telecam-sequence v1 JSONL)",
        description="Write N seeded demonstrations of one simulated operator style to a JSON Lines file.",
    )
    p.add_argument("--n", type=int, default=None, help="how many sequences")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--style", default="steady",
                   help="operator: a style, tuning or frozen family (see --list-styles; default steady)")  # fmt: skip
    p.add_argument("--out", default=None, help="output file, FILE.jsonl")
    p.add_argument("--jobs", type=int, default=None, help="worker processes (default: the CPU count, at most 4)")
    p.add_argument(
        "--report",
        action="store_true",
        help="also print the ceilings (oracle with and without the history) and the stay-put baseline",
    )
    p.add_argument(
        "--list-styles", action="store_true", help="list the operators (styles, tuning and frozen families) and exit"
    )
    p.set_defaults(func=run)


def _part(job: tuple[int, int, int, str, str]) -> int:
    """Write records ``start .. stop - 1`` to ``path`` (in a worker process); returns how many."""
    from telecam.operators.catalogue import iter_operator

    start, stop, seed, style, path = job
    return write_sequences(path, iter_operator(style, stop, seed, start=start))


def _write(out: str, n: int, seed: int, style: str, jobs: int) -> int:
    """Write the ``n`` records to ``out``: in this process, or in parts by ``jobs`` workers
    (each part written with :func:`write_sequences`, then joined in order)."""
    from telecam.operators.catalogue import iter_operator

    if jobs <= 1 or n <= PART:
        return write_sequences(out, iter_operator(style, n, seed))
    target = Path(out)
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=f".{target.name}.") as tmp:
        parts = [(a, min(a + PART, n), seed, style, str(Path(tmp) / f"{a:012d}.jsonl")) for a in range(0, n, PART)]
        with multiprocessing.get_context("spawn").Pool(min(jobs, len(parts))) as pool:
            written = sum(pool.map(_part, parts))
        joined = Path(tmp) / "all.jsonl"
        with joined.open("wb") as dst:
            for *_, path in parts:
                with open(path, "rb") as src:
                    shutil.copyfileobj(src, dst)
        joined.replace(target)
    return written


def run(args: argparse.Namespace) -> int:
    """Run ``telecam generate`` with parsed ``args``; returns the exit code."""
    from telecam.operators.catalogue import is_frozen, is_tuning, summaries

    if args.list_styles:
        for line in summaries():
            print(line)
        return 0
    if args.n is None or args.out is None:
        raise ConfigError("--n and --out are required (or --list-styles)")
    if args.n < 0:
        raise ConfigError(f"--n must be >= 0, got {args.n}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be >= 0, got {args.seed}")
    jobs = args.jobs if args.jobs is not None else min(4, os.cpu_count() or 1)
    if jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {jobs}")
    kind = "frozen family" if is_frozen(args.style) else "tuning family" if is_tuning(args.style) else "style"
    start = time.perf_counter()
    written = _write(args.out, args.n, args.seed, args.style, jobs)
    seconds = time.perf_counter() - start
    rate = written / seconds if seconds > 0 else float("inf")
    what = f"{written} sequences of {kind} {args.style!r} (seed {args.seed})"
    print(f"wrote {what} to {args.out} in {seconds:.2f} s ({rate:.0f}/s)")
    if args.report:
        _report(args.out, blind=kind != "style")
    return 0


def _report(path: str, blind: bool = False) -> None:
    from telecam.data.jsonl import read_sequences
    from telecam.operators import blind_ceiling, ceiling, current_view_errors, error_summary, mean_view, view_errors

    seqs = read_sequences(path).sequences
    rows = {"oracle (knows the rule, sees the history)": ceiling(seqs)}
    if not blind:  # the pose-only oracle knows the styles' phases; a tuning or frozen family keeps its rule to itself
        rows["oracle without the history (pose only)"] = blind_ceiling(seqs)
    rows["mean of the modes (a regressor that knew the rule)"] = error_summary(view_errors(seqs, mean_view))
    rows["stay at v_cur"] = error_summary(current_view_errors(seqs))
    head = " ".join(f"{'<=' + str(t):>6}" for t in (10, 20, 30))
    print(f"{'error vs tau_K over successful sequences':<52} {'mean (sd) deg':>14} {head}    n")
    for name, r in rows.items():
        mean = f"{r['mean_deg']:.1f} ({r['sd_deg']:.1f})"
        within = " ".join(f"{r[f'within_{t}']:5.1f}%" for t in (10, 20, 30))
        print(f"{name:<52} {mean:>14} {within} {r['n']:>4}")
