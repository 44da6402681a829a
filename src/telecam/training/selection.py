"""Model selection inside training: a held-out split of the training sequences and its measures.

The split is by sequence and stratified by task and success, so the held-out share has the
training set's mix of picks, places and failures; the test fold of a cross-validation never
takes part (:func:`telecam.training.cv.cross_validate` splits inside each fold's training part).
Each epoch, :func:`validation_measures` scores every candidate of every held-out sequence and
returns Eq. 5's loss (exact: all candidates, not a sample) and the mean angle error of the
argmax over the successful ones.
"""

from __future__ import annotations

import math
from typing import cast

import numpy as np
import torch
from torch import nn

from telecam.model.config import ModelConfig
from telecam.training.dataset import TrainingSet
from telecam.training.loss import contrastive_loss, regression_loss

__all__ = ["MIN_VALIDATION", "validation_measures", "validation_split"]

MIN_VALIDATION = 8
"""Fewer held-out sequences than this measure nothing: training then keeps every epoch's last weights."""


def validation_split(task: np.ndarray, success: np.ndarray, share: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices ``(train, held_out)`` (sorted) of ``S`` sequences with ``task`` ``(S,)`` ints and
    ``success`` ``(S,)`` bools: a ``share`` of each (task, success) stratum held out,
    seeded (``floor(share * size + 0.5)``: halves round up). No split (everything trains) when it
    would hold out fewer than :data:`MIN_VALIDATION`.

    >>> task, ok = np.array([0] * 60 + [1] * 40), np.array([True, False] * 50)
    >>> train, held = validation_split(task, ok, 0.2, seed=0)
    >>> len(train), len(held), int(task[held].sum()), int(ok[held].sum())
    (80, 20, 8, 10)
    >>> len(validation_split(task[:20], ok[:20], 0.2, seed=0)[1])
    0
    """
    n = len(task)
    everything = (np.arange(n), np.zeros(0, dtype=np.int64))
    if share <= 0 or n == 0:
        return everything
    rng = np.random.default_rng([seed, 7])
    held: list[np.ndarray] = []
    for t in np.unique(task):
        for ok in (False, True):
            members = np.flatnonzero((task == t) & (success == ok))
            k = math.floor(share * len(members) + 0.5)
            if k:
                held.append(rng.choice(members, size=k, replace=False))
    out = np.sort(np.concatenate(held)) if held else np.zeros(0, dtype=np.int64)
    if len(out) < MIN_VALIDATION:
        return everything
    return np.setdiff1d(np.arange(n), out), out


@torch.inference_mode()
def validation_measures(network: nn.Module, data: TrainingSet, chunk: int = 64) -> tuple[float, float]:
    """``(loss, mean_error_deg)`` of ``network`` on the held-out ``data``: Eq. 5 over all candidates
    (or the regression loss over the successful sequences), and the mean angle between the
    predicted view and tau_K over the successful sequences (NaN where there are none)."""
    from telecam.model.network import ViewpointScorer

    network.eval()
    losses, errors, weights = [], [], []
    n = data.candidates.shape[1]
    for start in range(0, len(data), chunk):
        part = data.subset(torch.arange(start, min(start + chunk, len(data)), device=data.state.device))
        if isinstance(network, ViewpointScorer):
            logits = network(part.state, part.motion, part.candidates).float()
            loss = contrastive_loss(logits, part.target, part.weight, torch.ones_like(logits), n)
            losses.append(float(loss) * len(part))
            weights.append(len(part))
            pred = part.directions[logits.argmax(1)]
        else:
            local = network(part.state, part.motion).float()
            ok = part.success
            if bool(ok.any()):
                losses.append(float(regression_loss(local[ok], part.final_local[ok])) * int(ok.sum()))
                weights.append(int(ok.sum()))
            world = torch.einsum("sij,sj->si", part.frame.double(), local.double()).cpu().numpy()
            region = cast(ModelConfig, network.config).region
            pred = torch.from_numpy(region.project(world)).to(part.final.device)
        cos = (pred.double() * part.final.double()).sum(1).clamp(-1.0, 1.0)
        errors.append(torch.rad2deg(torch.arccos(cos))[part.success].cpu())
    network.train()
    err = torch.cat(errors)
    mean_loss = sum(losses) / max(sum(weights), 1) if weights else float("nan")
    return mean_loss, float(err.mean()) if len(err) else float("nan")
