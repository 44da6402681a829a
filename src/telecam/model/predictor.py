"""The serving side of the model: one state in, the ranked feasible views out."""

from __future__ import annotations

import copy
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from telecam.data.state import ManipulationState
from telecam.errors import UnknownChoiceError
from telecam.geometry.candidates import CandidateSet
from telecam.geometry.reach import ViewReach, reachable_radius
from telecam.geometry.spherical import Viewpoint, directions_to_spherical
from telecam.model.api import ScoredView
from telecam.model.checkpoint import load_checkpoint
from telecam.model.config import ModelConfig
from telecam.model.features import encode_candidates, encode_state
from telecam.model.network import StateShare, ViewpointScorer
from telecam.model.packed import PackedLinear, PackedMLP
from telecam.model.precision import resolve_device, resolve_precision
from telecam.model.quantized import quantize_mlp
from telecam.model.search import SEARCHES, CoarseToFine, mean_shift

__all__ = ["MAX_REACH_TESTS", "SEARCHES", "ViewpointPredictor"]

MAX_REACH_TESTS = 48
"""How many ranked candidates :meth:`ViewpointPredictor.predict` tests against a camera's reach at
most, each at up to every radius of the band (about 1 ms a radius on the two-arm workplace): a
request whose best 48 views are all out of reach gets none."""


