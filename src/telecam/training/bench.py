"""Benchmarks of the model: prediction latency and cross-validation time (``telecam bench``)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.model.config import ModelConfig
from telecam.model.network import build_network
from telecam.model.predictor import ViewpointPredictor
from telecam.training.config import TrainConfig
from telecam.training.cv import cross_validate

__all__ = ["bench_cv", "bench_predict"]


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
        "n_sphere": predictor.config.n_sphere,
        "symmetry": sorted({int(s.target.symmetry) for s in states}),
        "threads": torch.get_num_threads(),
        "repeats": repeats,
    }


def bench_cv(sequences: Sequence[ControlSequence], folds: int = 5, seed: int = 0) -> dict[str, Any]:
    """Wall time of ``telecam cv`` (all three variants) on ``sequences``, with its results."""
    t0 = time.perf_counter()
    result = cross_validate(sequences, folds=folds, seed=seed, train_config=TrainConfig(seed=seed, progress=False))
    return {
        "seconds": round(time.perf_counter() - t0, 2),
        "sequences": len(sequences),
        "folds": folds,
        "results": result,
    }
