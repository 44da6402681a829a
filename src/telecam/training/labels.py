"""Contrastive labels from a camera trajectory (paper Sec. 3.2.2, Eqs. 2-3).

For a successful sequence, candidates within ``D_T`` of the final view ``tau_K`` are
positive (weight 0.7); other candidates within ``D_T`` of the trajectory ("seen") are
negative with weight 0.7; the rest ("unseen") are negative with weight 0.3. For a failed
sequence every candidate is negative: 0.7 near the trajectory, 0.3 elsewhere. The
distance to the trajectory is to the path of great-circle arcs between its samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from telecam.data.record import ControlSequence
from telecam.geometry.distance import angle_between, angle_to_path
from telecam.geometry.spherical import rad

__all__ = ["D_T_DEG", "SEEN_WEIGHT", "UNSEEN_WEIGHT", "Labels", "contrastive_labels"]

D_T_DEG = 10.0
"""Angular threshold D_T, degrees."""
SEEN_WEIGHT = 0.7
"""Weight of positives and of seen negatives."""
UNSEEN_WEIGHT = 0.3
"""Weight of unseen negatives."""


@dataclass(frozen=True, eq=False)
class Labels:
    """Per-candidate targets ``(N,)`` in ``{0, 1}``, weights ``(N,)``, and whether each is seen."""

    target: NDArray[np.float32]
    weight: NDArray[np.float32]
    seen: NDArray[np.bool_]


def contrastive_labels(seq: ControlSequence, candidates: NDArray[np.float64], d_t_deg: float = D_T_DEG) -> Labels:
    """Labels of world candidate directions ``(N, 3)`` (from the target) for one sequence.

    >>> import numpy as np
    >>> from telecam.data import ControlSequence, Gripper, Target
    >>> q = [1.0, 0.0, 0.0, 0.0]
    >>> seq = ControlSequence("s", "pick", True, Target([0, 0, 0], q, 1), Gripper([0, 0, 0.1], q, 0.08),
    ...                       [], [[0, 0.6, 0, 0], [1, 0, 0.6, 0]])
    >>> c = np.array([[1.0, 0, 0], [1.0, 1.0, 0], [0, 1.0, 0], [0, 0, 1.0]])
    >>> lab = contrastive_labels(seq, c)
    >>> lab.target.tolist(), [round(float(w), 2) for w in lab.weight]
    ([0.0, 0.0, 1.0, 0.0], [0.7, 0.7, 0.7, 0.3])
    """
    d_t = float(rad(d_t_deg))
    path = seq.camera_offsets
    seen = angle_to_path(candidates, path) <= d_t
    if seq.success:
        positive = angle_between(candidates, seq.final_offset[None, :]) <= d_t
        seen = seen | positive
    else:
        positive = np.zeros(len(candidates), dtype=bool)
    weight = np.where(seen, SEEN_WEIGHT, UNSEEN_WEIGHT).astype(np.float32)
    return Labels(positive.astype(np.float32), weight, seen)
