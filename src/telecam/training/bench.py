"""Benchmarks of the model: prediction latency and cross-validation time (``telecam bench``)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.model.config import VARIANTS, ModelConfig
from telecam.model.network import build_network
from telecam.model.predictor import ViewpointPredictor
from telecam.training.config import TrainConfig
from telecam.training.cv import cross_validate

__all__ = ["bench_cv", "bench_predict", "search_agreement"]


def bench_predict(
    states: Sequence[ManipulationState],
    predictor: ViewpointPredictor | None = None,
    repeats: int = 2000,
    warmup: int = 50,
) -> dict[str, Any]:
    """Latency of one in-process prediction (top-5) over ``states`` in turn, in milliseconds.

    Without ``predictor``, an untrained network of the configured size (the cost does not
    depend on the weights).
    """
    if predictor is None:
        cfg = ModelConfig()
        torch.manual_seed(0)
        predictor = ViewpointPredictor(build_network(cfg), cfg)
    scored = [predictor.best(states[i], 5)[2] for i in range(min(len(states), 50))]
    for i in range(warmup):
        predictor.predict(states[i % len(states)], top_k=5)
    times = np.empty(repeats)
    for i in range(repeats):
        t0 = time.perf_counter()
        predictor.predict(states[i % len(states)], top_k=5)
        times[i] = time.perf_counter() - t0
    ms = times * 1e3
    return {
        "p50_ms": round(float(np.percentile(ms, 50)), 4),
        "p99_ms": round(float(np.percentile(ms, 99)), 4),
        "mean_ms": round(float(ms.mean()), 4),
        "candidates": len(predictor.candidates),
        "scored_mean": round(float(np.mean(scored)), 1),
        "search": predictor.search,
        "precision": predictor.precision,
        "n_sphere": predictor.config.n_sphere,
        "symmetry": sorted({int(s.target.symmetry) for s in states}),
        "threads": torch.get_num_threads(),
        "repeats": repeats,
    }


def search_agreement(predictor: ViewpointPredictor, states: Sequence[ManipulationState]) -> dict[str, Any]:
    """How often ``predictor`` (its precision and search) picks the view that a float32 scan of
    every candidate picks, over ``states``; and the angle between the two (degrees)."""
    from telecam.geometry.distance import angle_between

    reference = ViewpointPredictor(predictor.network, predictor.config, precision="fp32", search="full")
    dirs = predictor.candidates.directions
    got = np.array([predictor.best(s)[0][0] for s in states])
    want = np.array([reference.best(s)[0][0] for s in states])
    angles = np.degrees(angle_between(dirs[got], dirs[want]))
    return {
        "states": len(states),
        "same_top1": round(100.0 * float(np.mean(got == want)), 2),
        "mean_deg": round(float(np.mean(angles)), 3),
        "max_deg": round(float(np.max(angles)), 2),
    }


def bench_cv(
    sequences: Sequence[ControlSequence], folds: int = 5, seed: int = 0, precision: str = "auto", jobs: int = 1
) -> dict[str, Any]:
    """Wall time of ``telecam cv`` (Table 1's three variants, default training) on ``sequences``."""
    from telecam.model.precision import resolve_precision

    t0 = time.perf_counter()
    tcfg = TrainConfig(seed=seed, progress=False, precision=precision)
    result = cross_validate(sequences, folds=folds, seed=seed, variants=VARIANTS, train_config=tcfg, jobs=jobs)
    return {
        "precision": resolve_precision(precision, training=True),
        "seconds": round(time.perf_counter() - t0, 2),
        "sequences": len(sequences),
        "folds": folds,
        "jobs": jobs,
        "results": result,
    }
