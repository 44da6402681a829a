"""Seeded demonstrations of a frozen family as telecam-sequence v1 records."""

from __future__ import annotations

import math
import zlib
from dataclasses import replace
from numbers import Integral

import numpy as np

from telecam.data import ControlSequence, record_attempt
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.operators.frozen.cues import current_view
from telecam.operators.frozen.families import FAMILIES, FROZEN_VERSION, Family
from telecam.operators.frozen.flight import fly, plan
from telecam.operators.frozen.scene import sample_camera, sample_state
from telecam.operators.frozen.views import View, move_angle, perturb

__all__ = ["generate", "generate_one"]

DEG = math.pi / 180.0
RADIUS_NOISE_M = 0.015
ASK_DEG = 5.0
"""An operator that asks only when needed does not ask within this of its preferred view."""
REDRAWS = 20


def _count(value: object, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or int(value) < 0:
        raise ConfigError(f"{what} must be an integer >= 0, got {value!r}")
    return int(value)


def _family(name: str) -> Family:
    if name not in FAMILIES:
        raise UnknownChoiceError("operator family", name, FAMILIES)
    return FAMILIES[name]


def generate_one(family: str, seed: int, i: int) -> ControlSequence:
    """Record ``i`` of ``family`` under ``seed``: the same whatever else is generated.

    Its random stream is ``np.random.default_rng([seed, crc32(family), i])``.
    """
    fam = _family(family)
    seed, i = _count(seed, "seed"), _count(i, "record index")
    rng = np.random.default_rng([seed, zlib.crc32(fam.name.encode()), i])
    state = sample_state(fam.scene, rng)
    modes = fam.rule.modes(state)
    for _ in range(REDRAWS if fam.asks_when_needed else 0):
        if move_angle(current_view(state), modes[0].view) > ASK_DEG * DEG:
            break
        state = replace(state, camera=sample_camera(rng, state.target.position))
        modes = fam.rule.modes(state)
    k = int(rng.choice(len(modes), p=np.array([m.p for m in modes])))
    mode = modes[k].view
    start = current_view(state)
    sigma = fam.noise_deg * DEG
    success = bool(rng.random() < fam.success_rate)
    if success:
        outcome, final = "reached", perturb(mode, sigma, RADIUS_NOISE_M, rng)
    elif rng.random() < fam.p_early:
        f = float(rng.uniform(0.3, 0.8))
        mid = View(
            start.theta + f * (mode.theta - start.theta),
            start.phi + f * (mode.phi - start.phi),
            start.r + f * (mode.r - start.r),
        )
        outcome, final = "early", perturb(mid, sigma, RADIUS_NOISE_M, rng)
    else:
        outcome, final = "sloppy", perturb(mode, sigma * fam.failure_noise, 2 * RADIUS_NOISE_M, rng)
    waypoints, auto = plan(rng, start, final, fam.flight)
    rows, sources = fly(rng, start, waypoints, final, fam.flight, auto)
    rows[:, 1:] += state.target.position
    rows[0, 1:] = state.camera
    meta = {
        "operator": fam.name,
        "family_version": FROZEN_VERSION,
        "modes": [m.to_meta() for m in modes],
        "chosen": k,
        "outcome": outcome,
    }
    return record_attempt(state, rows, success=success, id=f"{fam.name}-{seed}-{i}", sources=sources, meta=meta)


def generate(family: str, n: int, seed: int) -> list[ControlSequence]:
    """``n`` records of ``family``, deterministic in ``(family, n, seed)``; record ``i`` is
    :func:`generate_one` ``(family, seed, i)`` whatever ``n``.

    Raises :class:`~telecam.errors.UnknownChoiceError` for an unknown family and
    :class:`~telecam.errors.ConfigError` for an ``n`` or ``seed`` that is not an integer >= 0.
    """
    _family(family)
    n = _count(n, "n")
    seed = _count(seed, "seed")
    return [generate_one(family, seed, i) for i in range(n)]
