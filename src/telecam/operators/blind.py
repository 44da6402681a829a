"""The ceiling without the history: the best an oracle can do from the current pose alone.

The oracle of :mod:`telecam.operators.oracle` knows the phase and the direction of the
motion, both of which the 2 s history shows. Hide the history and the same oracle has to
average over what the gripper may have been doing, given the current pose: the phase's
posterior from the residual errors (:data:`telecam.operators.scenario.RESIDUALS`), the
direction of a horizontal motion around the direction to the target
(:data:`~telecam.operators.scenario.HEADING_SPREAD_DEG`). It then predicts the candidate
view with the most probability within the style's noise. The gap between the two
ceilings is what the history is worth to a model (paper Table 1: Contrastive-0s vs -2s).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.data.record import ControlSequence
from telecam.errors import DataError
from telecam.geometry.candidates import CandidateSet
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.rotations import quat_to_yaw
from telecam.geometry.spherical import deg, directions_to_spherical, rad, spherical_to_directions, wrap_angle
from telecam.operators.oracle import error_summary, view_errors
from telecam.operators.preference import choice_probabilities, feasible_modes, ideal_modes, mode_distances
from telecam.operators.scenario import (
    APPROACH,
    APPROACH_PITCH_DEG,
    CUBE_SIZE_M,
    DESCEND,
    HEADING_SPREAD_DEG,
    LATERAL,
    PHASE_PRIOR,
    RESIDUALS,
)
from telecam.operators.style import STYLES, OperatorStyle

__all__ = ["blind_ceiling", "blind_view", "phase_posterior"]

KERNEL_MIN_DEG = 5.0
"""The blind oracle counts probability within ``max(noise_deg, KERNEL_MIN_DEG)`` of a view."""


def _uniform(x: float, lo: float, hi: float) -> float:
    return 1.0 / (hi - lo) if lo <= x <= hi else 0.0


def phase_posterior(seq: ControlSequence) -> NDArray[np.float64]:
    """Probability ``(4,)`` of each phase given the task and the current pose only.

    The likelihood of the pose's gap, horizontal offset and yaw error under each phase's
    :class:`~telecam.operators.scenario.Residual` ranges, times the task's prior.
    """
    rest = seq.target.position[2] + (CUBE_SIZE_M if seq.task == "place" else 0.0)
    gap = float(seq.gripper.position[2] - rest)
    offset = float(np.hypot(*(seq.target.position[:2] - seq.gripper.position[:2])))
    yaw = abs(float(deg(wrap_angle(quat_to_yaw(seq.gripper.quaternion) - quat_to_yaw(seq.target.quaternion)))))
    like = np.zeros(len(RESIDUALS))
    for k, r in enumerate(RESIDUALS):
        lo, hi = r.offset_m
        p_off = 2.0 * (offset - lo) / (hi - lo) ** 2 if lo <= offset <= hi else 0.0  # offset = lo + sqrt(u) (hi - lo)
        like[k] = _uniform(gap, *r.gap_m) * p_off * _uniform(yaw, *r.yaw_deg)
    post = np.asarray(PHASE_PRIOR[seq.task]) * like
    if post.sum() <= 0:
        raise DataError("the gripper pose fits no phase of the simulated operators", where=seq.id, field="gripper")
    return post / post.sum()


def blind_view(
    seq: ControlSequence,
    style: OperatorStyle | None = None,
    *,
    samples: int = 256,
    region: FeasibleRegion = DEFAULT_REGION,
    candidates: CandidateSet | None = None,
) -> NDArray[np.float64]:
    """Unit direction ``(3,)`` of the most probable view given the current pose only (no history).

    ``style`` defaults to the shipped style named in ``seq.meta["style"]``. Deterministic:
    the hidden motion is sampled ``samples`` times with a generator seeded by 0.
    """
    if style is None:
        name = str(seq.meta.get("style"))
        if name not in STYLES:
            raise DataError(f"unknown operator style {name!r}; pass the style", where=seq.id, field="meta.style")
        style = STYLES[name]
    cand = (candidates or CandidateSet(region=region)).directions
    rng = np.random.default_rng(0)
    post = phase_posterior(seq)
    phase = np.searchsorted(np.cumsum(post), rng.random(samples) * post.sum()).clip(0, 3)
    toward = seq.target.position[:2] - seq.gripper.position[:2]
    heading = np.arctan2(toward[1], toward[0]) + float(rad(HEADING_SPREAD_DEG)) * rng.standard_normal(samples)
    moving = (phase == LATERAL) | (phase == APPROACH)
    azimuth = np.where(moving, wrap_angle(heading), 0.0)
    pitch = np.where(phase == DESCEND, np.pi / 2, 0.0)
    pitch = np.where(phase == APPROACH, rad(rng.uniform(*APPROACH_PITCH_DEG, size=samples)), pitch)
    theta, phi, _ = directions_to_spherical(seq.camera_offsets[0])
    current = np.tile([float(theta), float(phi)], (samples, 1))
    yaw = np.full(samples, float(quat_to_yaw(seq.target.quaternion)))
    offset = float(rad(style.elevation_offset_deg))
    modes, valid = feasible_modes(*ideal_modes(phase, yaw, azimuth, pitch, current[:, 1], offset, region), region)
    probs = choice_probabilities(modes, valid, current, mode_distances(modes, current), style).ravel()
    dirs = spherical_to_directions(modes[..., 0], modes[..., 1]).reshape(-1, 3)
    keep = probs > 0
    width = float(rad(max(style.noise_deg, KERNEL_MIN_DEG)))
    near = (cand @ dirs[keep].T) > np.cos(width)  # (C, S * M): candidate within the kernel of a mode
    return np.asarray(cand[int(np.argmax(near @ probs[keep]))], dtype=np.float64)


def blind_ceiling(seqs: Iterable[ControlSequence], style: OperatorStyle | None = None) -> dict[str, Any]:
    """The blind oracle's error summary over the successful sequences (keys as :func:`ceiling`)."""
    cand = CandidateSet()
    return error_summary(view_errors(seqs, lambda s: blind_view(s, style, candidates=cand)))
