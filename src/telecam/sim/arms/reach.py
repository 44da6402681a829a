"""Which views the camera arm can take: the closed-form solutions of a camera pose, tested for
collisions, over candidate viewpoints (the paper's IK failures, Sec. 5).

A view ``(theta, phi, r)`` about a target is *reachable* when some joint solution of the UR10e
puts the camera there looking at the target with no roll, inside the joint limits, touching
neither the table, nor itself, nor the gripper arm (at its configuration of the moment; the
gripper arm's home by default). A direction is reachable when it is at some radius of the band
(``r = 0.6 +- 0.1`` m, sampled at ``radii``). :class:`ReachableViews` caches the answer per target
position (to the millimetre), for the predictor's and the planner's candidate masks.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError
from telecam.geometry.candidates import CandidateSet
from telecam.geometry.reach import reachable_prefix
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import Viewpoint, directions_to_spherical, unit
from telecam.sim.arms.model import ArmsModel, camera_pose, tcp_pose
from telecam.sim.arms.ur import dh_frames, inverse_kinematics
from telecam.sim.tasks import GRIPPER_START

__all__ = [
    "DEFAULT_RADII",
    "PARKED",
    "ArmReach",
    "ReachableViews",
    "any_feasible",
    "feasible_solutions",
    "home_configuration",
    "region_grid",
    "start_postures",
    "wrap_near",
]

FloatArray = NDArray[np.float64]
DEFAULT_RADII = DEFAULT_REGION.band_radii
"""Radii, metres, at which the band ``r = 0.6 +- 0.1`` m is tested."""


def wrap_near(q: ArrayLike, lower: ArrayLike, upper: ArrayLike, near: ArrayLike | None = None) -> FloatArray | None:
    """``q`` ``(6,)`` rad shifted by whole turns per joint into the limits ``lower``..``upper``, each
    joint nearest ``near`` (default 0: the posture as the closed form gives it; the arm's joints
    now: the same posture with no turn the arm would have to make), or ``None`` where a joint has no
    turn in its range.

    >>> wrap_near([3.0], [-np.pi], [np.pi], near=[-3.0]).round(3).tolist()  # -3.283 would leave the range
    [3.0]
    >>> wrap_near([3.0], [-2 * np.pi], [2 * np.pi], near=[-3.0]).round(3).tolist()  # the turn nearer -3
    [-3.283]
    """
    q = np.asarray(q, dtype=np.float64)
    lo, hi = np.asarray(lower, dtype=np.float64), np.asarray(upper, dtype=np.float64)
    ref = np.zeros_like(q) if near is None else np.asarray(near, dtype=np.float64)
    out = q.copy()
    for i in range(len(q)):
        cand = q[i] + 2 * np.pi * np.arange(-2, 3)
        ok = (cand >= lo[i]) & (cand <= hi[i])
        if not ok.any():
            return None
        out[i] = cand[ok][np.argmin(np.abs(cand[ok] - ref[i]))]
    return out


def _feasible(model: ArmsModel, name: str, tool_pose: ArrayLike) -> Iterator[FloatArray]:
    """The collision-free joint solutions ``(6,)`` rad of arm ``name`` for ``tool_pose``, one by one
    (``model`` holds the last one tried; the callers put the arm back)."""
    arm, _ = model.arm(name)
    lower, upper = np.array(arm.lower), np.array(arm.upper)
    for q in inverse_kinematics(arm, model.flange_target(name, tool_pose)):
        if not np.isfinite(q[0]):
            continue
        q = wrap_near(q, lower, upper)
        if q is None:
            continue
        model.set(**{name: q})
        if not model.in_collision():
            yield q


def feasible_solutions(model: ArmsModel, name: str, tool_pose: ArrayLike) -> FloatArray:
    """The collision-free joint solutions ``(k, 6)`` rad of arm ``name`` for ``tool_pose`` ``(4, 4)``
    (world), the other arm where it is in ``model``; ``k`` may be 0. Leaves ``model`` as it was."""
    before = model.q(name)
    found = list(_feasible(model, name, tool_pose))
    model.set(**{name: before})
    return np.array(found).reshape(-1, 6)


def any_feasible(model: ArmsModel, name: str, tool_pose: ArrayLike) -> bool:
    """Whether arm ``name`` has a collision-free solution for ``tool_pose`` ``(4, 4)`` (world): the
    test of :func:`feasible_solutions`, ended at the first solution found (about a fifth of its
    cost on a reachable view). Leaves ``model`` as it was."""
    before = model.q(name)
    found = next(_feasible(model, name, tool_pose), None) is not None
    model.set(**{name: before})
    return found


def _elbow_up(model: ArmsModel, name: str, solutions: FloatArray) -> FloatArray:
    """The solution whose elbow stands highest (the usual, table-clearing posture)."""
    arm, _ = model.arm(name)
    heights = dh_frames(arm, solutions)[:, 1, 2, 3]
    return solutions[int(np.argmax(heights))]


def home_configuration(model: ArmsModel, name: str, tool_pose: ArrayLike) -> FloatArray:
    """Elbow-up, collision-free joint angles (6,) of arm ``name`` for ``tool_pose`` ``(4, 4)``."""
    sols = feasible_solutions(model, name, tool_pose)
    if len(sols) == 0:
        raise ConfigError(f"the {name} arm cannot reach the pose {np.asarray(tool_pose)[:3, 3].round(3).tolist()}")
    return _elbow_up(model, name, sols)


PARKED = (0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0)
"""A UR arm standing straight up (rad): where the camera arm waits while the gripper arm's start
posture is found."""


def start_postures(
    model: ArmsModel, gripper: Sequence[float], view: Viewpoint, centre: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Both arms' start joint angles ``(6,)`` rad: the gripper arm's for the TCP at ``gripper``
    ``(x, y, z, yaw)`` (found with the camera arm parked upright), then the camera arm's for ``view``
    about ``centre`` (3,). ``model`` is left at them."""
    x, y, z, yaw = gripper
    model.set(camera=PARKED)
    qg = home_configuration(model, "gripper", tcp_pose((x, y, z), yaw))
    model.set(gripper=qg)
    qc = home_configuration(model, "camera", camera_pose(view, centre))
    model.set(camera=qc)
    return qg, qc


