"""The four tasks of the paper (Fig. 5, Study 2) and their initial states.

A task is a layout of cubes on the table: the red cube to be grasped, the wooden cubes of the
place configuration, and the square place target (marked with an X) the red cube must cover.
``pick`` has no place target. Study 1 uses one fixed initial state per task
(:func:`task_spec`); Study 2 places the cubes at random, seeded (:func:`random_spec`).

Levels count cube heights above the table: a cube at level 0 rests on the table, level 1 on
top of a level-0 cube; a target at level ``k`` is a square at height ``TABLE_TOP_Z + k *
CUBE_SIZE``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.rotations import rot_z
from telecam.geometry.spherical import Viewpoint
from telecam.sim.constants import CUBE_HALF, CUBE_SIZE, SIDE_GAP, TABLE_HALF_SIZE, TABLE_TOP_Z, WORKSPACE_HIGH

__all__ = ["TASKS", "Placement", "TaskSpec", "random_spec", "task_spec"]

TASKS = ("pick", "top-place", "side-place", "top-side-place")
"""The simulated tasks: the pick sub-task alone and the three place configurations of Fig. 5."""

PITCH = CUBE_SIZE + SIDE_GAP
"""Centre distance, metres, of two cubes standing side by side."""
MIN_SEPARATION = 0.09
"""Closest distance, metres, of two footprints' centres in a random layout (a cube's diagonal is 0.071)."""
RED_REGION = ((-0.15, 0.15), (-0.25, -0.06))
"""(x, y) ranges, metres, of the red cube in a random layout."""
PLACE_REGION = ((-0.15, 0.15), (0.06, 0.22))
"""(x, y) ranges, metres, of the place configuration's anchor in a random layout."""
MAX_RANDOM_YAW = np.pi / 4
GRIPPER_START = (0.10, 0.0, TABLE_TOP_Z + 0.25, 0.0)
"""Initial gripper pose ``(x, y, z, yaw)``, the same in every task (as in Study 2)."""
START_VIEW_DEG = (55.0, 20.0)
"""Initial camera view ``(theta, phi)`` in degrees, when a reset names none."""


@dataclass(frozen=True)
class Placement:
    """A square footprint on the table or on cubes: centre ``(x, y)`` metres, ``level``, ``yaw`` rad."""

    x: float
    y: float
    yaw: float = 0.0
    level: int = 0

    def __post_init__(self) -> None:
        if not all(np.isfinite(v) for v in (self.x, self.y, self.yaw)):
            raise ConfigError(f"placement must be finite, got {(self.x, self.y, self.yaw)}")
        if not (abs(self.x) <= TABLE_HALF_SIZE[0] - CUBE_HALF and abs(self.y) <= TABLE_HALF_SIZE[1] - CUBE_HALF):
            raise ConfigError(f"placement ({self.x:.3f}, {self.y:.3f}) m is off the table {TABLE_HALF_SIZE}")
        if self.level not in (0, 1, 2):
            raise ConfigError(f"placement level must be 0, 1 or 2, got {self.level}")

    @property
    def surface_z(self) -> float:
        """Height of the footprint's supporting surface, metres."""
        return TABLE_TOP_Z + self.level * CUBE_SIZE

    @property
    def centre(self) -> NDArray[np.float64]:
        """Centre of a cube resting on this footprint, shape ``(3,)``, metres."""
        return np.array([self.x, self.y, self.surface_z + CUBE_HALF])

    def offset(self, dx: float, dy: float, level: int) -> Placement:
        """The footprint ``(dx, dy)`` metres away in this one's own frame, at ``level``."""
        d = rot_z(self.yaw)[:2, :2] @ np.array([dx, dy])
        return Placement(self.x + float(d[0]), self.y + float(d[1]), self.yaw, level)


