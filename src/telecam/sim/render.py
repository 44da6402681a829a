"""Offscreen frames of a model: one GL context and one scene, any size up to the offscreen buffer.

Frames smaller than the buffer are drawn into a viewport of the same buffer, so one context
serves every size. The backend is MuJoCo's (``MUJOCO_GL``: ``egl`` by default in telecam).
"""

from __future__ import annotations

import contextlib
from collections.abc import Collection
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError

__all__ = ["FrameRenderer"]

MAX_GEOMS = 500
"""Capacity of the visual scene, geoms (the workplace has about 30)."""
_FAR = (0.0, 0.0, 1.0e6)
"""Where :meth:`FrameRenderer.segment` moves the geoms it is not to draw, metres (out of sight)."""


class FrameRenderer:
    """Renders ``model``'s scene from a camera into ``(height, width, 3)`` uint8 frames."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.max_width = int(model.vis.global_.offwidth)
        self.max_height = int(model.vis.global_.offheight)
        context_cls: Any = getattr(mujoco, "GLContext", None)
        if context_cls is None:
            raise ConfigError("rendering is disabled (MUJOCO_GL); set MUJOCO_GL=egl to render frames")
        self._gl = context_cls(self.max_width, self.max_height)
        self._gl.make_current()
        self._context: mujoco.MjrContext | None = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_50)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._context)
        self._scene = mujoco.MjvScene(model, maxgeom=MAX_GEOMS)
        self._option = mujoco.MjvOption()
        self._perturb = mujoco.MjvPerturb()

    def render(self, data: mujoco.MjData, camera: mujoco.MjvCamera, width: int, height: int) -> NDArray[np.uint8]:
        """A new frame ``(height, width, 3)``, uint8 RGB, top row first."""
        if self._context is None:
            raise ConfigError("render: the renderer is closed")
        self._check_size(width, height)
        self._gl.make_current()
        mujoco.mjv_updateScene(
            self.model, data, self._option, self._perturb, camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        rect = mujoco.MjrRect(0, 0, width, height)
        mujoco.mjr_render(rect, self._scene, self._context)
        buffer = np.empty((height, width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(buffer, None, rect, self._context)
        return np.flipud(buffer).copy()  # OpenGL's rows run bottom-up

    def segment(
        self,
        data: mujoco.MjData,
        camera: mujoco.MjvCamera,
        width: int,
        height: int,
        only: Collection[int] | None = None,
    ) -> NDArray[np.int32]:
        """The geom seen at each pixel, ``(height, width)`` int32 geom ids, top row first; ``-1`` where
        no geom is (the background, or a decoration that is not a geom). ``only``: draw just these
        geoms (the others are moved out of sight), e.g. to find a target's unoccluded silhouette."""
        if self._context is None:
            raise ConfigError("segment: the renderer is closed")
        self._check_size(width, height)
        self._gl.make_current()
        scene = self._scene
        mujoco.mjv_updateScene(self.model, data, self._option, self._perturb, camera, mujoco.mjtCatBit.mjCAT_ALL, scene)
        geom_type = int(mujoco.mjtObj.mjOBJ_GEOM)
        lut = np.full(scene.ngeom + 1, -1, dtype=np.int32)
        keep = None if only is None else {int(g) for g in only}
        for i in range(scene.ngeom):
            g = scene.geoms[i]
            is_geom = int(g.objtype) == geom_type
            if keep is not None and not (is_geom and int(g.objid) in keep):
                g.pos[:] = _FAR
            elif is_geom and g.segid >= 0:
                lut[g.segid + 1] = g.objid
        flags = scene.flags.copy()
        scene.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = True
        scene.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
        try:
            rect = mujoco.MjrRect(0, 0, width, height)
            mujoco.mjr_render(rect, scene, self._context)
            buffer = np.empty((height, width, 3), dtype=np.uint8)
            mujoco.mjr_readPixels(buffer, None, rect, self._context)
        finally:
            scene.flags[:] = flags
        rgb = buffer.astype(np.int64)
        ids = rgb[..., 0] + rgb[..., 1] * 256 + rgb[..., 2] * 65536
        return np.flipud(lut[np.clip(ids, 0, scene.ngeom)]).copy()

    def _check_size(self, width: int, height: int) -> None:
        if not (1 <= width <= self.max_width and 1 <= height <= self.max_height):
            limit = f"{self.max_width}x{self.max_height}"
            raise ConfigError(f"render size {width}x{height} must be within 1x1..{limit} pixels (the offscreen buffer)")

    def close(self) -> None:
        """Free the GL resources (idempotent)."""
        if self._context is not None:
            with self._gl.as_current():
                self._context.free()
            self._context = None
            self._gl.free()

    def __del__(self) -> None:
        with contextlib.suppress(Exception):  # at interpreter shutdown the GL library may be gone already
            self.close()
