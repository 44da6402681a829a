"""The serving side of the model: one state in, the ranked feasible views out."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch
from torch import nn

from telecam.data.state import ManipulationState
from telecam.geometry.candidates import CandidateSet
from telecam.geometry.spherical import Viewpoint
from telecam.model.api import ScoredView
from telecam.model.checkpoint import load_checkpoint
from telecam.model.config import ModelConfig
from telecam.model.features import encode_candidates, encode_state
from telecam.model.network import StateShare, ViewpointScorer
from telecam.model.packed import PackedLinear, PackedMLP

__all__ = ["ViewpointPredictor"]


class ViewpointPredictor:
    """Scores the feasible candidates of a state with a trained network (implements
    :class:`telecam.model.api.Predictor`).

    Inference runs in bfloat16 when ``bf16`` (AMX on CPUs that have it): the argmax is what
    matters, and bfloat16 keeps the paper's 3 x 512 MLP within a millisecond per request. The
    state's share of the first layer is computed once and added to every candidate's
    (:class:`~telecam.model.network.ViewpointScorer`) as the bias of the candidates' share; every
    layer runs as one fused, pre-packed matmul + bias + ReLU (:mod:`telecam.model.packed`).
    """

    def __init__(self, network: nn.Module, config: ModelConfig, *, bf16: bool = True, version: int = 0) -> None:
        self.config = config
        self.version = version
        self.candidates = CandidateSet(config.n_sphere, config.region)
        self._dirs = self.candidates.directions
        self.network = network.float().eval()
        # The per-candidate layers hold nearly all the work: they run in bfloat16; the state's
        # share (E and the state's part of the first layer, once per request) in float32.
        self._trunk: PackedMLP | None = None
        if isinstance(network, ViewpointScorer):
            dtype, n = (torch.bfloat16 if bf16 else torch.float32), len(self.candidates)
            # the candidates' share of the first layer; the state's share joins it as the bias
            self._candidate_dim = network.candidate_dim
            self._state_share = StateShare(network)
            self._first = PackedLinear(network.candidate_in, n, dtype, activation="relu")
            self._trunk = PackedMLP(network.trunk, n, dtype)

    @classmethod
    def load(cls, path: str | Path, *, bf16: bool = True) -> ViewpointPredictor:
        network, config, info = load_checkpoint(path)
        return cls(network, config, bf16=bf16, version=int(info.get("version", 0)))

    @torch.inference_mode()
    def logits(self, state: ManipulationState) -> np.ndarray:
        """Raw scores (before the sigmoid) of every feasible candidate ``(N,)``, in ``self.candidates`` order.

        For the regression baseline: the cosine similarity to its predicted view.
        """
        enc = encode_state(state, self.config.history_s, self.config.history_steps)
        s = torch.from_numpy(enc.state)[None]
        m = torch.from_numpy(enc.motion)[None]
        if self._trunk is not None:
            c = torch.from_numpy(encode_candidates(enc, self._dirs)[:, : self._candidate_dim])
            h = self._first(c, bias=self._state_share(s, m)[0])  # the first layer, (N, width)
            return self._trunk(h).float().squeeze(-1).numpy()
        local = self.network(s, m)[0].double().numpy()
        return self._dirs @ self.config.region.project(enc.frame @ local)

    def _probability(self, z: np.ndarray) -> np.ndarray:
        """Scores in ``[0, 1]`` from :meth:`logits`: the sigmoid, or for regression ``(1 + cos) / 2``."""
        return 0.5 * (1.0 + z) if self._trunk is None else 1.0 / (1.0 + np.exp(-z))

    def scores(self, state: ManipulationState) -> np.ndarray:
        """Scores in ``[0, 1]`` of every feasible candidate ``(N,)`` (see :meth:`logits`)."""
        return self._probability(self.logits(state))

    def predict(self, state: ManipulationState, top_k: int = 1) -> list[ScoredView]:
        """The ``top_k`` best feasible views, best first."""
        z = self.logits(state)
        k = max(1, min(int(top_k), len(z)))
        best = np.argpartition(-z, k - 1)[:k] if k < len(z) else np.arange(len(z))
        best = best[np.argsort(-z[best], kind="stable")]
        p = self._probability(z[best])
        r = self.config.region.radius
        positions = state.target.position + r * self._dirs[best]  # (k, 3), one pass for all k
        theta, phi = self.candidates.theta[best].tolist(), self.candidates.phi[best].tolist()
        return [
            ScoredView(Viewpoint(t, f, r), positions[j], s)
            for j, (t, f, s) in enumerate(zip(theta, phi, p.tolist(), strict=True))
        ]
