"""The networks: the scorer F with its motion encoder E (paper Sec. 3.2.1), and the regression baseline.

F scores one candidate given the state: ``p(v | s) = sigmoid(F(v, s))`` with
``s = [v_cur, g_cur, E(G)]``. Its first layer is split into a candidate part and a
state part, ``W [c; s] = W_c c + W_s s``, so the state's part is computed once and
shared by all candidates of that state; the hidden layers then run on ``(B, N, width)``.
"""

from __future__ import annotations

from typing import cast

import torch
from torch import nn

from telecam.model.config import ModelConfig
from telecam.model.features import input_dims, motion_dim

__all__ = ["MotionEncoder", "RegressionNet", "StateShare", "ViewpointScorer", "build_network"]


class MotionEncoder(nn.Module):
    """E: one hidden layer over the resampled gripper motion, ``(B, 4T) -> (B, motion_dim)``."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Linear(motion_dim(config.history_steps), config.motion_hidden),
            nn.ReLU(),
            nn.Linear(config.motion_hidden, config.motion_dim),
        )

    def forward(self, motion: torch.Tensor) -> torch.Tensor:
        return self.net(motion)


def _state_width(config: ModelConfig) -> int:
    return input_dims(config.features, config.ablate)[0] + (config.motion_dim if config.uses_motion else 0)


class ViewpointScorer(nn.Module):
    """F (+ E): logits ``(B, N)`` for candidates ``(B, N, C)`` given states ``(B, S)`` and motions
    ``(B, 4T)``, with ``S, C`` the widths of :func:`~telecam.model.features.input_dims` for the
    config's inputs (``contrastive-0s`` ignores the motion and the candidates' motion features)."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.config = config
        width = config.hidden[0]
        self.encoder = MotionEncoder(config) if config.uses_motion else None
        self.state_in = nn.Linear(_state_width(config), width)
        self.state_dim, cand, motion_cand = input_dims(config.features, config.ablate)
        self.candidate_dim = cand - (0 if config.uses_motion else motion_cand)
        self.candidate_in = nn.Linear(self.candidate_dim, width, bias=False)
        layers: list[nn.Module] = []
        for a, b in zip(config.hidden[:-1], config.hidden[1:], strict=True):
            layers += [nn.Linear(a, b), nn.ReLU(inplace=True)]
        layers.append(nn.Linear(config.hidden[-1], 1))
        self.trunk = nn.Sequential(*layers)

    def state_features(self, state: torch.Tensor, motion: torch.Tensor) -> torch.Tensor:
        """The state's share of the first layer, ``(B, width)``: computed once per state."""
        if self.encoder is not None:
            state = torch.cat([state, self.encoder(motion)], dim=-1)
        return self.state_in(state)

    def score_candidates(self, shared: torch.Tensor, candidates: torch.Tensor) -> torch.Tensor:
        """Logits ``(B, N)`` from the shared state part ``(B, width)`` and candidates ``(B, N, C)``."""
        h = torch.relu(self.candidate_in(candidates[..., : self.candidate_dim]) + shared[:, None, :])
        return self.trunk(h).squeeze(-1)

    def forward(self, state: torch.Tensor, motion: torch.Tensor, candidates: torch.Tensor) -> torch.Tensor:
        return self.score_candidates(self.state_features(state, motion), candidates)


class StateShare:
    """Inference form of :meth:`ViewpointScorer.state_features`, ``(B, S), (B, 4T) -> (B, width)``.

    E's output layer is linear and feeds a linear layer, so the two fold into one:
    ``W_s s + W_e (E_2 r + b_2) + b = W_s s + (W_e E_2) r + (b + W_e b_2)`` with
    ``r = relu(E_1 m + b_1)``: three matmuls instead of five modules and a concatenation, once per
    request. A frozen copy, in float32; no gradients.
    """

    def __init__(self, net: ViewpointScorer) -> None:
        w = net.state_in.weight.detach().float()
        self._bias = net.state_in.bias.detach().float().clone()
        self._w_state = w[:, : net.state_dim].t().contiguous()
        self._hidden: tuple[torch.Tensor, torch.Tensor, torch.Tensor] | None = None
        if net.encoder is not None:
            first, last = cast(nn.Linear, net.encoder.net[0]), cast(nn.Linear, net.encoder.net[2])
            w_motion = w[:, net.state_dim :]
            self._bias += w_motion @ last.bias.detach().float()
            folded = (w_motion @ last.weight.detach().float()).t().contiguous()
            self._hidden = (first.weight.detach().float().t().contiguous(), first.bias.detach().float().clone(), folded)

    def __call__(self, state: torch.Tensor, motion: torch.Tensor) -> torch.Tensor:
        out = torch.addmm(self._bias, state, self._w_state)
        if self._hidden is not None:
            w1, b1, w2 = self._hidden
            out = torch.addmm(out, torch.addmm(b1, motion, w1).relu_(), w2)
        return out


class RegressionNet(nn.Module):
    """The baseline: the same inputs, predicting the target view's local direction ``(B, 3)`` (unit)."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.config = config
        self.encoder = MotionEncoder(config)
        layers: list[nn.Module] = []
        width = input_dims(config.features, config.ablate)[0] + config.motion_dim
        for h in config.hidden:
            layers += [nn.Linear(width, h), nn.ReLU(inplace=True)]
            width = h
        layers.append(nn.Linear(width, 3))
        self.net = nn.Sequential(*layers)

    def forward(self, state: torch.Tensor, motion: torch.Tensor) -> torch.Tensor:
        out = self.net(torch.cat([state, self.encoder(motion)], dim=-1))
        return nn.functional.normalize(out, dim=-1)


def build_network(config: ModelConfig) -> nn.Module:
    """The network of ``config.variant``."""
    return ViewpointScorer(config) if config.contrastive else RegressionNet(config)
