"""The frame the gripper keys move in, and where each key moves it on the video.

Two frames (:data:`MOTION_FRAMES`), chosen by ``StationConfig.motion_frame``:

- ``"view"``, the paper's (Sec. 3.3) and the default: the viewing frame captured when the gripper
  trigger was pressed, columns ``right, up, back`` (image x, image y, out of the screen). With
  the camera looking down at a slant, "up" (``W``) also moves away from the camera;
- ``"gravity"``: ``up`` is world +z (``W`` / ``S`` straight up and down), ``right`` the view's
  (horizontal: the camera has no roll) and ``back`` the horizontal direction towards the camera.

:func:`motion_hint` tells the page where the gripper is in the image and where a short step along
each axis of the frame takes it, so the page can draw an arrow at the gripper for a held key (on
its own overlay: the video is not re-encoded for it).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import CommandError, UnknownChoiceError

__all__ = ["HINT_STEP_M", "MOTION_FRAMES", "motion_axes", "motion_hint", "project"]

MOTION_FRAMES = ("view", "gravity")
"""The frames the gripper keys may move in (see the module docstring); the first is the default."""
HINT_STEP_M = 0.04
"""Length of the step along each axis whose image :func:`motion_hint` gives, metres."""
_WORLD_UP = np.array([0.0, 0.0, 1.0])


def motion_axes(view_frame: ArrayLike, frame: str) -> NDArray[np.float64]:
    """The axes ``(3, 3)`` (columns ``right, up, back``, world) the gripper keys move along, given
    the viewing frame ``view_frame`` ``(3, 3)`` (same columns) and the ``frame`` (one of
    :data:`MOTION_FRAMES`).

    >>> s = np.sqrt(0.5)  # the camera 45 deg above the horizon on the +x side (theta 45, phi 0)
    >>> view = np.array([[0.0, -s, s], [1.0, 0.0, 0.0], [0.0, s, s]])
    >>> (motion_axes(view, "gravity").round(6) + 0.0).tolist()
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    if frame not in MOTION_FRAMES:
        raise UnknownChoiceError("motion frame", frame, MOTION_FRAMES)
    axes = np.asarray(view_frame, dtype=np.float64)
    if frame == "view":
        return axes.copy()
    right = axes[:, 0] - (axes[:, 0] @ _WORLD_UP) * _WORLD_UP
    n = float(np.linalg.norm(right))
    if n < 1e-9:
        raise CommandError(f"motion frame: the view's right axis {axes[:, 0].tolist()} is vertical")
    right /= n
    return np.stack([right, _WORLD_UP, np.cross(right, _WORLD_UP)], axis=1)


def project(
    points: ArrayLike, camera: ArrayLike, view_frame: ArrayLike, fovy_deg: float, aspect: float
) -> NDArray[np.float64]:
    """Where ``points`` ``(N, 3)`` (world, m) appear in the image of a camera at ``camera`` ``(3,)``
    with axes ``view_frame`` ``(3, 3)`` (looking along ``-back``), vertical field of view
    ``fovy_deg`` and ``aspect`` (width / height): ``(N, 2)`` fractions of the width and height
    from the top-left corner (NaN for a point behind the camera).

    >>> frame = np.eye(3)  # looking along -z from the origin
    >>> (project([[0.0, 0.0, -1.0], [0.0, 1.0, -1.0]], [0.0, 0.0, 0.0], frame, 90.0, 1.0).round(6) + 0.0).tolist()
    [[0.5, 0.5], [0.5, 0.0]]
    """
    axes = np.asarray(view_frame, dtype=np.float64)
    d = (np.atleast_2d(np.asarray(points, dtype=np.float64)) - np.asarray(camera, dtype=np.float64)) @ axes
    depth = -d[:, 2]
    half = np.tan(np.radians(fovy_deg) / 2.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        x = np.where(depth > 1e-9, d[:, 0] / depth, np.nan) / (half * aspect)
        y = np.where(depth > 1e-9, d[:, 1] / depth, np.nan) / half
    return np.stack([0.5 + 0.5 * x, 0.5 - 0.5 * y], axis=1)


def motion_hint(
    gripper: ArrayLike, axes: ArrayLike, camera: ArrayLike, view_frame: ArrayLike, fovy_deg: float, aspect: float
) -> tuple[list[float], list[list[float]]]:
    """The gripper ``(3,)`` in the image and the image offsets of a :data:`HINT_STEP_M` step along
    each of ``axes`` ``(3, 3)`` (:func:`motion_axes`): ``([x, y], [[dx, dy], ...])``, fractions
    of the width and height (see :func:`project`), rounded to 4 digits; ``([], [])`` when the
    gripper or a step's end is behind the camera."""
    g = np.asarray(gripper, dtype=np.float64)
    ends = g + HINT_STEP_M * np.asarray(axes, dtype=np.float64).T
    image = project(np.vstack([g, ends]), camera, view_frame, fovy_deg, aspect)
    if not np.all(np.isfinite(image)):
        return [], []
    at, steps = image[0], image[1:] - image[0]
    return [round(float(v), 4) for v in at], [[round(float(v), 4) for v in s] for s in steps]
