"""The weighted BCE of Eq. 5, estimated on sampled candidates, and the regression loss."""

from __future__ import annotations

import math

import torch
from torch.nn import functional

__all__ = ["UNSEEN_SHARE", "contrastive_loss", "regression_loss", "sample_candidates"]


UNSEEN_SHARE = 0.25
"""The least share of a sequence's sampled candidates drawn from its unseen ones (while it has
that many): with more seen candidates than samples, the 0.3-weighted unseen negatives of Eq. 5
would otherwise never be trained for that sequence."""


def sample_candidates(seen: torch.Tensor, m: int, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """Pick ``m`` of the ``N`` candidates of each row of ``seen`` ``(B, N)``, stratified: at least
    ``ceil(UNSEEN_SHARE * m)`` unseen ones (or all of them, if fewer), the seen ones for the rest
    (all of them, if they fit), more unseen ones if there is room; uniformly within each stratum.

    Returns the indices ``(B, m)``, seen ones first, and each pick's inclusion probability
    ``(B, m)`` (its stratum's share drawn), so that weighting by its inverse keeps the loss an
    unbiased estimate of Eq. 5's sum over all candidates.
    """
    b, n = seen.shape
    if m >= n:
        idx = torch.arange(n).expand(b, n)
        return idx, torch.ones(b, n)
    u = torch.rand(b, n, generator=generator)
    n_seen = seen.sum(1)
    n_unseen = n - n_seen
    floor = math.ceil(UNSEEN_SHARE * m)
    m_unseen = torch.minimum(n_unseen, torch.clamp(m - n_seen, min=floor))
    m_seen = m - m_unseen  # <= n_seen, since n_seen + n_unseen = n > m
    # the m largest draws among each stratum, largest first: the first k of them are a uniform
    # draw of k without replacement from that stratum (two top-k cost less than one sort)
    top_seen = torch.where(seen, u, -1.0).topk(m, 1).indices
    top_unseen = torch.where(seen, -1.0, u).topk(m, 1).indices
    j = torch.arange(m).expand(b, m)
    first = j < m_seen[:, None]
    idx = torch.where(first, top_seen, top_unseen.gather(1, (j - m_seen[:, None]).clamp(min=0)))
    p_seen = m_seen.float() / n_seen.clamp(min=1).float()
    p_unseen = m_unseen.float() / n_unseen.clamp(min=1).float()
    prob = torch.where(first, p_seen[:, None], p_unseen[:, None])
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
