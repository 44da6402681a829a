"""Training settings (typed, validated; the CLI builds one from its flags)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.model.config import VARIANTS
from telecam.model.precision import DEVICES, TRAIN_PRECISIONS

__all__ = ["ROWS", "SELECTIONS", "TrainConfig"]

ROWS = (*VARIANTS, "paper")
"""What ``telecam cv`` can compare: Table 1's three variants, and ``paper``, Contrastive-2s on
exactly the paper's inputs (``features="paper"``): what telecam's own input design adds."""

SELECTIONS = ("loss", "error")
"""What picks the epoch on the validation split: Eq. 5's loss, or the mean angle error."""


@dataclass(frozen=True)
class TrainConfig:
    """How to train. ``batch_size`` is in sequences; each contributes ``candidates`` sampled
    candidates per step (:func:`telecam.training.loss.sample_candidates`, each reweighted by its
    inclusion probability so the loss stays an unbiased estimate of Eq. 5).

    Model selection (:mod:`telecam.training.selection`): ``validation`` is the share of the
    training sequences held out (by sequence, stratified by task and success; 0 = none, as with
    fewer than :data:`~telecam.training.selection.MIN_VALIDATION` of them), ``epochs`` the most
    epochs; the epoch with the best ``select`` measure on the held-out split is chosen, training
    stops after ``patience`` epochs without a better one (0 = never early), and with ``refit`` a
    second run trains on every sequence for the chosen number of epochs (else the chosen epoch's
    weights are kept).
    Regularisation: ``input_noise`` is the standard deviation of the Gaussian noise added to the
    state and motion inputs at every training step (they are scaled to O(1); prediction and the
    held-out measures see them unchanged), ``ema`` the per-step decay of a moving average of the
    weights that is kept instead of the last step's (0: none), ``weight_decay`` Adam's (coupled)
    L2 term; the measurements that chose them are in docs/model.md ("Noise on the inputs").
    ``choose_layout``: choose, per operator, whether the world features go in
    (:mod:`telecam.training.layouts`: on a held-out share, then trained again on every sequence).
    ``along``: requests along each flight added to the training sequences
    (:mod:`telecam.training.augment`; 0 = the recorded requests alone, as in the paper).
    ``precision`` (:data:`~telecam.model.precision.TRAIN_PRECISIONS`): ``auto`` is bfloat16
    autocast where the CPU has it natively, float32 elsewhere; ``device``: ``auto`` is CUDA when
    present.
    """

    epochs: int = field(default=25, metadata={"help": "most epochs (default {default})"})
    batch_size: int = field(default=16, metadata={"help": "sequences per step (default {default})"})
    candidates: int = field(
        default=32, metadata={"help": "sampled candidates per sequence and step (default {default})"}
    )
    lr: float = field(default=1e-3, metadata={"help": "Adam's learning rate at the start (default {default})"})
    lr_final: float = 1e-4
    weight_decay: float = field(default=0.0, metadata={"help": "Adam's weight decay (default {default})"})
    input_noise: float = field(
        default=0.1,
        metadata={
            "help": "standard deviation of the noise added to the state and motion inputs in training "
            "(default {default}; 0: none)"
        },
    )
    ema: float = field(
        default=0.0,
        metadata={
            "help": "keep a moving average of the weights, decaying this much a step (default {default}; 0: none)"
        },
    )
    validation: float = field(
        default=0.0,
        metadata={"help": "share of the training sequences held out to pick the epoch (default {default}; 0: none)"},
    )
    patience: int = field(
        default=5,
        metadata={
            "help": "stop after this many epochs without a better held-out measure (default {default}; 0: never)"
        },
    )
    select: str = field(
        default="error",
        metadata={"help": "held-out measure that picks the epoch (default {default})", "choices": SELECTIONS},
    )
    refit: bool = field(
        default=False,
        metadata={
            "negatable": True,
            "help": (
                "after choosing the epoch, train again on every sequence for that long (default off: keep the chosen "
                "epoch's weights)"
            ),
        },
    )
    seed: int = field(default=0, metadata={"help": "seed of the training (and of cv's folds) (default {default})"})
    along: int = field(
        default=9,
        metadata={
            "help": "requests along each flight added to the training data "
            "(default {default}; 0: the recorded ones alone)"
        },
    )
    choose_layout: bool = field(
        default=True,
        metadata={
            "negatable": True,
            "help": "choose per operator, on a held-out share of the training sequences, whether the world "
            "features go in (default on; telecam.training.layouts)",
        },
    )
    precision: str = "auto"
    device: str = "auto"
    progress: bool = True

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1 or self.candidates < 2:
            raise ConfigError(
                "epochs and batch_size must be >= 1 and candidates >= 2 (a seen and an unseen one), "
                f"got {self.epochs}, {self.batch_size}, {self.candidates}"
            )
        if not (math.isfinite(self.lr) and self.lr > 0 and 0 < self.lr_final <= self.lr):
            raise ConfigError(f"need 0 < lr_final <= lr, both finite, got lr={self.lr}, lr_final={self.lr_final}")
        if not (math.isfinite(self.weight_decay) and self.weight_decay >= 0):
            raise ConfigError(f"weight_decay must be finite and >= 0, got {self.weight_decay}")
        if not (math.isfinite(self.input_noise) and self.input_noise >= 0.0):
            raise ConfigError(f"input_noise must be a standard deviation >= 0, got {self.input_noise}")
        if not (math.isfinite(self.ema) and 0.0 <= self.ema < 1.0):
            raise ConfigError(f"ema must be a decay per step in [0, 1), got {self.ema}")
        if not (math.isfinite(self.validation) and 0.0 <= self.validation < 0.5):
            raise ConfigError(f"validation must be a share in [0, 0.5), got {self.validation}")
        if isinstance(self.along, bool) or not isinstance(self.along, int) or self.along < 0:
            raise ConfigError(f"along must be an integer >= 0 requests per flight, got {self.along!r}")
        if self.patience < 0:
            raise ConfigError(f"patience must be >= 0 epochs, got {self.patience}")
        if self.select not in SELECTIONS:
            raise UnknownChoiceError("selection measure", self.select, SELECTIONS)
        if self.precision not in TRAIN_PRECISIONS:
            raise UnknownChoiceError("training precision", self.precision, TRAIN_PRECISIONS)
        if self.device not in DEVICES:
            raise UnknownChoiceError("device", self.device, DEVICES)

    def to_json(self) -> dict[str, Any]:
        return asdict(self)
