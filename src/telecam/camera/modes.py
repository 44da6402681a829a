"""The camera controllers' interface and the modes that need no model: manual, dynamic, random.

Every controller is a tick-driven object, independent of the simulator:
``tick = controller.update(ctx, dt)`` takes the :class:`~telecam.camera.context.CameraContext`
at the start of a tick and returns the camera for its end (``ctx.time + dt``), and records the
tick in ``controller.log`` (who moved the camera, for r_Auto and MPaI).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.camera.context import CameraContext, CameraTick, Source
from telecam.camera.log import CameraLog
from telecam.camera.path import CameraPath
from telecam.camera.planner import PathPlanner
from telecam.camera.settings import ModeConfig
from telecam.errors import CommandError
from telecam.geometry.reach import ViewReach, reachable_prefix
from telecam.geometry.region import FeasibleRegion
from telecam.geometry.spherical import Viewpoint, rad

__all__ = ["CameraController", "DynamicCamera", "FlightController", "ManualCamera", "RandomCamera", "manual_step"]

REACH_STEP_DEG = 4.0
"""Degrees of arc between the views of a flight tested against a robot's reach (about 1 ms each on
the two-arm workplace, so a 60 deg flight costs 15 ms when it is planned)."""
MAX_SHORTENINGS = 3
"""How often a flight under way is planned again to end at its last reachable view (a re-plan
from motion bends its route, so the shortened one is tested again); after that it stops where it is."""
MIN_SIN_THETA = 1e-3
"""Floor of ``sin(theta)`` when turning a trackpad push into an azimuth rate near the pole."""
ARRIVAL_EPS_S = 1e-9


def manual_step(view: Viewpoint, trackpad: ArrayLike, speed: float, dt: float, region: FeasibleRegion) -> Viewpoint:
    """The view after pushing the trackpad ``(right, up)`` for ``dt`` seconds at ``speed`` rad/s.

    The camera moves in the spherical coordinates, as the paper's trackpad does: up is -theta,
    right is +phi at ``speed / sin(theta)``, so the view turns at ``speed * |trackpad|`` in any
    direction; the result is clamped into ``region`` (sliding along its edges), radius unchanged.

    >>> v = manual_step(Viewpoint.from_degrees(50, 0), [1.0, 0.0], np.radians(45), 1.0, FeasibleRegion())
    >>> [round(x, 3) for x in v.degrees]
    [50.0, 58.743]
    """
    x, y = np.asarray(trackpad, dtype=np.float64)
    theta = view.theta - speed * y * dt
    phi = view.phi + speed * x * dt / max(np.sin(view.theta), MIN_SIN_THETA)
    t, p = region.clamp(theta, phi)
    return Viewpoint(float(t), float(p), float(region.clamp_radius(view.r)))


class CameraController(ABC):
    """One camera mode. ``update(ctx, dt)`` per tick; ``reset()`` before a new trial. What the mode
    does is said by :attr:`takes_requests`, :attr:`follows_gripper`, :attr:`offers_alternatives`
    and :meth:`flying` (callers test these, never the mode's name).

    >>> [(m.name, m.takes_requests, m.follows_gripper) for m in (ManualCamera, DynamicCamera, RandomCamera)]
    [('manual', False, False), ('dynamic', False, True), ('random', True, False)]
    """

    name: ClassVar[str]
    takes_requests: ClassVar[bool] = False
    """Whether the operator may ask this mode for a view (a request plans a flight)."""
    follows_gripper: ClassVar[bool] = False
    """Whether the camera looks at the gripper and moves with it at once (not at the target)."""

    def __init__(self, planner: PathPlanner | None = None, config: ModeConfig | None = None) -> None:
        self.planner = planner if planner is not None else PathPlanner()
        self.config = config if config is not None else ModeConfig()
        self.log = CameraLog(self.name)
        self._last_end: float | None = None
        self._last_view: Viewpoint | None = None
        self._last_reach: tuple[ViewReach | None, NDArray[np.float64] | None] = (None, None)
        """The last tick's reach and target (for a flight begun between ticks: the next alternative)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.planner.config!r}, {self.config!r})"

    @property
    def region(self) -> FeasibleRegion:
        return self.planner.region

    @property
    def offers_alternatives(self) -> bool:
        """Whether a request offers alternative views to step through."""
        return False

    def flying(self, t: float) -> bool:
        """Whether a flight is under way at time ``t`` (seconds)."""
        return False

    def update(self, ctx: CameraContext, dt: float) -> CameraTick:
        """The camera at ``ctx.time + dt`` given the tick's inputs; the tick is logged."""
        if not isinstance(ctx, CameraContext):
            raise CommandError(f"{self.name} camera: expected a CameraContext, got {type(ctx).__name__}")
        if isinstance(dt, bool) or not isinstance(dt, int | float) or not np.isfinite(dt) or dt <= 0:
            raise CommandError(f"{self.name} camera: dt must be finite seconds > 0, got {dt!r}")
        tick = self._step(ctx, float(dt))
        self.log.append(ctx, dt, tick)
        self._last_end, self._last_view, self._last_reach = ctx.time + dt, tick.view, (ctx.reach, ctx.target)
        return tick

    def reset(self) -> None:
        """Forget the trial: the log, any move under way."""
        self.log.clear()
        self._last_end = self._last_view = None
        self._last_reach = (None, None)

    @abstractmethod
    def _step(self, ctx: CameraContext, dt: float) -> CameraTick: ...

    @staticmethod
    def _tick(
        ctx: CameraContext, view: Viewpoint, source: Source | None, *, masked: bool = False, event: str | None = None
    ) -> CameraTick:
        """A tick looking at the target from ``view``."""
        return CameraTick.trusted(view, view.position(ctx.target), ctx.target, source, masked, event)


class ManualCamera(CameraController):
    """Manu-Cam: the trackpad moves the camera along the sphere, looking at the target."""

    name = "manual"

    def _step(self, ctx: CameraContext, dt: float) -> CameraTick:
        if not ctx.has_manual_input:
            return self._tick(ctx, ctx.view, None)
        return self._tick(ctx, manual_step(ctx.view, ctx.trackpad, self.config.manual_speed, dt, self.region), "manual")


class DynamicCamera(CameraController):
    """Dyna-Cam (Rakita et al.): looks at the gripper from a fixed angle, moving with it; no request.

    The angle about the gripper is ``config.dynamic_view``, or drawn uniformly from the region
    (theta and phi, at the planner's radius) at the first tick after each reset. Each tick's
    ``view`` is that angle about its ``look_at``, the gripper; about the target the camera need
    not lie in the region.
    """

    name = "dynamic"
    follows_gripper = True

    def __init__(
        self, rng: np.random.Generator, planner: PathPlanner | None = None, config: ModeConfig | None = None
    ) -> None:
        super().__init__(planner, config)
        self.rng = rng
        self._angle: Viewpoint | None = None
        self._position: np.ndarray | None = None

    @property
    def offset_view(self) -> Viewpoint | None:
        """The fixed viewpoint about the gripper (``None`` until the first tick)."""
        return self._angle

    def reset(self) -> None:
        super().reset()
        self._angle = self._position = None

    def _step(self, ctx: CameraContext, dt: float) -> CameraTick:
        if self._angle is None:
            view = self.config.dynamic_view
            if view is None:
                theta, phi = self.region.sample(self.rng)
                view = Viewpoint(float(theta), float(phi), self.planner.config.radius)
            self._angle = view
        position = self._angle.position(ctx.gripper)
        moved = self._position is None or bool(np.any(np.abs(position - self._position) > 1e-12))
        self._position = position
        return CameraTick.trusted(self._angle, position, ctx.gripper, "auto" if moved else None)


class FlightController(CameraController):
    """A mode whose camera flies planned paths to chosen views (random, auto, assist)."""

    takes_requests = True

    def __init__(self, planner: PathPlanner | None = None, config: ModeConfig | None = None) -> None:
        super().__init__(planner, config)
        self._path: CameraPath | None = None
        self._t0 = 0.0
        self.shortened = False
        """Whether the last flight planned was cut short at the last view the camera can reach."""

    @property
    def path(self) -> CameraPath | None:
        """The flight under way or last flown (its ``t = 0`` is :attr:`path_start`)."""
        return self._path

    @property
    def path_start(self) -> float:
        return self._t0

    def reset(self) -> None:
        super().reset()
        self._path = None

    def flying(self, t: float) -> bool:
        """Whether a flight is under way at time ``t``."""
        return self._path is not None and t - self._t0 < self._path.duration - ARRIVAL_EPS_S

    def fly_to(
        self, current: Viewpoint, goal: Viewpoint, now: float, reach: ViewReach | None = None,
        target: NDArray[np.float64] | None = None,
    ) -> Viewpoint:  # fmt: skip
        """Start a flight to ``goal`` at ``now``, from the flight under way (keeping its velocity)
        or from rest at ``current``; returns the goal as it will be reached.

        With ``reach`` (a robot's camera, looking at ``target`` ``(3,)``): the flight is tested every
        :data:`REACH_STEP_DEG` of its arc and, where the camera cannot take a view, planned again to
        end at the last one it can (:attr:`shortened` says so; it stays where it is when not even
        the first step is reachable)."""
        self.shortened = False
        for attempt in range(MAX_SHORTENINGS + 1):
            if self._path is not None and self.flying(now):
                path = self.planner.replan(self._path, now - self._t0, goal)
            else:
                path = self.planner.plan(current, goal)
            if reach is None or target is None:
                break
            views = path.waypoints(float(rad(REACH_STEP_DEG)))
            k = reachable_prefix(reach, views, target)
            if k == len(views):
                break
            self.shortened = True
            if k == 0 or attempt == MAX_SHORTENINGS:  # nothing reachable, or no clean flight found: stay
                path = CameraPath.hold(path.state(0.0)[0], self.region)
                break
            goal = views[k - 1]
        self._path, self._t0 = path, now
        return self._path.goal

    def stop(self) -> None:
        """End the flight where it is (the next view comes from elsewhere)."""
        self._path = None

    def _flight_tick(self, ctx: CameraContext, dt: float, event: str | None) -> CameraTick:
        end = ctx.time + dt
        if self._path is None or not self.flying(ctx.time):
            return self._tick(ctx, ctx.view, None, event=event)
        view = self._path.sample(end - self._t0)
        arrived = not self.flying(end)
        masked = self.config.mask_during_move and not arrived
        return self._tick(ctx, view, "auto", masked=masked, event=event or ("arrived" if arrived else None))


class RandomCamera(FlightController):
    """Rand-Cam: on request (gripper stationary), a view drawn uniformly in theta and phi from
    the region, flown to like ``auto`` (the paper's control group)."""

    name = "random"

    def __init__(
        self, rng: np.random.Generator, planner: PathPlanner | None = None, config: ModeConfig | None = None
    ) -> None:
        super().__init__(planner, config)
        self.rng = rng

    def _step(self, ctx: CameraContext, dt: float) -> CameraTick:
        event = None
        if ctx.request:
            if ctx.gripper_stationary:
                theta, phi = self.region.sample(self.rng)
                goal = Viewpoint(float(theta), float(phi), self.planner.config.radius)
                self.fly_to(ctx.view, goal, ctx.time, ctx.reach, ctx.target)
                event = "planned"
            else:
                event = "ignored"
        return self._flight_tick(ctx, dt, event)
