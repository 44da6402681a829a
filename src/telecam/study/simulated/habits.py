"""A participant's camera habits: which view it wants, how it flies there, whether it accepts one.

The participant wants to see the direction ``u`` (world, unit) along which it expects the
largest error, known or not, in units of its tolerances (:func:`uncertain_direction` with
``expected=True``: the covariance plus the mean's outer product). The views that show an
error along ``u`` are those perpendicular to it: the geometric preference that
:mod:`telecam.operators.preference` documents for the simulated operators, reused here
(:func:`preferred_view`): a mostly vertical ``u`` gives the ``descend`` family (low views
square to the cube's faces), a horizontal one the ``lateral`` family, one in between the
``approach`` family, and an uncertain yaw the ``rotate`` family (from above). The participant
picks one of the feasible modes with the operators' choice probabilities (nearest first,
its handedness), weighed by how sure it expects to be after a look from each
(:data:`INFO_WEIGHT`: a rational participant in the paper's sense), and settles with its view
noise.

It flies there with the trackpad (:func:`trackpad_towards`), and in ``assist`` it accepts a
flight that heads within ``accept_deg(trust)`` of a view it would choose (:func:`accept_angle`).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.distance import angle_between
from telecam.geometry.region import FeasibleRegion
from telecam.geometry.spherical import Viewpoint, rad, spherical_to_directions, wrap_angle
from telecam.operators.preference import choice_probabilities, feasible_modes, ideal_modes, mode_distances
from telecam.operators.scenario import APPROACH, DESCEND, LATERAL, ROTATE
from telecam.operators.style import OperatorStyle
from telecam.study.simulated.perception import Belief

__all__ = [
    "ARRIVE_DEG",
    "HOMING_S",
    "INFO_WEIGHT",
    "accept_angle",
    "preferred_view",
    "trackpad_towards",
    "uncertain_direction",
    "view_family",
]

VERTICAL_DEG = 35.0
"""A direction within this of the vertical is a vertical error (``descend`` family)."""
HORIZONTAL_DEG = 15.0
"""A direction within this of the horizontal is a horizontal error (``lateral`` family)."""
ARRIVE_DEG = 2.0
"""A trackpad flight ends this close to its goal."""
HOMING_S = 0.5
"""Time constant (s) of the slow-down as a trackpad flight nears its goal."""
INFO_WEIGHT = 2.0
"""Logits per tolerance unit of expected doubt left after a look: how a participant weighs what a
mode of the preferred family would show it against how far it is."""

FloatArray = NDArray[np.float64]


def uncertain_direction(
    belief: Belief, tol: FloatArray, yaw_tol: float, *, expected: bool = False
) -> tuple[float, FloatArray, bool]:
    """How unsure the belief is, in tolerances (``> 1``: not sure enough), the world direction
    ``u`` (3,) of the largest uncertainty relative to the tolerance along it (the top of the
    generalised Rayleigh quotient ``u' M u / u' T^2 u``), and whether the yaw is the larger worry.

    With ``expected``, the expected squared error ``cov + mean mean^T`` instead of ``cov``: the
    direction in which the participant expects the largest error, known or not (where it wants
    to look). ``tol`` (3,) metres per world axis; ``yaw_tol`` radians.

    >>> b = Belief(np.zeros(3), 0.001, 0.0, 0.001)
    >>> b.cov[1, 1] = 0.01**2
    >>> r, u, yaw = uncertain_direction(b, np.array([0.005, 0.005, 0.01]), 0.05)
    >>> round(r, 3), np.abs(u).round(3).tolist(), yaw
    (2.0, [0.0, 1.0, 0.0], False)
    >>> b.mean[:] = [0.03, 0.0, 0.0]
    >>> np.abs(uncertain_direction(b, np.array([0.005, 0.005, 0.01]), 0.05, expected=True)[1]).round(3).tolist()
    [1.0, 0.0, 0.0]
    """
    d = 1.0 / np.asarray(tol, dtype=np.float64)
    m = belief.cov + (np.outer(belief.mean, belief.mean) if expected else 0.0)
    w, v = np.linalg.eigh(m * np.outer(d, d))
    ratio = float(np.sqrt(max(w[-1], 0.0)))
    u = v[:, -1] * d  # the world direction maximising (u' M u) / (u' T^2 u), T = diag(tol)
    u = u / np.linalg.norm(u)
    yaw_ratio = float(np.sqrt(belief.yaw_var + (belief.yaw**2 if expected else 0.0))) / yaw_tol
    if yaw_ratio > ratio:
        return yaw_ratio, u, True
    return ratio, u, False


def view_family(u: FloatArray, yaw: bool) -> tuple[int, float, float]:
    """The operators' phase code whose family of views shows ``u`` best, the azimuth of ``u``'s
    horizontal part and its pitch below the horizontal (radians).

    >>> view_family(np.array([0.0, 0.0, 1.0]), False)[0] == DESCEND
    True
    >>> code, az, pitch = view_family(np.array([0.0, -1.0, 0.0]), False)
    >>> code == LATERAL, round(float(np.degrees(az)), 3)
    (True, -90.0)
    """
    if yaw:
        return ROTATE, 0.0, 0.0
    u = np.asarray(u, dtype=np.float64)
    if u[2] > 0:
        u = -u  # the same axis, pointing down: the pitch is then positive
    horizontal = float(np.hypot(u[0], u[1]))
    pitch = float(np.arctan2(-u[2], horizontal))
    azimuth = float(np.arctan2(u[1], u[0])) if horizontal > 1e-9 else 0.0
    if pitch > rad(90.0 - VERTICAL_DEG):
        return DESCEND, 0.0, np.pi / 2
    if pitch < rad(HORIZONTAL_DEG):
        return LATERAL, azimuth, 0.0
    return APPROACH, azimuth, pitch


def preferred_view(
    rng: np.random.Generator,
    style: OperatorStyle,
    u: FloatArray,
    yaw: bool,
    current: Viewpoint,
    cube_yaw: float,
    region: FeasibleRegion,
    utility: Callable[[FloatArray], FloatArray] | None = None,
) -> tuple[Viewpoint, FloatArray]:
    """The view the participant goes for (at ``current``'s radius, inside ``region``) and all
    the feasible modes it would have been content with ``(M, 2)`` (theta, phi radians).

    ``utility(modes)`` (``(M,)`` logits) adds to the operators' choice logits what the
    participant expects to learn from each mode (:data:`INFO_WEIGHT` per tolerance)."""
    code, azimuth, pitch = view_family(u, yaw)
    cur = np.array([[current.theta, current.phi]])
    modes, valid = ideal_modes(
        np.array([code]),
        np.array([cube_yaw]),
        np.array([azimuth]),
        np.array([pitch]),
        np.array([current.phi]),
        float(rad(style.elevation_offset_deg)),
        region,
    )
    modes, valid = feasible_modes(modes, valid, region)
    probs = choice_probabilities(modes, valid, cur, mode_distances(modes, cur), style)[0][valid[0]]
    ok = modes[0, valid[0]]
    if utility is not None:
        logits = np.log(np.maximum(probs, 1e-300)) + utility(ok)
        probs = np.exp(logits - logits.max())
        probs /= probs.sum()
    choice = min(int(np.searchsorted(np.cumsum(probs), rng.random())), len(ok) - 1)
    theta, phi = ok[choice]
    sigma = float(rad(style.noise_deg))
    n = rng.normal(0.0, sigma, size=2)
    t, p = region.clamp(theta + n[0], phi + n[1] / max(np.sin(theta), 1e-6))
    return Viewpoint(float(t), float(p), current.r), ok


def angle_to_modes(view: Viewpoint, modes: FloatArray) -> float:
    """The smallest angle (radians) from ``view`` to any of ``modes`` ``(M, 2)``."""
    dirs = spherical_to_directions(modes[:, 0], modes[:, 1])
    return float(np.min(angle_between(dirs, view.direction[None, :])))


def accept_angle(trust: float) -> float:
    """How far (radians) an assistive view may lie from the participant's own choices and still
    be accepted: 10 deg for no trust, 60 deg for full trust.

    >>> round(float(np.degrees(accept_angle(0.5))), 3)
    35.0
    """
    return float(rad(10.0 + 50.0 * float(trust)))


def trackpad_towards(current: Viewpoint, goal: Viewpoint, speed: float, dt: float, gain: float) -> FloatArray | None:
    """The trackpad input ``(right, up)`` that flies ``current`` towards ``goal`` for ``dt``
    seconds with a camera of ``speed`` rad/s under full input: pushed at most ``gain``, and
    eased off over the last :data:`HOMING_S` seconds of the way (a person homes in on a view
    the way any aimed movement ends, slowing down as it gets close); ``None`` once within
    :data:`ARRIVE_DEG`.

    >>> v = trackpad_towards(Viewpoint.from_degrees(60, 0), Viewpoint.from_degrees(60, 40), np.radians(45), 0.1, 0.9)
    >>> v.round(3).tolist()
    [0.9, -0.0]
    """
    dtheta = goal.theta - current.theta
    dphi = float(wrap_angle(goal.phi - current.phi))
    tangent = np.array([dphi * np.sin(current.theta), -dtheta])
    dist = float(np.hypot(*tangent))
    if dist < rad(ARRIVE_DEG):
        return None
    push = min(float(gain), dist / max(speed * max(HOMING_S, dt), 1e-9))
    return tangent / dist * push
