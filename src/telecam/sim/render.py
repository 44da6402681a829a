"""Offscreen frames of a model: one GL context and one scene, any size up to the offscreen buffer.

Frames smaller than the buffer are drawn into a viewport of the same buffer, so one context
serves every size. The backend is MuJoCo's (``MUJOCO_GL``: ``egl`` by default in telecam).
"""

from __future__ import annotations

import contextlib
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError

__all__ = ["FrameRenderer"]

MAX_GEOMS = 500
"""Capacity of the visual scene, geoms (the workplace has about 30)."""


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
        if not (1 <= width <= self.max_width and 1 <= height <= self.max_height):
            limit = f"{self.max_width}x{self.max_height}"
            raise ConfigError(f"render size {width}x{height} must be within 1x1..{limit} pixels (the offscreen buffer)")
        self._gl.make_current()
        mujoco.mjv_updateScene(
            self.model, data, self._option, self._perturb, camera, mujoco.mjtCatBit.mjCAT_ALL, self._scene
        )
        rect = mujoco.MjrRect(0, 0, width, height)
        mujoco.mjr_render(rect, self._scene, self._context)
        buffer = np.empty((height, width, 3), dtype=np.uint8)
        mujoco.mjr_readPixels(buffer, None, rect, self._context)
        return np.flipud(buffer).copy()  # OpenGL's rows run bottom-up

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
