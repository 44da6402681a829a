"""The training loop: contrastive (Eq. 5) or regression, single process or DDP, with model selection."""

from __future__ import annotations

import contextlib
import copy
import math
import os
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import torch
from torch import nn
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn
from tqdm import tqdm

from telecam.model.config import ModelConfig
from telecam.model.network import ViewpointScorer, build_network
from telecam.model.precision import resolve_device, resolve_precision
from telecam.training.config import TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.distributed import rank_and_world
from telecam.training.loss import contrastive_loss, regression_loss, sample_candidates
from telecam.training.selection import validation_measures, validation_split

__all__ = ["EpochRecord", "TrainResult", "autocast", "train_model", "train_network"]


def autocast(precision: str, device: torch.device | str = "cpu") -> contextlib.AbstractContextManager[object]:
    """bfloat16 autocast on ``device`` for ``precision`` ``bf16``, else nothing."""
    if precision == "bf16":
        return torch.autocast(torch.device(device).type, dtype=torch.bfloat16)
    return contextlib.nullcontext()


@dataclass(frozen=True)
class EpochRecord:
    """One epoch: the mean training loss, and on the held-out split (NaN without one) Eq. 5's loss
    and the mean angle error (degrees); ``seconds`` since training began."""

    epoch: int
    train_loss: float
    val_loss: float
    val_error_deg: float
    seconds: float
    run: str = "train"
    """``train`` (the run that picks the epoch) or ``refit`` (the run on every sequence)."""

    def to_json(self) -> dict[str, float | int | None]:
        """Plain JSON (NaN, where nothing was held out, as null)."""
        return {
            k: (None if isinstance(v, float) and not math.isfinite(v) else round(v, 6) if isinstance(v, float) else v)
            for k, v in self.__dict__.items()
        }


@dataclass(frozen=True)
class TrainResult:
    """A trained network (eval mode) and how it was chosen: ``best_epoch`` (1-based; the last
    epoch without a held-out split), the ``curve``, the split's size, precision and device."""

    network: nn.Module
    best_epoch: int
    curve: list[EpochRecord]
    train_sequences: int
    validation_sequences: int
    precision: str
    device: str
    stopped_early: bool
    seconds: float
    extra: dict[str, Any] = field(default_factory=dict)

    def info(self) -> dict[str, Any]:
        """What a checkpoint records of this training (``config.json``'s ``info.training``)."""
        return {
            "best_epoch": self.best_epoch, "epochs_run": len(self.curve), "stopped_early": self.stopped_early,
            "train_sequences": self.train_sequences, "validation_sequences": self.validation_sequences,
            "precision": self.precision, "device": self.device, "seconds": round(self.seconds, 3), **self.extra,
            "curve": [r.to_json() for r in self.curve],
        }  # fmt: skip


def _batches(n: int, batch: int, rng: np.random.Generator, rank: int, world: int) -> Iterator[torch.Tensor]:
    """This rank's share of each global batch of a fresh permutation (same on every rank)."""
    order = rng.permutation(n)
    for start in range(0, n, batch):
        chunk = order[start : start + batch]
        if len(chunk) < world:
            break
        yield torch.from_numpy(chunk[rank::world].copy())


Progress = Callable[[EpochRecord, int], None]
"""Called after each epoch with its record and the most epochs (e.g. to print the time left)."""


@dataclass
class _Fit:
    network: nn.Module
    curve: list[EpochRecord]
    best_epoch: int
    stopped_early: bool


def _fit(
    data: TrainingSet,
    held: TrainingSet | None,
    model_config: ModelConfig,
    config: TrainConfig,
    *,
    epochs: int,
    planned_epochs: int,
    precision: str,
    device: torch.device,
    init: nn.Module | None,
    on_epoch: Progress | None,
    start_time: float,
    label: str,
) -> _Fit:
    """One training run of at most ``epochs`` on ``data``; with ``held``, the epoch of the best
    held-out measure is kept (and training stops after ``config.patience`` epochs without one).
    The learning rate decays from ``lr`` to ``lr_final`` over ``planned_epochs``."""
    torch.manual_seed(config.seed)
    rank, world = rank_and_world()
    network = build_network(model_config)
    if init is not None:
        network.load_state_dict(init.state_dict())
    network.to(device)
    model: nn.Module = network
    if world > 1:
        ids = [device.index] if device.type == "cuda" else None
        model = nn.parallel.DistributedDataParallel(network, device_ids=ids)
    opt = torch.optim.Adam(
        model.parameters(), lr=config.lr, weight_decay=config.weight_decay, fused=device.type in ("cpu", "cuda")
    )
    averaged = _averaged(network, config.ema)
    steps_per_epoch = max(1, math.ceil(len(data) / config.batch_size))
    decay = (config.lr_final / config.lr) ** (1.0 / max(1, planned_epochs * steps_per_epoch))
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=decay)
    rng = np.random.default_rng(config.seed)
    gen = torch.Generator().manual_seed(config.seed + 1 + rank)
    n = data.candidates.shape[1]
    bar = tqdm(range(epochs), desc=f"{label} {model_config.variant}", unit="epoch",
               disable=(not config.progress) or rank != 0 or None, leave=False)  # fmt: skip
    curve: list[EpochRecord] = []
    best: tuple[float, int, dict[str, torch.Tensor]] | None = None
    stopped_early = False
    model.train()
    for epoch in bar:
        total_loss, count = 0.0, 0
        for idx in _batches(len(data), config.batch_size, rng, rank, world):
            idx = idx.to(device)
            state, motion = _jitter(data.state[idx], config.input_noise), _jitter(data.motion[idx], config.input_noise)
            with autocast(precision, device):
                if isinstance(network, ViewpointScorer):
                    pick, prob = sample_candidates(data.seen[idx].cpu(), config.candidates, gen)
                    pick, prob = pick.to(device), prob.to(device)
                    cand = torch.gather(
                        data.candidates[idx], 1, pick[..., None].expand(-1, -1, data.candidates.shape[2])
                    )
                    logits = model(state, motion, cand)
                    loss = contrastive_loss(
                        logits, data.target[idx].gather(1, pick), data.weight[idx].gather(1, pick), prob, n
                    )
                else:
                    loss = regression_loss(model(state, motion), data.final_local[idx])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            sched.step()
            if averaged is not None:
                averaged.update_parameters(network)
            total_loss += float(loss.detach())
            count += 1
        kept = network if averaged is None else averaged.module
        val_loss, val_error = (float("nan"), float("nan"))
        if held is not None:
            with autocast(precision, device):
                val_loss, val_error = validation_measures(kept, held)
        record = EpochRecord(epoch + 1, total_loss / max(count, 1), val_loss, val_error,
                             time.perf_counter() - start_time, label)  # fmt: skip
        curve.append(record)
        if on_epoch is not None and rank == 0:
            on_epoch(record, epochs)
        bar.set_postfix(loss=f"{record.train_loss:.4f}", val=f"{record.val_error_deg:.1f}deg")
        if held is None:
            continue
        measure = val_loss if config.select == "loss" or not math.isfinite(val_error) else val_error
        measure = measure if math.isfinite(measure) else math.inf  # a NaN never wins, nor blocks a later epoch
        if best is None or measure < best[0]:
            best = (measure, epoch + 1, copy.deepcopy(kept.state_dict()))
        elif config.patience and epoch + 1 - best[1] >= config.patience:
            stopped_early = True
            break
    if best is not None:
        network.load_state_dict(best[2])
    elif averaged is not None:
        network.load_state_dict(averaged.module.state_dict())
    network.eval()
    return _Fit(network, curve, best[1] if best is not None else len(curve), stopped_early)


