"""The one bridge between a camera controller and a simulated workplace, and the one place where
a step moves the workplace's clock.

:meth:`CameraDriver.step` runs one step of ``dt`` seconds: either the gripper's (a
:class:`~telecam.sim.GripperCommand`, or the gripper held still), after which the controller
ticks with the gripper where it now is and the camera goes where the tick says at once, with no
camera time of its own (``dynamic`` follows the gripper; the others' camera stays); or the
camera's, where the controller's view is flown to in those ``dt`` seconds (camera time; ``dynamic``
again follows at once, and the time passes), or nothing moves. :meth:`CameraDriver.idle` lets the
time pass with no tick. The station's session (:mod:`telecam.station.camera_link`) and the
simulated study (:mod:`telecam.study.simulated.runner`) both step their workplace through it.

The controller says what it does (:attr:`~telecam.camera.modes.CameraController.takes_requests`,
:attr:`~telecam.camera.modes.CameraController.follows_gripper`, ...); the driver tests no mode
names. It needs no simulator import: any object with the workplace's methods will do.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from telecam.camera.context import CameraContext, CameraTick
from telecam.camera.modes import CameraController
from telecam.geometry.spherical import Viewpoint

if TYPE_CHECKING:
    from telecam.sim import GripperCommand, Workplace

__all__ = ["CameraDriver"]


class CameraDriver:
    """``controller`` driving a workplace's camera (see the module docstring).

    :attr:`masked`: whether the last step's frame is to be shown black; :attr:`look_at`: the
    point ``(3,)`` the camera looked at after the last step of a controller that follows the
    gripper (``None`` before it and for the others, which look at the target).
    """

    def __init__(self, controller: CameraController) -> None:
        self.controller = controller
        self.masked = False
        self.look_at: NDArray[np.float64] | None = None

    def reset(self) -> None:
        """A new trial: the controller forgets its log and any flight."""
        self.controller.reset()
        self.masked = False
        self.look_at = None

    def view(self, wp: Workplace) -> Viewpoint:
        """The camera's view about the current target (a controller that follows the gripper looks elsewhere)."""
        if not self.controller.follows_gripper:
            return wp.camera_view
        offset = wp.camera_position - wp.target().position
        return Viewpoint.from_offset(offset) if float(np.linalg.norm(offset)) > 1e-9 else wp.camera_view

    def idle(self, wp: Workplace, dt: float) -> None:
        """Let ``dt`` seconds pass with no controller tick (nothing asked of the camera)."""
        wp.wait(dt)

    def step(
        self,
        wp: Workplace,
        dt: float,
        *,
        gripper: GripperCommand | None = None,
        holding: bool = False,
        manual: NDArray[np.float64] | None = None,
        request: bool = False,
        stationary: bool = True,
    ) -> CameraTick:
        """One step of ``dt`` seconds from ``wp.time``; the controller's tick (its context: the view
        and the target at the step's start).

        The gripper's step: ``gripper`` (its ``dt`` is the step's) moves it, or ``holding`` holds
        it still; the tick sees a moving gripper, where it went. Otherwise the camera's: ``manual`` is the
        trackpad ``(right, up)`` or ``None``, ``request`` a view request now (the manipulation
        state taken at once), ``stationary`` whether the gripper is at rest.
        """
        t0, view, target, c, reach = wp.time, self.view(wp), wp.target().position, self.controller, wp.reach
        if gripper is not None or holding:
            if gripper is not None:
                wp.move_gripper(gripper)
            else:
                wp.wait(dt)
            moved = wp.gripper().position  # the gripper where it went
            ctx = CameraContext.trusted(t0, view, target, moved, False, None, False, None, reach)
            tick = c.update(ctx, dt)
            if tick.source is not None:  # at once: no camera time of its own
                wp.set_camera(tick.view, look_at=tick.look_at if c.follows_gripper else None, source=tick.source)
        else:
            state = wp.request_view() if request else None
            grip = wp.gripper().position
            ctx = CameraContext.trusted(
                t0, view, target, grip, stationary, manual, request, state, reach, wp.visible_from
            )
            tick = c.update(ctx, dt)
            if tick.source is None:
                wp.wait(dt)
            elif c.follows_gripper:
                wp.set_camera(tick.view, look_at=tick.look_at, source=tick.source)
                wp.wait(dt)
            else:
                wp.set_camera(tick.view, dt=dt, source=tick.source)
        self.masked = tick.masked
        if c.follows_gripper:
            self.look_at = tick.look_at
        return tick
