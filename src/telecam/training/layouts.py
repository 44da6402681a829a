"""The input layout chosen per operator, on a held-out share of their own records.

Whether the ``world`` features (where the target and the candidate lie in the world, not in the
target's frame: :mod:`telecam.model.features`) help depends on the operator. For one who
chooses views fixed in the world (the frozen family ``anchored``, the tuning families
``halves``, ``courier``, ``two_stage``) they are worth 30-60 points within 10 deg; for one who
chooses in the target's and the gripper's frames they cost 1-2 deg (docs/model.md). So no fixed
default suits every operator, and the choice is made the way the epoch is chosen
(:mod:`telecam.training.selection`): each option is trained on all but a stratified
:data:`CHOICE_SHARE` of the training sequences (their recorded requests alone, without the
requests along the flights: a seventh of the work, and the same choice in 24 of 25 folds of the
tuning families; docs/model.md), every
candidate of the held-out recorded requests is scored, and the option with the lower held-out
mean angle error is kept (the paired t-statistic of the difference, :func:`paired_t`, is
recorded beside it: how sure the choice is); the chosen layout is then trained on every sequence
(:func:`fit`). The test fold of a cross-validation never takes part
(:func:`telecam.training.cv.cross_validate` calls :func:`choose_layout` on each fold's training
part, once for every row).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import torch
from torch import nn

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.model.config import ModelConfig
from telecam.model.features import DEFAULT_ABLATE
from telecam.training.config import TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.evaluate import evaluate_network
from telecam.training.loop import Progress, TrainResult, train_model
from telecam.training.selection import validation_split

__all__ = [
    "CHOICE_SHARE", "HOW", "LayoutChoice", "choose_layout", "fit", "layout_name", "layout_options",
    "paired_t", "train_chosen",
]  # fmt: skip

CHOICE_SHARE = 0.15
"""The share of the training sequences held out to choose the layout (by sequence, stratified
by task and success, as :func:`~telecam.training.selection.validation_split` does)."""

HOW = ("given", "too few sequences to choose", "held-out error")
"""How a layout was kept: as configured (no choice asked, or nothing to choose), by default for
want of a held-out split, or by the held-out error."""


def layout_name(config: ModelConfig) -> str:
    """``"world"`` where ``config`` puts the world features in, else ``"default"``.

    >>> layout_name(ModelConfig()), layout_name(ModelConfig(ablate=()))
    ('default', 'world')
    """
    return "default" if config.features == "paper" or "world" in config.ablate else "world"


def layout_options(config: ModelConfig) -> tuple[ModelConfig, ...]:
    """The layouts a choice weighs for ``config``: for telecam's default layout
    (:data:`~telecam.model.features.DEFAULT_ABLATE`), itself and the same with the world features
    in; any other (the paper's, or features left out by hand with ``--ablate``) is kept as given.

    >>> [layout_name(c) for c in layout_options(ModelConfig())]
    ['default', 'world']
    >>> [len(layout_options(ModelConfig(**k))) for k in ({"features": "paper"}, {"ablate": ()}, {"ablate": ("world",)})]
    [1, 1, 1]
    """
    if config.features == "paper" or config.ablate != DEFAULT_ABLATE:
        return (config,)
    return (config, replace(config, ablate=tuple(a for a in config.ablate if a != "world")))


@dataclass(frozen=True)
class LayoutChoice:
    """The layout kept (``config``) and what chose it: ``how`` (:data:`HOW`), and per option its
    name, the held-out mean angle error (degrees), share within 10 deg (percent) and paired
    t-statistic against the first option (:func:`paired_t`; 0 for the first), over ``held_out``
    recorded sequences."""

    config: ModelConfig
    how: str = "given"
    scores: tuple[tuple[str, float, float, float], ...] = ()
    held_out: int = 0

    def __post_init__(self) -> None:
        if self.how not in HOW:
            raise UnknownChoiceError("layout choice", self.how, HOW)

    @property
    def name(self) -> str:
        return layout_name(self.config)

    def info(self) -> dict[str, Any]:
        """What a checkpoint records (``info.training.layout``)."""
        return {
            "chosen": self.name,
            "how": self.how,
            "held_out_sequences": self.held_out,
            "options": {
                n: {"mean_deg": round(m, 3), "within_10": round(w, 2), "t": t if np.isfinite(t) else None}
                for n, m, w, t in self.scores
            },
        }

    def summary(self) -> str:
        """One line for a person: ``layout world (held-out 13.9 deg, 72.0 % within 10, t 6.1 against
        default; default 37.9 deg, 4.2 % within 10; 48 sequences)``."""
        if self.how != "held-out error":
            return f"layout {self.name} ({self.how})"
        first = self.scores[0][0]
        parts = {n: f"{m:.1f} deg, {w:.1f} % within 10" + (f", t {t:.1f} against {first}" if i else "")
                 for i, (n, m, w, t) in enumerate(self.scores)}  # fmt: skip
        others = "; ".join(f"{n} {p}" for n, p in parts.items() if n != self.name)
        return f"layout {self.name} (held-out {parts[self.name]}; {others}; {self.held_out} sequences)"


def paired_t(first: np.ndarray, other: np.ndarray) -> float:
    """The paired t-statistic of ``first - other`` ``(n,)`` (errors of the same sequences): positive
    where ``other`` is lower; ``0`` for fewer than 2 pairs, ``+-inf`` for a constant nonzero gain.

    >>> paired_t(np.array([20.0, 30.0, 25.0]), np.array([10.0, 21.0, 14.0]))
    17.3205
    >>> paired_t(np.array([20.0, 30.0]), np.array([19.0, 31.0])), paired_t(np.array([5.0]), np.array([1.0]))
    (0.0, 0.0)
    """
    d = np.asarray(first, dtype=np.float64) - np.asarray(other, dtype=np.float64)
    if d.size < 2:
        return 0.0
    sd = float(d.std(ddof=1))
    mean = float(d.mean())
    if sd <= 1e-9 * max(1.0, abs(mean)):  # constant up to round-off
        return 0.0 if mean == 0.0 else float(np.copysign(np.inf, mean))
    return round(mean / (sd / float(np.sqrt(d.size))), 4)


def choose_layout(
    sets: Sequence[tuple[ModelConfig, TrainingSet]],
    origins: np.ndarray,
    config: TrainConfig,
    eligible: np.ndarray | None = None,
) -> tuple[LayoutChoice, TrainResult | None]:
    """Choose among ``sets`` (each option's config and its inputs, built from the same sequences)
    using the recorded sequences ``origins`` ``(K,)`` (indices into those sequences) alone; also
    the chosen option's model trained on the rest (``None`` where nothing was chosen).

    Each option trains on the recorded requests of all but :data:`CHOICE_SHARE` of them (not the
    requests along their flights: on five tuning families that made the same choice as training
    with them in 24 of 25 folds, the other a near-tie, at a seventh of the cost) and is
    scored on the held-out recorded requests; the lower mean error wins, the first
    option on a tie (or where nothing succeeded among the held-out ones). A rule that kept the
    first unless another won by a paired t of 2 was measured and not taken: it kept the default
    in 2 of 5 folds of the tuning family ``courier`` (t 1.0 and 2.0) whose test errors were
    8-14 deg lower with the world features (docs/model.md). ``eligible``: the only
    origins that may be held out (the station's operator's records, not the base data trained on
    beside them; default all). Under ``torch.distributed`` rank 0's choice is every rank's."""
    first_config, first = sets[0]
    if len(sets) == 1:
        return LayoutChoice(first_config), None
    pool = origins if eligible is None else np.intersect1d(origins, eligible)
    recorded = first.from_origins(pool, derived=False)
    _, held = validation_split(recorded.task.numpy(), recorded.success.numpy(), CHOICE_SHARE, config.seed)
    if not len(held):
        return LayoutChoice(first_config, "too few sequences to choose"), None
    held_origins = recorded.origin[torch.from_numpy(held)]
    train_origins = np.setdiff1d(np.asarray(origins), held_origins.numpy())
    scores, results, errors = [], [], []
    for cfg, data in sets:
        results.append(train_model(data.from_origins(train_origins, derived=False), cfg, config))
        e = evaluate_network(results[-1].network, cfg, data.from_origins(held_origins, derived=False))
        errors.append(e)
        mean = float(e.mean()) if len(e) else float("inf")
        t = paired_t(errors[0], e) if len(e) and len(e) == len(errors[0]) else 0.0
        scores.append((layout_name(cfg), mean, 100.0 * float((e <= 10.0).mean()) if len(e) else 0.0, t))
    best = _same_on_every_rank(min(range(len(sets)), key=lambda i: (scores[i][1], i)))
    return LayoutChoice(sets[best][0], "held-out error", tuple(scores), len(held)), results[best]


def _same_on_every_rank(index: int) -> int:
    """Rank 0's ``index`` under ``torch.distributed`` (ranks could differ in round-off), else ``index``."""
    if not (torch.distributed.is_available() and torch.distributed.is_initialized()):
        return index
    box = [index]
    torch.distributed.broadcast_object_list(box, src=0)
    return int(box[0])


def train_chosen(
    sets: Sequence[tuple[ModelConfig, TrainingSet]],
    origins: np.ndarray,
    config: TrainConfig,
    *,
    eligible: np.ndarray | None = None,
    init: nn.Module | None = None,
    on_epoch: Progress | None = None,
) -> tuple[TrainResult, LayoutChoice]:
    """The layout chosen on the recorded sequences ``origins`` of ``sets`` (:func:`choose_layout`,
    with its ``eligible``), trained again on all of them, so that the choice costs no data (on
    the frozen families the model trained for the choice, on 85 % of the sequences, was 0.2-1.5
    deg worse in mean error: docs/model.md). ``extra["layout"]`` records the choice, ``seconds``
    include it."""
    start = time.perf_counter()
    choice, _ = choose_layout(sets, origins, config, eligible)
    data = next(d for c, d in sets if c == choice.config)
    result = train_model(data.from_origins(origins), choice.config, config, init=init, on_epoch=on_epoch)
    extra = {**result.extra, "layout": choice.info()}
    return replace(result, extra=extra, seconds=time.perf_counter() - start), choice


def fit(
    sequences: Sequence[ControlSequence],
    model_config: ModelConfig,
    config: TrainConfig,
    *,
    eligible: np.ndarray | None = None,
    init: nn.Module | None = None,
    on_epoch: Progress | None = None,
) -> tuple[TrainResult, LayoutChoice]:
    """Train on ``sequences`` as :func:`~telecam.training.loop.train_model` does, in the layout
    :func:`train_chosen` keeps where ``config.choose_layout`` asks for a choice (``eligible``:
    the indices of the sequences that may be held out for it; default all). A warm start
    (``init``, a network of ``model_config``) keeps that layout."""
    warm_config = getattr(init, "config", model_config)
    if warm_config != model_config:
        given, warm = layout_name(model_config), layout_name(warm_config)
        raise ConfigError(f"fit: the warm start's layout ({warm}) is not the one given ({given})")
    options = layout_options(model_config) if config.choose_layout and init is None else (model_config,)
    sets = [(cfg, TrainingSet.build(sequences, cfg, along=config.along)) for cfg in options]
    return train_chosen(sets, np.arange(len(sequences)), config, eligible=eligible, init=init, on_epoch=on_epoch)
