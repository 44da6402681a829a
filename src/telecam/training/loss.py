"""The weighted BCE of Eq. 5, estimated on sampled candidates, and the regression loss."""

from __future__ import annotations

import torch
from torch.nn import functional

__all__ = ["contrastive_loss", "regression_loss", "sample_candidates"]


def sample_candidates(seen: torch.Tensor, m: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """Pick ``m`` of the ``N`` candidates of each row of ``seen`` ``(B, N)``: the seen ones first
    (uniformly among them if more than ``m``), the rest uniformly among the unseen.

    Returns the indices ``(B, m)`` and each pick's inclusion probability ``(B, m)``.
    """
    b, n = seen.shape
    if m >= n:
        idx = torch.arange(n).expand(b, n)
        return idx, torch.ones(b, n)
    keys = torch.rand(b, n, generator=generator) + seen.float()
    idx = keys.topk(m, dim=1).indices
    n_seen = seen.sum(1, keepdim=True).float()
    p_seen = (m / n_seen.clamp(min=1)).clamp(max=1.0)
    p_unseen = ((m - n_seen).clamp(min=0) / (n - n_seen).clamp(min=1)).clamp(max=1.0)
    picked_seen = seen.gather(1, idx)
    prob = torch.where(picked_seen, p_seen.expand(b, m), p_unseen.expand(b, m))
    return idx, prob


def contrastive_loss(
    logits: torch.Tensor, target: torch.Tensor, weight: torch.Tensor, prob: torch.Tensor, n: int
) -> torch.Tensor:
    """Mean over sequences of ``sum_i w_i BCE(p_i, y_i) / N``, from sampled candidates ``(B, m)``
    with inclusion probabilities ``prob``.

    >>> z, y, w = torch.zeros(1, 2), torch.tensor([[1.0, 0.0]]), torch.tensor([[0.7, 0.3]])
    >>> round(float(contrastive_loss(z, y, w, torch.ones(1, 2), 2)), 4)
    0.3466
    """
    bce = functional.binary_cross_entropy_with_logits(logits.float(), target, reduction="none")
    return ((weight / prob) * bce).sum(1).mean() / n


def regression_loss(pred: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean ``1 - cos`` between predicted and true unit directions ``(B, 3)``."""
    return (1.0 - (pred.float() * target).sum(-1)).mean()
