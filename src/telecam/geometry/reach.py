"""Which views a robot's camera can actually take: its reach, a bound inside the feasible region.

The feasible region (:mod:`telecam.geometry.region`) is a box in ``(theta, phi)`` and a radius
band; a camera on a robot arm reaches less (the paper's IK failures, Sec. 5). A :class:`ViewReach`
answers for one view about one target, for the arms where they are now (the two-arm workplace's is
:class:`telecam.sim.arms.reach.ArmReach`); an ideal camera (the floating rig) has no reach object
and takes every view of the region. The predictor asks it before it returns a view, the path
planner along a flight (:func:`reachable_prefix`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.spherical import Viewpoint

__all__ = ["ViewReach", "reachable_prefix", "reachable_radius"]


@runtime_checkable
class ViewReach(Protocol):
    """A camera's reach: ``radii`` (metres, the band's radii it tests) and ``reachable(view,
    target)``, whether the camera can take ``view`` about ``target`` ``(3,)`` metres now."""

    radii: tuple[float, ...]

    def reachable(self, view: Viewpoint, target: NDArray[np.float64]) -> bool: ...


def reachable_radius(
    reach: ViewReach, theta: float, phi: float, target: NDArray[np.float64], preferred: float
) -> float | None:
    """The radius (metres) of ``reach.radii`` nearest ``preferred`` at which the direction ``(theta,
    phi)`` (radians) about ``target`` ``(3,)`` is reachable, or ``None`` where it is at none.

    >>> class Above:  # a toy reach: only views within 45 deg of the zenith, only at 0.5 m
    ...     radii = (0.5, 0.6, 0.7)
    ...     def reachable(self, view, target):
    ...         return view.theta <= np.pi / 4 and view.r == 0.5
    >>> reachable_radius(Above(), 0.3, 0.0, np.zeros(3), 0.6), reachable_radius(Above(), 1.0, 0.0, np.zeros(3), 0.6)
    (0.5, None)
    """
    for r in sorted(reach.radii, key=lambda x: (abs(x - preferred), x)):
        if reach.reachable(Viewpoint(theta, phi, r), target):
            return float(r)
    return None


def reachable_prefix(reach: ViewReach, views: Sequence[Viewpoint], target: NDArray[np.float64]) -> int:
    """How many views at the start of ``views`` (a flight's samples) the camera can take about
    ``target`` ``(3,)`` before the first it cannot (``len(views)``: all of them).

    >>> class Left:  # a toy reach: phi <= 0 only
    ...     radii = (0.6,)
    ...     def reachable(self, view, target):
    ...         return view.phi <= 0.0
    >>> reachable_prefix(Left(), [Viewpoint(1.0, p, 0.6) for p in (-0.2, -0.1, 0.0, 0.1, -0.1)], np.zeros(3))
    3
    """
    for k, view in enumerate(views):
        if not reach.reachable(view, target):
            return k
    return len(views)
