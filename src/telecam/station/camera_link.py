"""One camera mode driving the simulated camera: the bridge from :mod:`telecam.camera` to the workplace.

Each tick, :meth:`CameraLink.tick` builds the :class:`~telecam.camera.CameraContext` from the
workplace (the view about the current target, the target and gripper positions, whether the
gripper is stationary, the trackpad, a view request with the manipulation state of that
moment), asks the controller for the camera at the end of the tick and places the workplace's
camera there (``dynamic`` looks at the gripper instead of the target). What happened goes to
the page: a ``prediction`` message for every flight the mode planned (with the model version
that served it), ``camera`` messages for the other events.

The mode's settings come as one :class:`~telecam.camera.ModeConfig` (the settings of every mode);
the link hands the mode the fields it takes (:data:`~telecam.camera.settings.MODE_SETTINGS`), so
the station's session (alternatives) and a study's (the black screen) configure the same way.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.camera import (
    MODE_SETTINGS,
    AutoCamera,
    CameraContext,
    CameraController,
    CameraTick,
    FlightController,
    ModeConfig,
    make_controller,
)
from telecam.geometry.spherical import Viewpoint
from telecam.lifecycle.serving import VersionedPredictor
from telecam.sim import Workplace

__all__ = ["CameraLink", "alternatives_settings"]

Post = Callable[[dict[str, Any], str | None], None]


def alternatives_settings(alternatives: int) -> ModeConfig:
    """The settings that offer ``alternatives`` distinct views per request (auto, assist; 0: off),
    the model asked for at least the default number of candidates.

    >>> alternatives_settings(3).alternatives, alternatives_settings(100).candidates
    (3, 100)
    """
    return ModeConfig(alternatives=alternatives, candidates=max(ModeConfig.candidates, alternatives))


class CameraLink:
    """Camera ``mode`` (one of :data:`telecam.camera.MODES`) for one session.

    ``settings``: the camera modes' settings (``None``: the paper's defaults); the mode takes the
    fields it has. ``post``: messages to the page; ``reject``: refusals (a reason for the page and
    the log).
    """

    def __init__(
        self,
        mode: str,
        *,
        predictor: VersionedPredictor,
        rng: np.random.Generator,
        post: Post,
        reject: Callable[[str], None],
        settings: ModeConfig | None = None,
    ) -> None:
        given = settings if settings is not None else ModeConfig()
        fields = {name: getattr(given, name) for name in sorted(MODE_SETTINGS.get(mode, ()))}
        self.controller: CameraController = make_controller(mode, predictor=predictor, rng=rng, **fields)
        self.mode = mode
        self.predictor = predictor
        self._post = post
        self._reject = reject
        self.masked = False
        """Whether the last tick's frame is to be shown black (Study 1's masking)."""
        self.prediction: dict[str, Any] | None = None
        """The last ``prediction`` message of the current attempt (``None`` after :meth:`forget`)."""

    @property
    def takes_requests(self) -> bool:
        return self.mode not in ("manual", "dynamic")

    @property
    def offers_alternatives(self) -> bool:
        return isinstance(self.controller, AutoCamera) and self.controller.config.alternatives > 0

    def flying(self, time: float) -> bool:
        c = self.controller
        return isinstance(c, FlightController) and c.flying(time)

    def reset(self) -> None:
        """A new trial: forget the log and any flight."""
        self.controller.reset()
        self.masked = False
        self.prediction = None

    def stop(self) -> None:
        """End any flight where the camera is now (the gripper takes over, or a final action)."""
        if isinstance(self.controller, FlightController):
            self.controller.stop()
        self.masked = False

    def forget(self) -> None:
        """The attempt ended: its prediction is no longer the current one."""
        self.prediction = None

    def view(self, wp: Workplace) -> Viewpoint:
        """The camera's view about the current target (``dynamic`` looks elsewhere)."""
        if self.mode != "dynamic":
            return wp.camera_view
        offset = wp.camera_position - wp.target().position
        return Viewpoint.from_offset(offset) if float(np.linalg.norm(offset)) > 1e-9 else wp.camera_view

    def tick(
        self,
        wp: Workplace,
        t0: float,
        dt: float,
        *,
        manual: NDArray[np.float64] | None = None,
        request: bool = False,
        stationary: bool = True,
        follow: bool = False,
        next_view: bool = False,
    ) -> None:
        """One controller tick from simulated time ``t0`` for ``dt`` seconds.

        ``manual``: the trackpad ``(right, up)`` or ``None``. ``request``: a view request now.
        ``follow``: the gripper already moved through this tick (``dynamic`` catches up at once,
        the simulation is not advanced again). ``next_view``: after the tick, fly to the next
        alternative view.
        """
        state = wp.request_view() if request else None
        ctx = CameraContext(t0, self.view(wp), wp.target().position, wp.gripper().position, stationary and not follow,
                            manual, request, state)  # fmt: skip
        tick = self.controller.update(ctx, dt)
        self._apply(wp, tick, 0.0 if follow else dt)
        self._report(tick)
        if next_view and isinstance(self.controller, AutoCamera):
            if self.controller.next_alternative() is None:
                self._reject("next view: no other alternative for this request")
            else:
                self._prediction(self.controller, "alternative")

    def _apply(self, wp: Workplace, tick: CameraTick, dt: float) -> None:
        self.masked = tick.masked
        if tick.source is None:
            if dt > 0:
                wp.wait(dt)
            return
        if self.mode == "dynamic":
            view = Viewpoint.from_offset(tick.position - tick.look_at)
            wp.set_camera(view, look_at=tick.look_at, dt=dt, source=tick.source)
        else:
            wp.set_camera(tick.view, dt=dt, source=tick.source)

    def _report(self, tick: CameraTick) -> None:
        if tick.event is None:
            return
        if tick.event == "planned" and isinstance(self.controller, FlightController):
            self._prediction(self.controller, "request")
        elif tick.event == "ignored":
            self._reject("view request ignored: the gripper is moving")
        else:
            self._post({"type": "camera", "event": tick.event}, None)

    def _prediction(self, controller: FlightController, why: str) -> None:
        path = controller.path
        if path is None:
            return
        theta, phi = path.goal.degrees
        msg: dict[str, Any] = {"type": "prediction", "why": why, "mode": self.mode, "theta": round(theta, 2),
                               "phi": round(phi, 2), "version": None, "score": None}  # fmt: skip
        if isinstance(controller, AutoCamera):
            ranked, index = controller.alternatives, controller.alternative_index
            msg.update(version=self.predictor.last_version, alternatives=len(ranked), index=index)
            if ranked:
                msg["score"] = round(ranked[index].score, 4)
        self.prediction = msg
        self._post(msg, None)
