"""Measures of a trial (paper Sec. 4.1): placement IoU, success, and the trial's times.

The alignment quality is the intersection-over-union of the placed cube's top surface, seen
from above (its projection on the xy plane), with the square target area; polygons are
:mod:`shapely`'s. A placement succeeds when the IoU is above ``SUCCESS_IOU`` (0.3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from shapely.geometry import Polygon

from telecam.errors import ConfigError
from telecam.geometry.rotations import quat_to_matrix
from telecam.sim.constants import CUBE_SIZE, PLACED_HEIGHT_TOLERANCE, SUCCESS_IOU

__all__ = ["TrialResult", "placement_iou", "polygon_iou", "square", "top_face"]

_CORNERS = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]], dtype=np.float64)


def square(centre: ArrayLike, yaw: float, size: float = CUBE_SIZE) -> Polygon:
    """The square of edge ``size`` metres centred at ``centre`` (x, y), turned by ``yaw`` rad.

    >>> round(square([0.0, 0.0], 0.3, 0.05).area, 6)
    0.0025
    """
    c = np.asarray(centre, dtype=np.float64)[:2]
    rot = np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])
    return Polygon(c + (_CORNERS * size / 2) @ rot.T)


def top_face(position: ArrayLike, quaternion: ArrayLike, size: float = CUBE_SIZE) -> tuple[Polygon, float]:
    """The top face of a cube, projected on the xy plane, and that face's height (metres).

    The top face is the face whose outward normal points most upwards; a tilted cube gives
    a smaller (foreshortened) polygon.
    """
    p = np.asarray(position, dtype=np.float64)
    r = quat_to_matrix(quaternion)
    axis = int(np.argmax(np.abs(r[2])))
    sign = 1.0 if r[2, axis] >= 0 else -1.0
    normal = sign * r[:, axis]
    u, v = (r[:, k] for k in range(3) if k != axis)
    centre = p + normal * size / 2
    corners = centre + (_CORNERS[:, :1] * u + _CORNERS[:, 1:] * v) * size / 2
    return Polygon(corners[:, :2]), float(centre[2])


def polygon_iou(a: Polygon, b: Polygon) -> float:
    """Intersection over union of two polygons (0 when both are empty).

    Two equal squares of edge ``s`` offset by ``d`` along an edge have IoU ``(s - d) / (s + d)``:

    >>> round(polygon_iou(square([0, 0], 0.0, 1.0), square([0.5, 0], 0.0, 1.0)), 6)
    0.333333
    """
    union = a.union(b).area
    return float(a.intersection(b).area / union) if union > 0 else 0.0


def placement_iou(
    cube_position: ArrayLike,
    cube_quaternion: ArrayLike,
    target_centre: ArrayLike,
    target_yaw: float,
    surface_z: float,
    size: float = CUBE_SIZE,
    height_tolerance: float = PLACED_HEIGHT_TOLERANCE,
) -> float:
    """IoU of a cube's top face with the target square at height ``surface_z``.

    The cube counts only when it rests at the target's level: its top face must be within
    ``height_tolerance`` metres of ``surface_z + size``; otherwise the IoU is 0.

    >>> round(placement_iou([0.01, 0.0, 0.025], [1, 0, 0, 0], [0.0, 0.0], 0.0, 0.0, size=0.05), 6)
    0.666667
    """
    face, top_z = top_face(cube_position, cube_quaternion, size)
    if abs(top_z - (surface_z + size)) > height_tolerance:
        return 0.0
    return polygon_iou(face, square(target_centre, target_yaw, size))


@dataclass(frozen=True)
class TrialResult:
    """The measures of one trial, in simulated seconds.

    ``task_time``: reset to the end of the trial (or to now, while it runs); ``camera_time``:
    time spent under camera control; ``manipulation_time = task_time - camera_time``.
    ``iou``: the placement's IoU (``None`` for the pick task or before a placement);
    ``success``: the pick held the cube off the table (pick task; :mod:`telecam.sim.grasp`) or the
    IoU is over ``SUCCESS_IOU``; ``pick_success``: ``None`` until the pick is decided; ``dropped``:
    the cube left the closed fingers (while lifting: the pick failed; after it was held: the trial
    ended there, a failure).
    """

    task: str
    done: bool
    success: bool
    pick_success: bool | None
    iou: float | None
    task_time: float
    camera_time: float
    dropped: bool = False

    def __post_init__(self) -> None:
        if not 0.0 <= self.camera_time <= self.task_time + 1e-9:
            raise ConfigError(f"trial times: need 0 <= camera {self.camera_time} <= task {self.task_time} s")
        if self.iou is not None and not 0.0 <= self.iou <= 1.0:
            raise ConfigError(f"trial IoU must be in [0, 1], got {self.iou}")

    @property
    def manipulation_time(self) -> float:
        """Task time minus camera time, seconds."""
        return self.task_time - self.camera_time

    @staticmethod
    def placed(iou: float) -> bool:
        """Whether a placement of this IoU succeeds.

        >>> TrialResult.placed(0.31), TrialResult.placed(0.3)
        (True, False)
        """
        return iou > SUCCESS_IOU
