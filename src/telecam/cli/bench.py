"""``telecam bench``: the model's speed figures (prediction latency, cross-validation time)."""

from __future__ import annotations

import argparse
import json

from telecam.cli.options import precision_arg
from telecam.model.precision import PRECISIONS
from telecam.model.search import SEARCHES

__all__ = ["register"]

TOPICS = ("predict", "cv")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="prediction latency and cross-validation time on this machine")
    p.add_argument("topics", nargs="*", choices=TOPICS, default=list(TOPICS), metavar="TOPIC",
                   help=f"what to measure: {', '.join(TOPICS)} (default: all)")  # fmt: skip
    p.add_argument(
        "--model", metavar="DIR", help="time this checkpoint instead of an untrained network of the same size"
    )
    p.add_argument("--sequences", type=int, default=400, help="simulated sequences for cv (default 400)")
    p.add_argument("--repeats", type=int, default=2000, help="predictions to time")
    p.add_argument("--style", default="steady", help="simulated operator style of the data")
    p.add_argument("--threads", type=int, metavar="N", help="torch threads (default: torch's, one per core)")
    precision_arg(p, PRECISIONS, note="; for cv, int8 trains as auto")
    p.add_argument("--search", choices=SEARCHES, default="coarse", help="prediction search (default coarse)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(func=cmd_bench)


def cmd_bench(args: argparse.Namespace) -> int:
    import torch

    from telecam.data.state import ManipulationState
    from telecam.errors import ConfigError
    from telecam.model.predictor import ViewpointPredictor
    from telecam.operators import generate
    from telecam.training.bench import bench_cv, bench_predict
    from telecam.training.report import format_table

    if args.threads is not None:
        if not 1 <= args.threads <= 256:
            raise ConfigError(f"--threads must be in [1, 256], got {args.threads}")
        torch.set_num_threads(args.threads)
    from telecam.cli.options import cv_jobs
    from telecam.model.config import ModelConfig
    from telecam.model.network import build_network
    from telecam.model.precision import describe
    from telecam.training.bench import search_agreement

    out: dict = {"machine": describe(args.precision)}
    if "predict" in args.topics:
        states = [ManipulationState.of(s) for s in generate(200, seed=123, style=args.style)]
        if args.model:
            predictor = ViewpointPredictor.load(args.model, precision=args.precision, search=args.search)
        else:
            torch.manual_seed(0)
            cfg = ModelConfig()
            predictor = ViewpointPredictor(build_network(cfg), cfg, precision=args.precision, search=args.search)
        out["predict"] = bench_predict(states, predictor, repeats=args.repeats)
        out["predict"]["agreement"] = search_agreement(predictor, states)
    if "cv" in args.topics:
        train_precision = args.precision if args.precision != "int8" else "auto"
        out["cv"] = bench_cv(
            generate(args.sequences, seed=0, style=args.style), precision=train_precision, jobs=cv_jobs(None)
        )
    if args.json:
        print(json.dumps(out))
        return 0
    print(out["machine"])
    if "predict" in out:
        p, a = out["predict"], out["predict"]["agreement"]
        print(
            f"predict: p50 {p['p50_ms']:.3f} ms, p99 {p['p99_ms']:.3f} ms, mean {p['mean_ms']:.3f} ms "
            f"({p['precision']}, {p['search']} search scoring {p['scored_mean']:.0f} of {p['candidates']} "
            f"feasible candidates; symmetry {p['symmetry']}, {p['threads']} threads, {p['repeats']} predictions)"
        )
        print(f"  the same best view as a float32 full scan: {a['same_top1']:.1f} % of {a['states']} states "
              f"(angle to it: mean {a['mean_deg']:.2f}, max {a['max_deg']:.1f} deg)"
              f"{'' if args.model else ' (an untrained network: pass --model for a trained one)'}")  # fmt: skip
    if "cv" in out:
        c = out["cv"]
        print(f"cv: {c['seconds']:.1f} s for {c['sequences']} sequences, {c['folds']} folds, 3 variants "
              f"(trained in {c['precision']}, {c['jobs']} models at once)")  # fmt: skip
        print(format_table(c["results"]))
    return 0