@dataclass(frozen=True)
class TaskSpec:
    """One task's initial state.

    ``red``: the cube to grasp (level 0). ``cubes``: the wooden cubes, bottom ones first.
    ``target``: the place target (``None`` for ``pick``). ``gripper``: initial ``(x, y, z, yaw)``
    of the tool centre point (metres, rad), fingers open. ``view``: initial camera view.
    """

    name: str
    red: Placement
    cubes: tuple[Placement, ...] = ()
    target: Placement | None = None
    gripper: tuple[float, float, float, float] = GRIPPER_START
    view: Viewpoint = field(default_factory=lambda: Viewpoint.from_degrees(*START_VIEW_DEG))

    def __post_init__(self) -> None:
        if self.name not in TASKS:
            raise UnknownChoiceError("task", self.name, TASKS)
        if (self.target is None) != (self.name == "pick"):
            raise ConfigError(f"task {self.name!r}: a place target is needed exactly for the place tasks")
        if self.red.level != 0:
            raise ConfigError(f"task {self.name!r}: the red cube must start on the table, got level {self.red.level}")
        if len(self.gripper) != 4 or not all(np.isfinite(v) for v in self.gripper):
            raise ConfigError(f"task {self.name!r}: gripper start must be 4 finite numbers, got {self.gripper}")
        if not TABLE_TOP_Z + 0.1 <= self.gripper[2] <= WORKSPACE_HIGH[2]:
            raise ConfigError(f"task {self.name!r}: gripper start height {self.gripper[2]} m is out of the workspace")

    @property
    def kind(self) -> Literal["pick", "place"]:
        """``"pick"`` for the pick task, ``"place"`` for the pick-and-place tasks."""
        return "pick" if self.name == "pick" else "place"


def _configuration(name: str, anchor: Placement) -> tuple[tuple[Placement, ...], Placement | None]:
    """The wooden cubes and the target of a place configuration anchored at ``anchor``."""
    if name == "pick":
        return (), None
    if name == "top-place":  # stack the red cube on a cube
        return (anchor,), replace(anchor, level=1)
    if name == "side-place":  # beside a cube, aligned with it
        return (anchor,), anchor.offset(0.0, -PITCH, 0)
    if name == "top-side-place":  # on a cube, beside a cube standing on its neighbour
        neighbour = anchor.offset(0.0, PITCH, 0)
        return (anchor, neighbour, replace(neighbour, level=1)), replace(anchor, level=1)
    raise UnknownChoiceError("task", name, TASKS)


_FIXED = {
    # name: (red cube, anchor of the place configuration), as in Study 1 (fixed per task)
    "pick": (Placement(0.02, -0.06, 0.30), None),
    "top-place": (Placement(0.03, -0.13, 0.0), Placement(-0.02, 0.10, 0.0)),
    "side-place": (Placement(0.03, -0.15, 0.25), Placement(-0.02, 0.14, 0.0)),
    "top-side-place": (Placement(0.04, -0.14, -0.20), Placement(-0.03, 0.06, 0.15)),
}


def task_spec(name: str) -> TaskSpec:
    """The fixed initial state of task ``name`` (Study 1).

    >>> task_spec("top-place").target.level
    1
    """
    if name not in TASKS:
        raise UnknownChoiceError("task", name, TASKS)
    red, anchor = _FIXED[name]
    cubes, target = _configuration(name, anchor) if anchor is not None else ((), None)
    return TaskSpec(name, red, cubes, target)


def random_spec(name: str, rng: np.random.Generator, max_tries: int = 200) -> TaskSpec:
    """Task ``name`` with the red cube and the place configuration at random (Study 2).

    Positions are uniform in :data:`RED_REGION` and :data:`PLACE_REGION`, yaws uniform in
    ``+-MAX_RANDOM_YAW``; layouts with footprints closer than :data:`MIN_SEPARATION` are drawn again.

    >>> a = random_spec("side-place", np.random.default_rng(3))
    >>> a == random_spec("side-place", np.random.default_rng(3))
    True
    """
    if name not in TASKS:
        raise UnknownChoiceError("task", name, TASKS)
    for _ in range(max_tries):
        red = _draw(rng, RED_REGION)
        anchor = _draw(rng, PLACE_REGION)
        cubes, target = _configuration(name, anchor)
        feet = [red, *(c for c in cubes if c.level == 0), *((target,) if target is not None else ())]
        xy = np.array([[p.x, p.y] for p in feet])
        if np.all(np.linalg.norm(xy[1:] - xy[0], axis=1) >= MIN_SEPARATION):
            return TaskSpec(name, red, cubes, target)
    raise ConfigError(f"task {name!r}: no random layout found in {max_tries} tries")


def _draw(rng: np.random.Generator, region: tuple[tuple[float, float], tuple[float, float]]) -> Placement:
    (x0, x1), (y0, y1) = region
    return Placement(float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)), float(rng.uniform(-1, 1) * MAX_RANDOM_YAW))