def region_grid(region: FeasibleRegion = DEFAULT_REGION, step_deg: float = 5.0) -> FloatArray:
    """Unit directions ``(n, 3)`` on a ``step_deg`` grid of ``theta`` x ``phi`` over ``region``
    (its edges included).

    >>> region_grid(step_deg=10.0).shape
    (90, 3)
    """
    t0, t1, p0, p1 = region.bounds_rad
    step = np.radians(step_deg)
    theta = np.linspace(t0, t1, round((t1 - t0) / step) + 1)
    phi = np.linspace(p0, p1, round((p1 - p0) / step) + 1)
    tt, pp = np.meshgrid(theta, phi, indexing="ij")
    s = np.sin(tt.ravel())
    return np.stack([s * np.cos(pp.ravel()), s * np.sin(pp.ravel()), np.cos(tt.ravel())], axis=1)


class ArmReach:
    """The camera arm's reach in a live two-arm workplace (a :class:`telecam.geometry.reach.ViewReach`):
    each view is solved in closed form against the gripper arm where it is now (``gripper_q()``,
    joint angles ``(6,)`` rad), with no cache, since that arm moves (about 1 ms a view, docs/sim.md).
    ``radii``: the band it tests (metres)."""

    def __init__(
        self,
        gripper_q: Callable[[], ArrayLike],
        radii: Sequence[float] = DEFAULT_RADII,
        model: ArmsModel | None = None,
    ) -> None:
        if not radii or not all(r > 0 for r in radii):
            raise ConfigError(f"radii must be positive, got {radii}")
        self.radii = tuple(float(r) for r in radii)
        self.model = model if model is not None else ArmsModel()
        self._gripper_q = gripper_q

    def reachable(self, view: Viewpoint, target: NDArray[np.float64]) -> bool:
        """Whether the camera arm can take ``view`` about ``target`` (3,) metres, the gripper arm as it is now."""
        self.model.set(gripper=self._gripper_q())
        return any_feasible(self.model, "camera", camera_pose(view, target))