class ViewpointPredictor:
    """Scores the feasible candidates of a state with a trained network (implements
    :class:`telecam.model.api.Predictor`).

    ``precision`` (:data:`telecam.model.precision.PRECISIONS`): ``auto`` runs bfloat16 where the
    CPU has it natively and float32 elsewhere; ``int8`` quantises the trunk. ``search``
    (:data:`SEARCHES`): how :meth:`predict` finds the best views; :meth:`logits` always scores all.
    The state's share of the first layer is computed once and added to every candidate's
    (:class:`~telecam.model.network.ViewpointScorer`) as the bias of the candidates' share; on
    the CPU every layer runs as one fused, pre-packed matmul + bias + ReLU where oneDNN has it
    (:mod:`telecam.model.packed`). ``device`` ``cuda`` runs the same layers on the GPU.
    """

    def __init__(
        self,
        network: nn.Module,
        config: ModelConfig,
        *,
        precision: str = "auto",
        search: str = "coarse",
        device: str = "cpu",
        version: int = 0,
    ) -> None:
        if search not in SEARCHES:
            raise UnknownChoiceError("search", search, SEARCHES)
        self.config = config
        self.version = version
        self.device = resolve_device(device)
        self.precision = resolve_precision(precision, self.device)
        self.search = search
        self.candidates = CandidateSet(config.n_sphere, config.region)
        self._dirs = self.candidates.directions
        self.plan = CoarseToFine(self._dirs) if search == "coarse" else CoarseToFine(self._dirs, stride=1)
        # a float32 CPU copy: the caller's network is left as it is (the state's share runs on the CPU)
        self.network = copy.deepcopy(network).float().eval().to("cpu")
        self._scorer = isinstance(network, ViewpointScorer)
        if isinstance(self.network, ViewpointScorer):
            self._candidate_dim = self.network.candidate_dim
            self._state_share = StateShare(self.network)
            self._build_layers(self.network)

    def _build_layers(self, network: ViewpointScorer) -> None:
        """The per-candidate layers, which hold nearly all the work, in the chosen precision; the
        state's share (E and the state's part of the first layer, once per request) in float32."""
        n = len(self.candidates)
        if self.device.type == "cuda":
            dtype = torch.bfloat16 if self.precision == "bf16" else torch.float32
            first = copy.deepcopy(network.candidate_in).to(self.device, dtype)
            trunk = copy.deepcopy(network.trunk).to(self.device, dtype)
            self._first = lambda c, bias: torch.relu(first(c.to(self.device, dtype)) + bias.to(self.device, dtype))
            self._trunk = lambda h: trunk(h.to(dtype))
            return
        if self.precision == "int8":
            self._first = PackedLinear(network.candidate_in, n, torch.float32, activation="relu")
            self._trunk = quantize_mlp(network.trunk)
            return
        dtype = torch.bfloat16 if self.precision == "bf16" else torch.float32
        self._first = PackedLinear(network.candidate_in, n, dtype, activation="relu")
        self._trunk = PackedMLP(network.trunk, n, dtype)

    @classmethod
    def load(
        cls, path: str | Path, *, precision: str = "auto", search: str = "coarse", device: str = "cpu"
    ) -> ViewpointPredictor:
        network, config, info = load_checkpoint(path)
        return cls(network, config, precision=precision, search=search, device=device,
                   version=int(info.get("version", 0)))  # fmt: skip

    @property
    def packed(self) -> bool:
        """Whether the per-candidate layers run oneDNN's fused, pre-packed operators."""
        first = self._first
        return (
            isinstance(self._trunk, PackedMLP)
            and self._trunk.packed
            and isinstance(first, PackedLinear)
            and first.packed
        )

    @torch.inference_mode()
    def _logits_fn(self, state: ManipulationState) -> Callable[[NDArray[np.intp]], np.ndarray]:
        """``idx -> logits (len(idx),)`` of the candidates ``idx`` for ``state``."""
        cfg = self.config
        enc = encode_state(state, cfg.history_s, cfg.history_steps, cfg.features, cfg.ablate)
        s = torch.from_numpy(enc.state)[None]
        m = torch.from_numpy(enc.motion)[None]
        if not self._scorer:
            local = self.network(s, m)[0].double().numpy()
            cos = self._dirs @ self.config.region.project(enc.frame @ local)
            return lambda idx: cos[idx]
        c = torch.from_numpy(encode_candidates(enc, self._dirs)[:, : self._candidate_dim])
        bias = self._state_share(s, m)[0]
        if self.device.type == "cuda":
            bias = bias.to(self.device)

        @torch.inference_mode()
        def score(idx: NDArray[np.intp]) -> np.ndarray:
            h = self._first(c[torch.from_numpy(idx)], bias=bias)  # the first layer, (len(idx), width)
            return self._trunk(h).float().squeeze(-1).cpu().numpy()

        return score

    def logits(self, state: ManipulationState) -> np.ndarray:
        """Raw scores (before the sigmoid) of every feasible candidate ``(N,)``, in ``self.candidates`` order.

        For the regression baseline: the cosine similarity to its predicted view.
        """
        return np.asarray(self._logits_fn(state)(np.arange(len(self._dirs))))

    def _probability(self, z: np.ndarray) -> np.ndarray:
        """Scores in ``[0, 1]`` from :meth:`logits`: the sigmoid, or for regression ``(1 + cos) / 2``."""
        z = np.asarray(z, dtype=np.float64)
        return 0.5 * (1.0 + z) if not self._scorer else 0.5 * (1.0 + np.tanh(0.5 * z))  # the sigmoid, no overflow

    def scores(self, state: ManipulationState) -> np.ndarray:
        """Scores in ``[0, 1]`` of every feasible candidate ``(N,)`` (see :meth:`logits`)."""
        return self._probability(self.logits(state))

    def best(self, state: ManipulationState, top_k: int = 1) -> tuple[NDArray[np.intp], np.ndarray, int]:
        """The ``top_k`` best candidates' indices (into ``self.candidates``) and logits, best first,
        and how many candidates were scored to find them (``self.search``)."""
        idx, z, n, _ = self._search(state, top_k)
        return idx, z, n

    def _search(
        self, state: ManipulationState, top_k: int
    ) -> tuple[NDArray[np.intp], np.ndarray, int, tuple[NDArray[np.intp], np.ndarray]]:
        """:meth:`best`, and every candidate scored on the way with its logit."""
        if self._scorer:
            fn = self._logits_fn(state)
            scored: list[tuple[NDArray[np.intp], np.ndarray]] = []

            def score(idx: NDArray[np.intp]) -> np.ndarray:
                z = fn(idx)
                scored.append((idx, z))
                return z

            best, zb, n = self.plan.best(score, top_k)
            return best, zb, n, (np.concatenate([i for i, _ in scored]), np.concatenate([z for _, z in scored]))
        z = self.logits(state)  # regression: a cosine per candidate, no network work per candidate
        k = max(1, min(int(top_k), len(z)))
        order = np.argsort(-z, kind="stable")[:k]
        return order, z[order], len(z), (np.arange(len(z)), z)

    def refine(
        self, idx: NDArray[np.intp], probability: NDArray[np.floating], best: int
    ) -> tuple[float, float, NDArray[np.float64]]:
        """The view :meth:`predict` returns for the best candidate ``best``: the mean shift
        (:func:`~telecam.model.search.mean_shift`) of the scored candidates ``idx`` ``(M,)`` with
        their ``probability`` ``(M,)`` about it, into the feasible region. Returns ``theta``, ``phi``
        (radians) and the unit direction ``(3,)``. For the regression baseline (no scores to shift
        over) the candidate itself."""
        if not self._scorer:
            return float(self.candidates.theta[best]), float(self.candidates.phi[best]), self._dirs[best]
        x = mean_shift(self._dirs[idx], probability, self._dirs[best])[0]
        t, p, _ = directions_to_spherical(x)
        if not self.config.region.contains(t, p):
            t, p = self.config.region.clamp(t, p)
            x = self.config.region.project(x)
        return float(t), float(p), x

    def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]:
        """The ``top_k`` best feasible views, best first. With the ``coarse`` search, the best
        is the full scan's (docs/model.md) and the rest are the best of what it scored: the
        refined neighbourhoods, then the coarse set (about 13 deg apart, which is what distinct
        alternatives need); ``search="full"`` for the exact top-k of every candidate. The best
        is then moved off the candidate grid to the centre of the good scores about it
        (:func:`~telecam.model.search.mean_shift`, into the feasible region); its score stays its
        candidate's.

        ``reach`` (a robot's camera, :class:`~telecam.geometry.reach.ViewReach`): only views it can
        take are returned, each at the radius of its band nearest the region's. The ranked candidates
        are tested in turn (at most :data:`MAX_REACH_TESTS`), and the refined best only counts when
        it is reachable too (else its reachable candidate stays); fewer than ``top_k`` views, or
        none, when no more are reachable."""
        best, z, _, (idx, zs) = self._search(state, top_k)
        target = state.target.position
        r = self.config.region.radius
        radii = np.full(len(best), r)
        if reach is not None:
            best, z, radii = self._reachable(best, idx, zs, top_k, reach, target)
            if len(best) == 0:
                return []
        p = self._probability(z)
        directions = self._dirs[best]  # (k, 3)
        theta, phi = self.candidates.theta[best].tolist(), self.candidates.phi[best].tolist()
        t, f, x = self.refine(idx, self._probability(zs), int(best[0]))
        r0 = r if reach is None else reachable_radius(reach, t, f, target, r)
        if r0 is not None:
            theta[0], phi[0], directions[0], radii[0] = t, f, x, r0
        positions = target + radii[:, None] * directions  # (k, 3), one pass for all k
        return [
            ScoredView(Viewpoint(t, f, float(radius)), positions[j], s)
            for j, (t, f, radius, s) in enumerate(zip(theta, phi, radii, p.tolist(), strict=True))
        ]

    def _reachable(
        self,
        best: NDArray[np.intp],
        idx: NDArray[np.intp],
        zs: np.ndarray,
        top_k: int,
        reach: ViewReach,
        target: NDArray[np.float64],
    ) -> tuple[NDArray[np.intp], np.ndarray, NDArray[np.float64]]:
        """The first ``top_k`` reachable of the search's ``best``, then of the other scored candidates
        ``idx`` by their logits ``zs``: their indices, logits and reachable radii."""
        logit = dict(zip(idx.tolist(), zs.tolist(), strict=True))
        by_score = idx[np.argsort(-zs, kind="stable")].tolist()
        ranked = list(dict.fromkeys([*best.tolist(), *by_score]))[:MAX_REACH_TESTS]
        found: list[tuple[int, float]] = []
        for i in ranked:
            radius = reachable_radius(reach, float(self.candidates.theta[i]), float(self.candidates.phi[i]), target,
                                      self.config.region.radius)  # fmt: skip
            if radius is not None:
                found.append((i, radius))
                if len(found) == max(1, int(top_k)):
                    break
        keep = np.array([i for i, _ in found], dtype=np.intp)
        return keep, np.array([logit[i] for i in keep.tolist()]), np.array([rr for _, rr in found], dtype=np.float64)
