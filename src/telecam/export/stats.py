"""Feature statistics as LeRobot v3.0 keeps them (``meta/stats.json``, the episodes' ``stats/*``).

Per episode and numeric feature: ``min``, ``max``, ``mean``, ``std`` (population), ``count`` (the
frames) and the quantiles ``q01 q10 q50 q90 q99`` over the frames, one value per column
(LeRobot's ``compute_episode_stats``; its quantiles come from a 5000-bin histogram, these from
:func:`numpy.quantile`, equal to within a bin). The dataset's are aggregated the way LeRobot's
``aggregate_stats`` does: min of mins, max of maxes, the count-weighted mean, the pooled
variance, the count-weighted mean of each quantile.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from telecam.errors import DataError

__all__ = ["QUANTILES", "aggregate_stats", "feature_stats", "to_json"]

QUANTILES = (0.01, 0.10, 0.50, 0.90, 0.99)
"""LeRobot's ``DEFAULT_QUANTILES``; keys ``q01 q10 q50 q90 q99``."""

Stats = dict[str, NDArray[np.float64]]


def _key(q: float) -> str:
    return f"q{round(q * 100):02d}"


def feature_stats(values: NDArray[np.generic]) -> Stats:
    """The statistics of one feature over an episode's frames, ``values`` ``(F,)`` or ``(F, D)``;
    each statistic has shape ``(D,)`` (``(1,)`` for a scalar feature), ``count`` ``(1,)``.

    >>> s = feature_stats(np.array([1.0, 2.0, 3.0]))
    >>> s["mean"].tolist(), s["count"].tolist(), s["q50"].tolist()
    ([2.0], [3], [2.0])
    """
    a = np.asarray(values, dtype=np.float64)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[0] < 1:
        raise DataError(f"statistics need (frames, columns) values with a frame, got shape {a.shape}")
    out: Stats = {
        "min": a.min(axis=0),
        "max": a.max(axis=0),
        "mean": a.mean(axis=0),
        "std": a.std(axis=0),
        "count": np.array([a.shape[0]], dtype=np.int64),
    }
    for q in QUANTILES:
        out[_key(q)] = np.quantile(a, q, axis=0) if a.shape[0] >= 2 else a.mean(axis=0)
    return out


def aggregate_stats(episodes: Sequence[Mapping[str, Stats]]) -> dict[str, Stats]:
    """The dataset's statistics from its episodes' (LeRobot's ``aggregate_stats``).

    >>> a, b = feature_stats(np.array([0.0, 2.0])), feature_stats(np.array([4.0, 6.0]))
    >>> s = aggregate_stats([{"x": a}, {"x": b}])["x"]
    >>> s["mean"].tolist(), s["std"].tolist(), s["count"].tolist()
    ([3.0], [2.23606797749979], [4])
    """
    keys = list(dict.fromkeys(k for ep in episodes for k in ep))
    out: dict[str, Stats] = {}
    for key in keys:
        parts = [ep[key] for ep in episodes if key in ep]
        counts = np.stack([p["count"] for p in parts]).astype(np.float64)  # (E, 1)
        total = counts.sum(axis=0)
        means = np.stack([p["mean"] for p in parts])
        mean = (means * counts).sum(axis=0) / total
        var = ((np.stack([p["std"] for p in parts]) ** 2 + (means - mean) ** 2) * counts).sum(axis=0) / total
        agg: Stats = {
            "min": np.min(np.stack([p["min"] for p in parts]), axis=0),
            "max": np.max(np.stack([p["max"] for p in parts]), axis=0),
            "mean": mean,
            "std": np.sqrt(var),
            "count": total.astype(np.int64),
        }
        for q in QUANTILES:
            agg[_key(q)] = (np.stack([p[_key(q)] for p in parts]) * counts).sum(axis=0) / total
        out[key] = agg
    return out


def to_json(stats: Mapping[str, Stats]) -> dict[str, dict[str, list[float] | list[int]]]:
    """Plain lists for ``meta/stats.json``.

    >>> to_json({"x": feature_stats(np.array([1.0, 3.0]))})["x"]["max"]
    [3.0]
    """
    return {k: {name: np.asarray(v).tolist() for name, v in s.items()} for k, s in stats.items()}
