"""k-fold cross-validation of the three variants (paper Table 1)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
import torch
from tqdm import tqdm

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError
from telecam.model.config import VARIANTS, ModelConfig
from telecam.training.config import TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.evaluate import evaluate_network, summarize
from telecam.training.loop import train_network

__all__ = ["cross_validate", "fold_indices"]


def fold_indices(n: int, folds: int, seed: int) -> list[np.ndarray]:
    """A seeded split of ``range(n)`` into ``folds`` near-equal test folds.

    >>> [len(f) for f in fold_indices(10, 3, 0)]
    [4, 3, 3]
    """
    if folds < 2 or folds > n:
        raise ConfigError(f"need 2 <= folds <= number of sequences ({n}), got {folds}")
    return [np.sort(f) for f in np.array_split(np.random.default_rng(seed).permutation(n), folds)]


def cross_validate(
    sequences: Sequence[ControlSequence],
    *,
    folds: int = 5,
    seed: int = 0,
    variants: Sequence[str] = VARIANTS,
    model_config: ModelConfig | None = None,
    train_config: TrainConfig | None = None,
    progress: bool = False,
) -> dict[str, dict[str, float | int]]:
    """Per variant, the summary of the test errors pooled over the folds."""
    base = model_config or ModelConfig()
    tcfg = train_config or TrainConfig(seed=seed)
    data = TrainingSet.build(sequences, base)  # features do not depend on the variant
    splits = fold_indices(len(sequences), folds, seed)
    errors: dict[str, list[np.ndarray]] = {v: [] for v in variants}
    bar = tqdm(total=folds * len(variants), desc="cv", unit="model", disable=(not progress) or None, leave=False)
    for k, test in enumerate(splits):
        train_idx = torch.from_numpy(np.setdiff1d(np.arange(len(sequences)), test))
        test_set = data.subset(torch.from_numpy(test))
        for v in variants:
            cfg = replace(base, variant=v)
            net = train_network(data.subset(train_idx), cfg, replace(tcfg, seed=tcfg.seed + k))
            errors[v].append(evaluate_network(net, cfg, test_set, tcfg.bf16))
            bar.update()
    bar.close()
    return {v: summarize(np.concatenate(errors[v])) for v in variants}
