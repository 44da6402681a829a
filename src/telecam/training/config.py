"""Training settings (typed, validated; the CLI builds one from its flags)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

from telecam.errors import ConfigError

__all__ = ["TrainConfig"]


@dataclass(frozen=True)
class TrainConfig:
    """How to train. ``batch_size`` is in sequences; each contributes ``candidates`` sampled
    candidates per step (all of its seen ones first, the unseen ones uniformly, each reweighted
    by its inclusion probability so the loss stays an unbiased estimate of Eq. 5).
    ``bf16``: run the matrix work in bfloat16 (autocast; AMX on CPUs that have it).
    """

    epochs: int = 40
    batch_size: int = 16
    candidates: int = 64
    lr: float = 1e-3
    lr_final: float = 1e-4
    weight_decay: float = 0.0
    seed: int = 0
    bf16: bool = True
    progress: bool = True

    def __post_init__(self) -> None:
        if self.epochs < 1 or self.batch_size < 1 or self.candidates < 1:
            raise ConfigError(
                "epochs, batch_size and candidates must be >= 1, "
                f"got {self.epochs}, {self.batch_size}, {self.candidates}"
            )
        if not (self.lr > 0 and 0 < self.lr_final <= self.lr):
            raise ConfigError(f"need 0 < lr_final <= lr, got lr={self.lr}, lr_final={self.lr_final}")
        if self.weight_decay < 0:
            raise ConfigError(f"weight_decay must be >= 0, got {self.weight_decay}")

    def to_json(self) -> dict[str, Any]:
        return asdict(self)
