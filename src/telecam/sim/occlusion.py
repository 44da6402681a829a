"""How much of a target the camera sees: the visible share of its pixels (occlusion).

MuJoCo's segmentation rendering (:meth:`telecam.sim.render.FrameRenderer.segment`) gives the geom
at every pixel. A target's *visible fraction* is the number of pixels where its geoms are seen in
the whole scene over the number it covers when drawn alone (its unoccluded silhouette in the same
view): 1 when nothing hides it, 0 when the arms, the gripper or the other cubes hide it all or when
it is out of the frame. Small frames suffice (the default 320 x 180 keeps a 5 cm cube at 0.6 m
about 1500 pixels).
"""

from __future__ import annotations

from collections.abc import Collection

import mujoco
import numpy as np

from telecam.errors import ConfigError
from telecam.sim.render import FrameRenderer

__all__ = ["OCCLUSION_SIZE", "body_geoms", "target_geoms", "visible_fraction"]

OCCLUSION_SIZE = (320, 180)
"""Frame size (width, height) of the occlusion measure, pixels."""


def body_geoms(model: mujoco.MjModel, body: int) -> list[int]:
    """The ids of the geoms of ``body``."""
    return [int(g) for g in np.flatnonzero(model.geom_bodyid == body)]


def target_geoms(model: mujoco.MjModel, red: int, place: int | None) -> tuple[list[int], list[int]]:
    """The target's geoms and those that do not count as hiding it, by body id: the red cube
    ``red`` while picking (``place`` is ``None``); the place target's body ``place`` while placing,
    the carried red cube left out (it covers the target at every release)."""
    if place is None:
        return body_geoms(model, red), []
    return body_geoms(model, place), body_geoms(model, red)


def visible_fraction(
    renderer: FrameRenderer,
    data: mujoco.MjData,
    camera: mujoco.MjvCamera,
    geoms: Collection[int],
    size: tuple[int, int] = OCCLUSION_SIZE,
    hidden: Collection[int] = (),
) -> float:
    """The fraction in ``[0, 1]`` of the pixels of ``geoms`` (ids) that ``camera`` sees (see the module
    docstring); 0 when they are out of the frame. Frames of ``size`` (width, height), at most the
    renderer's offscreen buffer. ``hidden``: geoms left out of the scene (they hide nothing; e.g. the
    arm that carries a camera placed where that arm is not yet)."""
    ids = np.array(sorted({int(g) for g in geoms}), dtype=np.int32)
    if ids.size == 0:
        raise ConfigError("visible_fraction: name at least one geom of the target")
    if ids.min() < 0 or ids.max() >= renderer.model.ngeom:
        raise ConfigError(f"visible_fraction: geom ids must be in 0..{renderer.model.ngeom - 1}, got {ids.tolist()}")
    width, height = min(size[0], renderer.max_width), min(size[1], renderer.max_height)
    alone = int(np.isin(renderer.segment(data, camera, width, height, only=ids), ids).sum())
    if alone == 0:
        return 0.0
    drawn = None if not hidden else np.setdiff1d(np.arange(renderer.model.ngeom), np.asarray(list(hidden)))
    seen = int(np.isin(renderer.segment(data, camera, width, height, only=drawn), ids).sum())
    return min(1.0, seen / alone)
