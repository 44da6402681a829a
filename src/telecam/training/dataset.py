"""Sequences turned into the tensors training needs, computed once per data set."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.errors import DataError
from telecam.geometry.candidates import CandidateSet
from telecam.geometry.spherical import unit
from telecam.model.config import ModelConfig
from telecam.model.features import TASK_INDEX, encode_candidates, encode_state
from telecam.training.augment import requests_along
from telecam.training.labels import contrastive_labels

__all__ = ["TrainingSet"]


@dataclass(frozen=True, eq=False)
class TrainingSet:
    """``S`` requests (rows: the recorded ones, then those along their flights) over the ``N``
    feasible candidates.

    ``state`` ``(S, STATE_DIM)``, ``motion`` ``(S, 4T)``, ``candidates`` ``(S, N, C)`` (local
    features), ``target``/``weight`` ``(S, N)``, ``seen`` ``(S, N)`` bool, ``final_local``
    ``(S, 3)`` (tau_K in the canonical frame, for regression), ``success`` ``(S,)`` bool,
    ``frame`` ``(S, 3, 3)`` the canonical local-to-world rotations, ``final`` ``(S, 3)`` tau_K's
    world direction, ``task`` ``(S,)`` the features' ``TASK_INDEX`` (0 pick, 1 place);
    ``origin`` ``(S,)`` the index of the recorded sequence each row comes from, ``derived`` ``(S,)``
    whether it is a request along that sequence's flight (:mod:`telecam.training.augment`) rather
    than the recorded one; ``directions`` ``(N, 3)`` the world candidate directions.
    """

    state: torch.Tensor
    motion: torch.Tensor
    candidates: torch.Tensor
    target: torch.Tensor
    weight: torch.Tensor
    seen: torch.Tensor
    final_local: torch.Tensor
    success: torch.Tensor
    frame: torch.Tensor
    final: torch.Tensor
    task: torch.Tensor
    origin: torch.Tensor
    derived: torch.Tensor
    directions: torch.Tensor

    def __len__(self) -> int:
        return int(self.state.shape[0])

    @classmethod
    def build(cls, sequences: Sequence[ControlSequence], config: ModelConfig, *, along: int) -> TrainingSet:
        """The recorded requests of ``sequences`` (rows ``0 .. len - 1``, in order), then up to
        ``along`` requests along each one's flight (:func:`~telecam.training.augment.requests_along`;
        a training set passes :attr:`TrainConfig.along <telecam.training.config.TrainConfig.along>`,
        one to evaluate on passes 0)."""
        cands = CandidateSet(config.n_sphere, config.region)
        dirs = cands.directions
        rows = []
        every = [(i, False, seq) for i, seq in enumerate(sequences)]
        if along:
            every += [(i, True, r) for i, seq in enumerate(sequences) for r in requests_along(seq, along)]
        for origin, derived, seq in every:
            enc = encode_state(
                ManipulationState.of(seq), config.history_s, config.history_steps, config.features, config.ablate
            )
            lab = contrastive_labels(seq, dirs)
            rows.append(
                (
                    enc.state,
                    enc.motion,
                    encode_candidates(enc, dirs),
                    lab.target,
                    lab.weight,
                    lab.seen,
                    (enc.frame.T @ unit(seq.final_offset)).astype(np.float32),
                    seq.success,
                    enc.frame,
                    unit(seq.final_offset),
                    TASK_INDEX[seq.task],
                    origin,
                    derived,
                )
            )
        if not rows:
            raise DataError("no sequences to train or evaluate on")
        cols = list(zip(*rows, strict=True))
        t = [torch.from_numpy(np.stack(c)) for c in cols]
        t[7] = torch.tensor(np.asarray(cols[7], dtype=bool))
        t[10] = torch.tensor(np.asarray(cols[10], dtype=np.int64))
        t[11] = torch.tensor(np.asarray(cols[11], dtype=np.int64))
        t[12] = torch.tensor(np.asarray(cols[12], dtype=bool))
        names = [f for f in cls.__dataclass_fields__ if f != "directions"]
        return cls(**dict(zip(names, t, strict=True)), directions=torch.from_numpy(dirs))

    def subset(self, index: torch.Tensor) -> TrainingSet:
        """The sequences at ``index`` (the candidates are shared)."""
        fields = [f for f in self.__dataclass_fields__ if f != "directions"]
        return TrainingSet(**{f: getattr(self, f)[index] for f in fields}, directions=self.directions)

    def recorded(self) -> TrainingSet:
        """The recorded requests alone (no derived rows)."""
        return self.subset(torch.nonzero(~self.derived).squeeze(1)) if bool(self.derived.any()) else self

    def from_origins(self, origins: torch.Tensor | np.ndarray, *, derived: bool = True) -> TrainingSet:
        """The rows whose origin is in ``origins`` ``(K,)`` (indices into the sequences given to
        :meth:`build`), in row order; with ``derived``, their derived rows too."""
        keep = torch.isin(self.origin, torch.as_tensor(origins, dtype=torch.int64, device=self.origin.device))
        if not derived:
            keep &= ~self.derived
        return self.subset(torch.nonzero(keep).squeeze(1))

    def to(self, device: torch.device | str) -> TrainingSet:
        """The same tensors on ``device`` (itself where they are there already)."""
        if self.state.device == torch.device(device):
            return self
        return TrainingSet(**{f: getattr(self, f).to(device) for f in self.__dataclass_fields__})
