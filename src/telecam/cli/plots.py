"""``telecam plots``: a checkpoint's training curves and, on records, its evaluation plots (PNG, CSV)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from telecam.errors import DataError

__all__ = ["register"]


def register(sub: Any) -> None:
    """Add the ``plots`` subcommand."""
    p = sub.add_parser("plots", help="a checkpoint's training curves and (--data) its error plots, PNG and CSV")
    p.add_argument("--model", required=True, metavar="DIR", help="a checkpoint (telecam train --out)")
    p.add_argument("--data", metavar="FILE.jsonl", help="also the error histogram and the error by task and phase")
    p.add_argument("--out", metavar="DIR", help="where to write them (default: the checkpoint's folder)")
    p.add_argument("--skip-invalid", action="store_true", help="skip bad records instead of stopping")
    p.set_defaults(func=cmd_plots)


def cmd_plots(args: argparse.Namespace) -> int:
    from telecam.export.source import load_records
    from telecam.model.checkpoint import load_checkpoint
    from telecam.training.plots import evaluation_labels, write_evaluation_plots, write_training_curves

    net, cfg, info = load_checkpoint(args.model)
    out = Path(args.out or args.model)
    training = info.get("training") or {}
    if training.get("curve"):
        for path in write_training_curves(training["curve"], out, training.get("best_epoch")):
            print(path)
    elif not args.data:
        raise DataError("the checkpoint keeps no training curve; give --data FILE.jsonl for its error plots",
                        where=str(args.model))  # fmt: skip
    if args.data:
        from telecam.training.dataset import TrainingSet
        from telecam.training.evaluate import evaluate_network

        seqs = load_records(args.data, skip_invalid=args.skip_invalid)
        errors = evaluate_network(net, cfg, TrainingSet.build(seqs, cfg, along=0))
        if errors.size == 0:
            raise DataError("no successful record: the errors are measured on successful ones", where=args.data)
        for path in write_evaluation_plots(errors, *evaluation_labels(seqs), out):
            print(path)
    return 0
