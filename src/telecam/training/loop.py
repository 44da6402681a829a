"""The training loop: contrastive (Eq. 5) or regression, single process or DDP."""

from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from telecam.model.config import ModelConfig
from telecam.model.network import ViewpointScorer, build_network
from telecam.training.config import TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.distributed import rank_and_world
from telecam.training.loss import contrastive_loss, regression_loss, sample_candidates

__all__ = ["autocast", "train_network"]


def autocast(enabled: bool) -> contextlib.AbstractContextManager[object]:
    """bfloat16 autocast on the CPU when ``enabled``, else nothing."""
    if enabled:
        return torch.autocast("cpu", dtype=torch.bfloat16)
    return contextlib.nullcontext()


def _batches(n: int, batch: int, rng: np.random.Generator, rank: int, world: int) -> Iterator[torch.Tensor]:
    """This rank's share of each global batch of a fresh permutation (same on every rank)."""
    order = rng.permutation(n)
    for start in range(0, n, batch):
        chunk = order[start : start + batch]
        if len(chunk) < world:
            break
        yield torch.from_numpy(chunk[rank::world].copy())


def train_network(
    data: TrainingSet, model_config: ModelConfig, config: TrainConfig, init: nn.Module | None = None
) -> nn.Module:
    """Train a network of ``model_config.variant`` on ``data``; returns it in eval mode.

    ``init``: a network of the same config whose weights to start from (warm start, as the
    station's online trainer does from one round to the next); else a fresh one.

    Under ``torch.distributed`` (e.g. ``torchrun``), each rank trains on its share of every
    batch and DDP averages the gradients; every rank returns the same weights.
    """
    torch.manual_seed(config.seed)
    rank, world = rank_and_world()
    network = build_network(model_config)
    if init is not None:
        network.load_state_dict(init.state_dict())
    model: nn.Module = network
    if world > 1:
        model = nn.parallel.DistributedDataParallel(network)
    if not model_config.contrastive:
        keep = torch.nonzero(data.success).squeeze(1)
        data = data.subset(keep)
    opt = torch.optim.Adam(model.parameters(), lr=config.lr, weight_decay=config.weight_decay, fused=True)
    steps_per_epoch = max(1, math.ceil(len(data) / config.batch_size))
    total = config.epochs * steps_per_epoch
    decay = (config.lr_final / config.lr) ** (1.0 / max(1, total))
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=decay)
    rng = np.random.default_rng(config.seed)
    gen = torch.Generator().manual_seed(config.seed + 1 + rank)
    n = data.candidates.shape[1]
    bar = tqdm(range(config.epochs), desc=f"train {model_config.variant}", unit="epoch",
               disable=(not config.progress) or rank != 0 or None, leave=False)  # fmt: skip
    model.train()
    for _ in bar:
        total_loss, count = 0.0, 0
        for idx in _batches(len(data), config.batch_size, rng, rank, world):
            with autocast(config.bf16):
                if isinstance(network, ViewpointScorer):
                    pick, prob = sample_candidates(data.seen[idx], config.candidates, gen)
                    cand = torch.gather(
                        data.candidates[idx], 1, pick[..., None].expand(-1, -1, data.candidates.shape[2])
                    )
                    logits = model(data.state[idx], data.motion[idx], cand)
                    loss = contrastive_loss(
                        logits, data.target[idx].gather(1, pick), data.weight[idx].gather(1, pick), prob, n
                    )
                else:
                    loss = regression_loss(model(data.state[idx], data.motion[idx]), data.final_local[idx])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            sched.step()
            total_loss += float(loss.detach())
            count += 1
        bar.set_postfix(loss=f"{total_loss / max(count, 1):.4f}")
    network.eval()
    return network
