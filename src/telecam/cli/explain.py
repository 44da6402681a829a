"""``telecam explain``: the model's score of every candidate at a record's request, as a picture
(PNG, matplotlib) and as a Rerun recording (``--rerun``)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from telecam.errors import ConfigError, DataError

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add the ``explain`` subcommand."""
    p = sub.add_parser("explain", help="draw every candidate's score at a record's request (PNG, Rerun)")
    p.add_argument("--model", required=True, metavar="DIR", help="a checkpoint (telecam train --out)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--data", metavar="FILE.jsonl", help="telecam-sequence v1 records")
    src.add_argument("--db", metavar="FILE", help="a station database")
    p.add_argument("--id", nargs="+", required=True, metavar="ID", help="the record(s) to explain")
    p.add_argument("--out", metavar="FILE.png", help="the picture (several ids: FILE-ID.png each)")
    p.add_argument("--rerun", metavar="FILE.rrd", help="also a Rerun recording of the attempts (the rerun extra)")
    p.add_argument("--alternatives", type=int, default=3, help="distinct alternatives to mark (default 3)")
    p.add_argument("--separation", type=float, default=20.0, metavar="DEG",
                   help="the alternatives' least angle apart, degrees (default 20, the station's)")  # fmt: skip
    p.set_defaults(func=cmd_explain)


def cmd_explain(args: argparse.Namespace) -> int:
    from telecam.explain import explain, plot_explanation, write_recording
    from telecam.export.source import load_records
    from telecam.model.predictor import ViewpointPredictor

    if not args.out and not args.rerun:
        raise ConfigError("give --out FILE.png, --rerun FILE.rrd or both")
    source = args.data or args.db
    records = {s.id: s for s in load_records(source)}
    missing = [i for i in args.id if i not in records]
    if missing:
        shown = ", ".join(list(records)[:5]) + (", ..." if len(records) > 5 else "")
        raise DataError(f"no record with id {missing[0]!r}; its ids are: {shown}", where=source)
    seqs = [records[i] for i in args.id]
    predictor = ViewpointPredictor.load(args.model, precision="fp32", search="full")
    if args.out:
        out = Path(args.out)
        for seq in seqs:
            path = out if len(seqs) == 1 else out.with_name(f"{out.stem}-{seq.id}{out.suffix or '.png'}")
            e = explain(predictor, seq, alternatives=args.alternatives, min_separation_deg=args.separation)
            plot_explanation(e, path)
            print(f"{seq.id}: chosen theta {e.chosen_view.degrees[0]:.1f}, phi {e.chosen_view.degrees[1]:.1f} deg, "
                  f"score {e.scores[e.chosen]:.3f}, {e.error_deg:.1f} deg from the final view -> {path}")  # fmt: skip
    if args.rerun:
        videos = sum(1 for s in seqs if "video" in s.meta)
        path = write_recording(predictor, seqs, args.rerun, videos=Path(source).parent)
        print(f"wrote {path} ({len(seqs)} attempt(s), {videos} with the operator's video)")
    return 0
