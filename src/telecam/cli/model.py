"""``telecam train | evaluate | cv | predict``: the viewpoint prediction model's commands."""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import replace
from typing import Any

from telecam.cli.options import (
    cpu_summary,
    cv_jobs,
    device_name,
    input_args,
    model_config,
    precision_args,
    train_args,
    train_config,
)  # fmt: skip
from telecam.data.jsonl import read_sequences
from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.errors import DataError
from telecam.model.config import VARIANTS
from telecam.model.precision import PRECISIONS
from telecam.model.search import SEARCHES
from telecam.training.config import ROWS

__all__ = ["load_sequences", "register"]


def load_sequences(path: str, skip_invalid: bool) -> list[ControlSequence]:
    """Read a JSONL file; with ``skip_invalid`` report (on stderr) how many records were skipped."""
    result = read_sequences(path, skip_invalid=skip_invalid)
    if result.skipped:
        print(f"skipped {len(result.skipped)} invalid record(s); first: {result.skipped[0]}", file=sys.stderr)
    if not result.sequences:
        raise DataError("no valid sequences", where=path)
    return result.sequences


def _data_args(p: argparse.ArgumentParser, required: bool = True) -> None:
    p.add_argument("--data", required=required, metavar="FILE.jsonl", help="telecam-sequence v1 records")
    p.add_argument(
        "--skip-invalid", action="store_true", help="skip bad records (and say how many) instead of stopping"
    )


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train a viewpoint prediction model")
    _data_args(p, required=False)
    p.add_argument("--db", metavar="FILE", help="train on the records of a station database instead of --data")
    p.add_argument("--variant", choices=VARIANTS, default="contrastive-2s")
    input_args(p)
    train_args(p)
    p.add_argument("--out", required=True, metavar="DIR", help="checkpoint folder to write")
    p.set_defaults(func=cmd_train)

    p = sub.add_parser("evaluate", help="prediction error of a model on records (Table 1's measures)")
    p.add_argument("--model", required=True, metavar="DIR")
    _data_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plots", metavar="DIR", help="also write the error histogram and the error by task and phase")
    p.set_defaults(func=cmd_evaluate)

    p = sub.add_parser("cv", help="k-fold cross-validation of the three variants (Table 1)")
    _data_args(p)
    p.add_argument("--folds", type=int, default=5)
    p.add_argument(
        "--jobs",
        type=int,
        default=None,
        help="models trained at once, in worker processes (default: one per 2 cores, at most 2)",
    )
    train_args(p)
    p.add_argument(
        "--variants",
        nargs="+",
        choices=ROWS,
        default=list(ROWS),
        help="rows to compare (default all; paper: Contrastive-2s on exactly the paper's inputs)",
    )
    input_args(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--plots", metavar="DIR", help="also write every row's training curve per fold (PNG, CSV)")
    p.set_defaults(func=cmd_cv)

    p = sub.add_parser("predict", help="the best views for each record's state, one JSON line per record")
    p.add_argument("--model", required=True, metavar="DIR")
    _data_args(p)
    p.add_argument(
        "--top-k",
        type=int,
        default=1,
        help="views per record; past the best, the coarse search ranks what it scored (--search full: exact)",
    )
    precision_args(p, PRECISIONS)
    p.add_argument(
        "--search",
        choices=SEARCHES,
        default="coarse",
        help="coarse: score a spread subset, then refine around the best (default); full: every candidate",
    )
    p.add_argument("--json", action="store_true", help="JSON lines (the default; kept for symmetry)")
    p.set_defaults(func=cmd_predict)


def _records(args: argparse.Namespace) -> list[ControlSequence]:
    if getattr(args, "db", None):
        from telecam.data.sqlite import SequenceStore

        with SequenceStore(args.db, readonly=True) as store:
            seqs = store.sequences()
        if not seqs:
            raise DataError("no recorded sequences", where=args.db)
        return seqs
    if not args.data:
        raise DataError("give --data FILE.jsonl or --db FILE")
    return load_sequences(args.data, args.skip_invalid)


def cmd_train(args: argparse.Namespace) -> int:
    from telecam.model.checkpoint import save_checkpoint
    from telecam.model.precision import describe
    from telecam.training import distributed
    from telecam.training.layouts import fit
    from telecam.training.plots import write_training_curves

    seqs = _records(args)
    tcfg = train_config(args)
    mcfg = model_config(args, args.variant)
    distributed.start_distributed()
    try:
        rank, world = distributed.rank_and_world()
        if rank == 0 and tcfg.progress:
            print(describe(tcfg.precision, device_name(tcfg.device), training=True), file=sys.stderr)
        result, layout = fit(seqs, mcfg, replace(tcfg, progress=tcfg.progress and rank == 0))
        mcfg = layout.config
        agree = distributed.replicas_agree(result.network)
        if rank == 0:
            info = {"train": tcfg.to_json(), "sequences": len(seqs), "data": args.data or args.db, "version": 0,
                    "world_size": world, "replicas_agree": agree, "training": result.info(),
                    "cpu": cpu_summary()}  # fmt: skip
            out = save_checkpoint(args.out, result.network, mcfg, info)
            write_training_curves(result.curve, out, result.best_epoch)
            held = result.validation_sequences
            chosen = (f"epoch {result.best_epoch} of {len(result.curve)} run, chosen on {held} held-out sequences"
                      if held else f"{len(result.curve)} epochs, no held-out split")  # fmt: skip
            print(f"trained {args.variant} on {len(seqs)} sequences ({world} process(es), {result.precision} on "
                  f"{result.device}, {result.seconds:.1f} s; {chosen}; {layout.summary()}) -> {out}")  # fmt: skip
    finally:
        distributed.finish_distributed()
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from telecam.model.checkpoint import load_checkpoint
    from telecam.training.dataset import TrainingSet
    from telecam.training.evaluate import evaluate_network, summarize

    net, cfg, _ = load_checkpoint(args.model)
    seqs = load_sequences(args.data, args.skip_invalid)
    errors = evaluate_network(net, cfg, TrainingSet.build(seqs, cfg, along=0))
    result = summarize(errors)
    if args.plots:
        from telecam.training.plots import evaluation_labels, write_evaluation_plots

        write_evaluation_plots(errors, *evaluation_labels(seqs), args.plots)
    print(json.dumps(result) if args.json else _table_with_ceiling({cfg.variant: result}, seqs))
    return 0


def _table_with_ceiling(rows: dict[str, Any], seqs: list[ControlSequence]) -> str:
    """The table of ``rows`` and, for records of simulated operators (whose rule is in ``meta``),
    the oracle's row beneath them: the most likely view of the operator's rule."""
    from telecam.operators import ceiling
    from telecam.training.report import format_table

    try:
        oracle = ceiling(seqs)
    except DataError:  # records of people, or of operators that do not store their rule
        return format_table(rows)
    note = "(oracle: the operators' most likely view, from their rule in the records' meta: a ceiling in practice)"
    return f"{format_table({**rows, 'oracle': oracle})}\n{note}"


def cmd_cv(args: argparse.Namespace) -> int:
    import time

    from telecam.model.precision import describe
    from telecam.training.cv import cross_validate

    seqs = load_sequences(args.data, args.skip_invalid)
    tcfg = replace(train_config(args), progress=False)
    if not args.quiet:
        print(describe(tcfg.precision, device_name(tcfg.device), training=True), file=sys.stderr)
    start = time.perf_counter()
    curves: dict[str, Any] | None = {} if args.plots else None
    result: dict[str, Any] = cross_validate(seqs, folds=args.folds, seed=args.seed, variants=args.variants,
                                            model_config=model_config(args), train_config=tcfg,
                                            progress=not args.quiet, jobs=cv_jobs(args.jobs),
                                            curves=curves)  # fmt: skip
    if curves is not None:
        from telecam.training.plots import write_cv_curves

        write_cv_curves(curves, args.plots)
    seconds = time.perf_counter() - start
    if args.json:
        print(json.dumps(result))
        return 0
    print(_table_with_ceiling(result, seqs))
    epochs = ", ".join(f"{k} {v['best_epoch_mean']:.1f}" for k, v in result.items())
    from telecam.training.cv import CHOOSER, row_config, rows_with_choice

    choosing = rows_with_choice({k: row_config(model_config(args), k) for k in result}, tcfg)
    layouts = ""
    if choosing:  # one choice per fold, the same for every row that has one
        world = result[choosing[0]]["world_folds"]
        layouts = f"; world features chosen in {world} of {args.folds} folds (by {CHOOSER}, for {', '.join(choosing)})"
    print(f"({args.folds} folds in {seconds:.1f} s; mean epoch kept: {epochs}{layouts})")
    return 0


def cmd_predict(args: argparse.Namespace) -> int:
    from telecam.model.predictor import ViewpointPredictor

    device = "cpu" if args.precision == "int8" else args.device  # int8 runs on the CPU
    predictor = ViewpointPredictor.load(args.model, precision=args.precision, search=args.search, device=device)
    if args.top_k < 1:
        raise DataError(f"--top-k must be >= 1, got {args.top_k}")
    for seq in load_sequences(args.data, args.skip_invalid):
        views = predictor.predict(ManipulationState.of(seq), args.top_k)
        row = {
            "id": seq.id,
            "views": [
                {"theta": round(v.view.degrees[0], 3), "phi": round(v.view.degrees[1], 3),
                 "position": [round(float(x), 6) for x in v.position], "score": round(v.score, 6)}
                for v in views
            ],
        }  # fmt: skip
        print(json.dumps(row))
    return 0