def _jitter(x: torch.Tensor, sd: float) -> torch.Tensor:
    """``x`` plus Gaussian noise of standard deviation ``sd`` (the features are scaled to O(1)); ``x`` for 0."""
    return x + sd * torch.randn_like(x) if sd > 0.0 else x


def _averaged(network: nn.Module, decay: float) -> AveragedModel | None:
    """An exponential moving average of ``network``'s weights (``decay`` per step; 0: none)."""
    if decay <= 0.0:
        return None
    return AveragedModel(network, multi_avg_fn=get_ema_multi_avg_fn(decay), use_buffers=True)


def train_model(
    data: TrainingSet,
    model_config: ModelConfig,
    config: TrainConfig,
    init: nn.Module | None = None,
    on_epoch: Progress | None = None,
) -> TrainResult:
    """Train a network of ``model_config.variant`` on ``data`` with model selection (see
    :class:`~telecam.training.config.TrainConfig`); returns it in eval mode with its curve.

    With a held-out split, the first run trains on the rest and picks the epoch; with
    ``config.refit`` a second run then trains on every sequence for that many epochs (the same
    learning-rate schedule), so that selection costs no data. ``on_epoch`` sees both runs.

    ``init``: a network of the same config whose weights to start from (warm start, as the
    station's online trainer does from one round to the next); else a fresh one.

    Under ``torch.distributed`` (e.g. ``torchrun``), each rank trains on its share of every
    batch and DDP averages the gradients; every rank holds the whole held-out split, so every
    rank picks the same epoch and returns the same weights.
    """
    start_time = time.perf_counter()
    device = resolve_device(config.device)
    if device.type == "cuda" and rank_and_world()[1] > 1:  # one GPU per torchrun rank
        device = torch.device("cuda", int(os.environ.get("LOCAL_RANK", "0")))
        torch.cuda.set_device(device)
    precision = resolve_precision(config.precision, device, training=True)
    if not model_config.contrastive:
        data = data.subset(torch.nonzero(data.success).squeeze(1))
    # the split is of the recorded sequences; a derived request goes where its origin goes, and the
    # held-out part is the recorded requests alone
    recorded = data.recorded()
    train_idx, held_idx = validation_split(
        recorded.task.numpy(), recorded.success.numpy(), config.validation, config.seed
    )
    held = recorded.subset(torch.from_numpy(held_idx)).to(device) if len(held_idx) else None
    common = dict(planned_epochs=config.epochs, precision=precision, device=device, init=init,
                  on_epoch=on_epoch, start_time=start_time)  # fmt: skip
    train = data if held is None else data.from_origins(recorded.origin[train_idx])
    first = _fit(train.to(device), held, model_config, config,
                 epochs=config.epochs, label="train", **common)  # type: ignore[arg-type]  # fmt: skip
    refit = held is not None and config.refit
    if refit:
        final = _fit(data.to(device), None, model_config, config, epochs=first.best_epoch, label="refit",
                     **common)  # type: ignore[arg-type]  # fmt: skip
        network = final.network
    else:
        network = first.network
    return TrainResult(
        network=network,
        best_epoch=first.best_epoch,
        curve=first.curve,
        train_sequences=len(recorded) if refit else len(train_idx),
        validation_sequences=0 if held is None else len(held),
        precision=precision,
        device=str(device),
        stopped_early=first.stopped_early,
        seconds=time.perf_counter() - start_time,
        extra={"refit": refit, "derived_requests": int((data if refit else train).derived.sum())},
    )


def train_network(
    data: TrainingSet, model_config: ModelConfig, config: TrainConfig, init: nn.Module | None = None
) -> nn.Module:
    """The network of :func:`train_model` alone."""
    return train_model(data, model_config, config, init).network
