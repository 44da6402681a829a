"""The dynamic camera: a view about a centre, clamped into the feasible region, and its frame.

The camera sits at ``centre + view.r * view.direction`` and looks at ``centre`` with no roll
(its image's x axis stays horizontal). Its *viewing frame* (the frame of gripper commands,
paper Sec. 3.3) has the columns ``right`` (image x), ``up`` (image y) and ``back`` (out of the
screen, from the centre towards the camera): MuJoCo's and OpenGL's camera axes.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.geometry.region import FeasibleRegion
from telecam.geometry.spherical import Viewpoint, deg

__all__ = ["clamp_view", "point_camera", "view_axes"]


def clamp_view(view: Viewpoint, region: FeasibleRegion) -> Viewpoint:
    """The nearest view inside ``region``: angles clamped per coordinate, radius into its band.

    >>> from telecam.geometry.region import DEFAULT_REGION
    >>> [round(x, 3) for x in clamp_view(Viewpoint.from_degrees(10.0, 120.0, 0.9), DEFAULT_REGION).degrees]
    [30.0, 90.0]
    """
    theta, phi = region.clamp(view.theta, view.phi)
    return Viewpoint(float(theta), float(phi), float(region.clamp_radius(view.r)))


def view_axes(view: Viewpoint) -> NDArray[np.float64]:
    """The viewing frame, shape ``(3, 3)``, columns ``right, up, back`` in world coordinates.

    ``v_world = view_axes(view) @ v_view``.

    >>> (view_axes(Viewpoint.from_degrees(90.0, 0.0)).round(6) + 0.0).tolist()
    [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    back = view.direction
    right = np.array([-np.sin(view.phi), np.cos(view.phi), 0.0])
    up = np.cross(back, right)
    return np.stack([right, up, back], axis=1)


def point_camera(camera: mujoco.MjvCamera, view: Viewpoint, centre: ArrayLike) -> None:
    """Set MuJoCo's free ``camera`` to look at ``centre`` (shape ``(3,)``, metres) from ``view``."""
    theta, phi = (float(a) for a in deg([view.theta, view.phi]))
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.lookat[:] = np.asarray(centre, dtype=np.float64)
    camera.distance = view.r
    camera.azimuth = phi + 180.0
    camera.elevation = theta - 90.0
