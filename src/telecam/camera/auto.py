"""The modes that ask the viewpoint model: auto (Auto-Cam) and assist (Assist-Cam).

The model is reached only through :class:`telecam.model.api.Predictor`. ``auto`` flies to the
predicted view on request, only while the gripper is stationary, and ignores the trackpad
(Study 1 let no one override it). ``assist`` is ``auto`` on request, but any trackpad input
interrupts a flight at once and hands the camera to the operator (Study 2).

Beyond the paper (settings, off by default): ``alternatives > 0`` keeps the model's top views
that are mutually ``min_separation_deg`` apart, and :meth:`AutoCamera.next_alternative` flies
to the next one; ``shared_autonomy`` (assist) reads the first push of a trackpad input during
a flight as a hint and flies to the best candidate in that direction (stopping as the paper
does when there is none, or when the input is held for ``takeover_s``).
"""

from __future__ import annotations

from telecam.camera.alternatives import distinct_views, penalize_occlusion, reachable_view, view_in_direction
from telecam.camera.context import CameraContext, CameraTick
from telecam.camera.modes import FlightController, manual_step
from telecam.camera.planner import PathPlanner
from telecam.camera.settings import OCCLUSION_VIEWS, ModeConfig
from telecam.errors import CommandError, ConfigError
from telecam.geometry.spherical import Viewpoint, rad
from telecam.model.api import Predictor, ScoredView

__all__ = ["AssistCamera", "AutoCamera"]

HOLD_EPS_S = 1e-9
"""Slack when comparing an accumulated hold time with ``takeover_s`` (sums of tick lengths)."""


class AutoCamera(FlightController):
    """Auto-Cam: on request, while the gripper is stationary, fly to the model's best view."""

    name = "auto"

    def __init__(
        self, predictor: Predictor, planner: PathPlanner | None = None, config: ModeConfig | None = None
    ) -> None:
        super().__init__(planner, config)
        if not isinstance(predictor, Predictor):
            kind = type(predictor).__name__
            raise ConfigError(f"{self.name} camera: predictor must offer predict(state, top_k), got {kind}")
        self.predictor = predictor
        self._candidates: list[ScoredView] = []
        self._ranked: list[ScoredView] = []
        self._index = 0
        self._pending: str | None = None

    @property
    def alternatives(self) -> list[ScoredView]:
        """The ranked, mutually distinct views of the last request, best first."""
        return list(self._ranked)

    @property
    def alternative_index(self) -> int:
        """Which of :attr:`alternatives` the camera flies (or flew) to."""
        return self._index

    @property
    def offers_alternatives(self) -> bool:
        return self.config.alternatives > 0

    def reset(self) -> None:
        super().reset()
        self._candidates, self._ranked, self._index, self._pending = [], [], 0, None

    def next_alternative(self) -> Viewpoint | None:
        """Fly to the next of the alternatives (cycling), from where the camera is after the last
        tick; returns its goal, or ``None`` when there is no other alternative."""
        if len(self._ranked) < 2 or self._last_end is None or self._last_view is None:
            return None
        self._index = (self._index + 1) % len(self._ranked)
        self._pending = "alternative"
        reach, target = self._last_reach
        return self.fly_to(self._last_view, self._ranked[self._index].view, self._last_end, reach, target)

    def _request(self, ctx: CameraContext) -> bool:
        """Ask the model and fly to its best view; ``False`` when a robot's camera can reach none.

        With a reach and one view wanted, the model returns a reachable one. With many (alternatives,
        shared autonomy: 64 candidates) it returns them untested, and each is tested only when it is
        chosen (:func:`~telecam.camera.alternatives.distinct_views`' ``admit``): a few tests, not 64."""
        if ctx.state is None:
            raise CommandError(f"{self.name} camera: a view request needs ctx.state (the ManipulationState)")
        self._candidates, self._ranked, self._index = [], [], 0
        k, reach = self.config.top_k, ctx.reach
        if reach is None or k > 1:
            views = list(self.predictor.predict(ctx.state, top_k=k))
        else:  # the keyword only with a reach: a predictor of the paper's interface works without one
            views = list(self.predictor.predict(ctx.state, top_k=k, reach=reach))
        if not views and reach is None:
            raise ConfigError(f"{self.name} camera: the predictor returned no view")
        if views and self.config.occlusion_penalty > 0 and ctx.visibility is not None:
            views = penalize_occlusion(views, ctx.visibility, self.config.occlusion_penalty, OCCLUSION_VIEWS)
        admit = None if reach is None or k == 1 else reachable_view(reach, ctx.target)
        limit = self.config.alternatives if self.config.alternatives > 0 else 1
        separation = float(rad(self.config.min_separation_deg)) if self.config.alternatives > 0 else 0.0
        ranked = distinct_views(views, separation, limit, admit=admit)
        if not ranked:
            return False
        self._candidates, self._ranked = views, ranked
        self.fly_to(ctx.view, self._ranked[0].view, ctx.time, ctx.reach, ctx.target)
        return True

    def _requested(self, ctx: CameraContext) -> str | None:
        """Handle a request in this tick; the event it gives."""
        event, self._pending = self._pending, None
        if not ctx.request:
            return event
        if not ctx.gripper_stationary:
            return "ignored"
        return "planned" if self._request(ctx) else "unreachable"

    def _step(self, ctx: CameraContext, dt: float) -> CameraTick:
        return self._flight_tick(ctx, dt, self._requested(ctx))


class AssistCamera(AutoCamera):
    """Assist-Cam: ``auto`` on request; trackpad input interrupts a flight and gives the operator
    the camera (with ``shared_autonomy``, a nudge first picks a candidate in its direction)."""

    name = "assist"

    def __init__(
        self, predictor: Predictor, planner: PathPlanner | None = None, config: ModeConfig | None = None
    ) -> None:
        super().__init__(predictor, planner, config)
        self._held_s = 0.0
        self._holding = False

    def reset(self) -> None:
        super().reset()
        self._held_s, self._holding = 0.0, False

    def _step(self, ctx: CameraContext, dt: float) -> CameraTick:
        if not ctx.has_manual_input:
            self._held_s, self._holding = 0.0, False
            return super()._step(ctx, dt)
        onset, self._holding = not self._holding, True
        held, self._held_s = self._held_s, self._held_s + dt
        event, self._pending = self._pending, None
        if self.flying(ctx.time):
            c = self.config
            if c.shared_autonomy and held < c.takeover_s - HOLD_EPS_S:
                if not onset:  # the nudge already chose; keep flying until the input becomes a takeover
                    return self._flight_tick(ctx, dt, event)
                if self._retarget(ctx):
                    return self._flight_tick(ctx, dt, "retargeted")
            self.stop()
            event = "interrupted"
        view = manual_step(ctx.view, ctx.trackpad, self.config.manual_speed, dt, self.region)
        return self._tick(ctx, view, "manual", event=event)

    def _retarget(self, ctx: CameraContext) -> bool:
        """Fly to the best candidate in the nudge's direction; whether there was one."""
        if self._path is None:
            return False
        here = self._path.sample(ctx.time - self._t0)
        cone, step = float(rad(self.config.nudge_cone_deg)), float(rad(self.config.nudge_min_deg))
        pick = view_in_direction(here, self._candidates, ctx.trackpad, cone=cone, min_step=step)
        if pick is None:
            return False
        self.fly_to(here, pick.view, ctx.time, ctx.reach, ctx.target)
        self._index = next((i for i, r in enumerate(self._ranked) if r is pick), self._index)
        return True
