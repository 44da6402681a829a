"""Prediction error (paper Table 1): the angle between the predicted view and tau_K."""

from __future__ import annotations

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from telecam.model.config import ModelConfig
from telecam.model.network import ViewpointScorer
from telecam.model.search import mean_shift
from telecam.training.dataset import TrainingSet
from telecam.training.loop import autocast

__all__ = ["THRESHOLDS_DEG", "evaluate_network", "predict_directions", "summarize"]

THRESHOLDS_DEG = (10, 20, 30)


@torch.inference_mode()
def predict_directions(
    network: nn.Module, config: ModelConfig, data: TrainingSet, precision: str = "fp32"
) -> NDArray[np.float64]:
    """The predicted view (world unit direction from the target) of every sequence, ``(S, 3)``,
    by scoring every candidate (``precision`` ``fp32`` or ``bf16``, on the network's device): the
    best candidate refined as the predictor refines it (:func:`~telecam.model.search.mean_shift`)."""
    device = next(network.parameters()).device
    data = data.to(device)
    out = []
    for start in range(0, len(data), 64):
        sl = slice(start, start + 64)
        with autocast(precision, device):
            if isinstance(network, ViewpointScorer):
                logits = network(data.state[sl], data.motion[sl], data.candidates[sl]).float()
                dirs = data.directions.cpu().numpy()
                start = dirs[logits.argmax(1).cpu().numpy()]
                out.append(config.region.project(mean_shift(dirs, torch.sigmoid(logits).cpu().numpy(), start)))
            else:
                local = network(data.state[sl], data.motion[sl]).double()
                world = torch.einsum("sij,sj->si", data.frame[sl], local).cpu().numpy()
                out.append(config.region.project(world))
    return np.concatenate(out)


def summarize(errors_deg: NDArray[np.float64]) -> dict[str, float | int]:
    """``{"mean_deg", "sd_deg", "within_10", "within_20", "within_30", "n"}`` (within_* in percent).

    >>> summarize(np.array([5.0, 15.0]))
    {'mean_deg': 10.0, 'sd_deg': 7.0711, 'within_10': 50.0, 'within_20': 100.0, 'within_30': 100.0, 'n': 2}
    """
    e = np.asarray(errors_deg, dtype=np.float64)
    n = int(e.size)
    out: dict[str, float | int] = {
        "mean_deg": round(float(e.mean()), 4) if n else float("nan"),
        "sd_deg": round(float(e.std(ddof=1)), 4) if n > 1 else 0.0,
    }
    for t in THRESHOLDS_DEG:
        out[f"within_{t}"] = round(100.0 * float((e <= t).mean()), 4) if n else 0.0
    out["n"] = n
    return out


def evaluate_network(
    network: nn.Module, config: ModelConfig, data: TrainingSet, precision: str = "fp32"
) -> NDArray[np.float64]:
    """Errors in degrees over the successful sequences of ``data``, ``(n_success,)``."""
    pred = predict_directions(network, config, data, precision)
    truth = data.final.cpu().numpy()
    cos = np.clip(np.sum(pred * truth, axis=1), -1.0, 1.0)
    return np.degrees(np.arccos(cos))[data.success.cpu().numpy()]