class ReachableViews:
    """Reachability of ``directions`` ``(M, 3)`` (unit, world-aligned, from the target) at
    ``radii`` for the camera arm, cached per target position; the gripper arm stands at
    ``gripper_q`` (6,) rad (default: its home above the table, :data:`GRIPPER_START`)."""

    def __init__(
        self,
        directions: ArrayLike,
        radii: Sequence[float] = DEFAULT_RADII,
        gripper_q: ArrayLike | None = None,
        model: ArmsModel | None = None,
    ) -> None:
        d = np.asarray(directions, dtype=np.float64)
        if d.ndim != 2 or d.shape[1] != 3 or len(d) == 0:
            raise ConfigError(f"directions must have shape (M, 3), got {d.shape}")
        if not radii or not all(r > 0 for r in radii):
            raise ConfigError(f"radii must be positive, got {radii}")
        self.directions = unit(d)
        self.radii = tuple(float(r) for r in radii)
        self.model = model if model is not None else ArmsModel()
        if gripper_q is None:
            x, y, z, yaw = GRIPPER_START
            self.model.set(camera=PARKED)
            gripper_q = home_configuration(self.model, "gripper", tcp_pose((x, y, z), yaw))
        self.gripper_q = np.asarray(gripper_q, dtype=np.float64)
        self._cache: dict[tuple[int, ...], NDArray[np.bool_]] = {}

    @classmethod
    def for_candidates(cls, candidates: CandidateSet, **kwargs: Any) -> ReachableViews:
        """Reachability of a candidate set's viewpoints (``candidates.directions``)."""
        return cls(candidates.directions, **kwargs)

    def reachable(self, view: Viewpoint, target: ArrayLike) -> bool:
        """Whether the camera arm can take ``view`` about ``target`` (3,) (one view, no cache)."""
        self.model.set(gripper=self.gripper_q)
        return any_feasible(self.model, "camera", camera_pose(view, target))

    def reachable_prefix(self, path: Sequence[Viewpoint], target: ArrayLike) -> int:
        """How many views at the start of ``path`` the camera arm can take about ``target`` (3,)
        (:func:`telecam.geometry.reach.reachable_prefix`)."""
        return reachable_prefix(self, path, np.asarray(target, dtype=np.float64))

    @cached_property
    def _views(self) -> list[list[Viewpoint]]:
        theta, phi, _ = directions_to_spherical(self.directions)
        return [[Viewpoint(float(t), float(p), r) for r in self.radii] for t, p in zip(theta, phi, strict=True)]

    def table(self, target: ArrayLike) -> NDArray[np.bool_]:
        """Reachable ``(M, len(radii))``: direction ``i`` at radius ``j`` about ``target`` (3,) metres."""
        c = np.asarray(target, dtype=np.float64)
        if c.shape != (3,) or not np.all(np.isfinite(c)):
            raise ConfigError(f"target must be 3 finite numbers, got {c}")
        key = tuple(int(v) for v in np.round(c * 1000.0))
        if key not in self._cache:
            self.model.set(gripper=self.gripper_q)
            out = np.zeros((len(self.directions), len(self.radii)), dtype=bool)
            for i, views in enumerate(self._views):
                for j, view in enumerate(views):
                    out[i, j] = len(feasible_solutions(self.model, "camera", camera_pose(view, c))) > 0
            self._cache[key] = out
        return self._cache[key]

    def mask(self, target: ArrayLike) -> NDArray[np.bool_]:
        """Directions ``(M,)`` reachable at some radius of the band about ``target`` (3,)."""
        return np.asarray(self.table(target).any(axis=1))
