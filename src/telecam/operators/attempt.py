"""One operator's camera attempt: which good view they go for, how they fly there, and whether it works.

Success (paper assumption 1, a rational operator): fly to the chosen mode's centre plus
the style's noise, sometimes first part of the way towards another good view
(exploring, stopping :data:`EXPLORE_STOP_DEG` short of it), sometimes past the final view
and back (overshooting). A current view already within :data:`CONTENT_DEG` of the
chosen centre is kept as it is (a one-row trajectory).

Failure (paper assumption 2: no view on the trajectory was good): the operator either
gives up part way to the chosen view or settles on a view at least
:data:`WRONG_VIEW_DEG` from every mode; either way the whole path keeps
:data:`FAIL_CLEARANCE_DEG` from every mode centre. A current view that is already that
close to a mode cannot fail for want of a view, so such a draw succeeds instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.distance import angle_between, angle_to_path
from telecam.geometry.region import FeasibleRegion
from telecam.geometry.spherical import rad, spherical_to_directions
from telecam.operators.flight import Flight
from telecam.operators.style import OperatorStyle

__all__ = [
    "CONTENT_DEG",
    "EXPLORE_STOP_DEG",
    "FAIL_CLEARANCE_DEG",
    "WRONG_VIEW_DEG",
    "Attempt",
    "plan_attempt",
]

CONTENT_DEG = 8.0
EXPLORE_STOP_DEG = 12.0
FAIL_CLEARANCE_DEG = 12.0
WRONG_VIEW_DEG = 25.0
EXPLORE_FRACTION = (0.4, 0.8)
GIVE_UP_FRACTION = (0.2, 0.7)
OVERSHOOT_DEG = (5.0, 15.0)
SPEED_SPREAD = 0.15
"""Each attempt's speed is the style's times ``1 +- SPEED_SPREAD``."""
WRONG_VIEW_TRIES = 8

Outcome = Literal["stay", "direct", "explore", "overshoot", "explore+overshoot", "gave_up", "wrong_view"]


@dataclass(frozen=True, eq=False)
class Attempt:
    """The flown trajectory ``angles`` ``(K + 1, 2)`` (theta, phi radians; row 0 is ``v_cur``),
    the outcome of the final action, what happened, and the index of the mode aimed at."""

    angles: NDArray[np.float64]
    success: bool
    outcome: Outcome
    choice: int


def _dirs(angles: NDArray[np.float64]) -> NDArray[np.float64]:
    return spherical_to_directions(angles[..., 0], angles[..., 1])


def _jitter(
    rng: np.random.Generator, view: NDArray[np.float64], sigma: float, region: FeasibleRegion
) -> NDArray[np.float64]:
    """``view`` moved by a 2-D Gaussian of ``sigma`` radians per tangent axis, clamped into the region."""
    n = rng.normal(0.0, sigma, size=2)
    theta, phi = region.clamp(view[0] + n[0], view[1] + n[1] / max(np.sin(view[0]), 1e-6))
    return np.array([float(theta), float(phi)])


def _clear(path: NDArray[np.float64], mode_dirs: NDArray[np.float64], clearance: float) -> bool:
    return bool(np.all(angle_to_path(mode_dirs, _dirs(path)) >= clearance))


def plan_attempt(
    rng: np.random.Generator,
    style: OperatorStyle,
    current: NDArray[np.float64],
    modes: NDArray[np.float64],
    probs: NDArray[np.float64],
    distances: NDArray[np.float64],
    region: FeasibleRegion,
) -> Attempt:
    """Fly one attempt from ``current`` (theta, phi) given the feasible ``modes`` ``(M, 2)``, the
    operator's choice probabilities ``probs`` ``(M,)`` and the angles ``distances`` ``(M,)`` from
    ``current`` to the modes (all angles radians)."""
    choice = min(int(np.searchsorted(np.cumsum(probs), rng.random() * probs.sum())), len(modes) - 1)
    speed = float(rad(style.speed_deg_s)) * (1.0 + SPEED_SPREAD * (2.0 * rng.random() - 1.0))
    flight = Flight(current, speed, style.eight_way)
    clearance = float(rad(FAIL_CLEARANCE_DEG))
    if rng.random() < style.failure_rate and distances.min() > clearance:
        failure = _fail(rng, flight, modes[choice], _dirs(modes), clearance, region)
        return Attempt(flight.angles(), False, failure, choice)

    final = _jitter(rng, modes[choice], float(rad(style.noise_deg)), region)
    if distances[choice] < rad(CONTENT_DEG):
        return Attempt(flight.angles(), True, "stay", choice)
    explore = rng.random() < style.exploration_rate
    overshoot = rng.random() < style.overshoot_rate
    if explore:
        _explore(rng, flight, choice, modes, probs, region)
    if overshoot:
        here = flight.here
        delta = final - here
        tangent = np.array([delta[0], delta[1] * np.sin(final[0])])
        norm = float(np.hypot(*tangent))
        if norm > 1e-6:
            extra = float(rad(rng.uniform(*OVERSHOOT_DEG))) / norm
            theta, phi = region.clamp(final[0] + extra * delta[0], final[1] + extra * delta[1])
            flight.go(np.array([float(theta), float(phi)]))
            flight.dwell(rng.uniform(0.1, 0.3))
    flight.go(final)
    outcome: Outcome = "direct"
    if explore or overshoot:
        outcome = "explore+overshoot" if explore and overshoot else "explore" if explore else "overshoot"
    return Attempt(flight.angles(), True, outcome, choice)


def _explore(
    rng: np.random.Generator,
    flight: Flight,
    choice: int,
    modes: NDArray[np.float64],
    probs: NDArray[np.float64],
    region: FeasibleRegion,
) -> None:
    """Fly part of the way towards another good view (or, with one mode, any view 30+ deg away), then pause."""
    others = [j for j in range(len(modes)) if j != choice]
    if others:
        p = probs[others] / probs[others].sum()
        other = modes[others[int(rng.choice(len(others), p=p))]]
        stop = float(rad(EXPLORE_STOP_DEG))
    else:
        for _ in range(WRONG_VIEW_TRIES):
            theta, phi = region.sample(rng)
            other = np.array([float(theta), float(phi)])
            if angle_between(_dirs(other), _dirs(modes[choice])) > rad(30.0):
                break
        stop = 0.0
    path = flight.path_to(other)
    keep = int(np.ceil(rng.uniform(*EXPLORE_FRACTION) * len(path)))
    near = angle_between(_dirs(path), _dirs(other)[None, :]) < stop
    if near.any():
        keep = min(keep, int(np.argmax(near)))
    if keep > 0:
        flight.add(path[:keep])
        flight.dwell(rng.uniform(0.3, 0.8))


def _fail(
    rng: np.random.Generator,
    flight: Flight,
    aim: NDArray[np.float64],
    mode_dirs: NDArray[np.float64],
    clearance: float,
    region: FeasibleRegion,
) -> Outcome:
    """Fly a failing attempt that stays ``clearance`` radians from every mode centre."""
    start = flight.angles()
    if rng.random() < 0.5:
        far = float(rad(WRONG_VIEW_DEG))
        for _ in range(WRONG_VIEW_TRIES):
            theta, phi = region.sample(rng)
            view = np.array([float(theta), float(phi)])
            if angle_between(mode_dirs, _dirs(view)[None, :]).min() < far:
                continue
            path = flight.path_to(view)
            if _clear(np.concatenate([start, path]), mode_dirs, clearance):
                flight.add(path)
                return "wrong_view"
    path = flight.path_to(aim)
    keep = int(rng.uniform(*GIVE_UP_FRACTION) * len(path))
    while keep > 0 and not _clear(np.concatenate([start, path[:keep]]), mode_dirs, clearance):
        keep -= 1
    flight.add(path[:keep])
    return "gave_up"
