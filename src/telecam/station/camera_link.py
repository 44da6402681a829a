"""A session's camera mode: its controller stepping the workplace, and what happened told to the page.

Each step, :meth:`CameraLink.step` hands the workplace and the session's inputs (the gripper's
command, the trackpad, a view request, whether the gripper is stationary) to the one
workplace-camera bridge, :class:`~telecam.camera.driver.CameraDriver`, which ticks the
controller and moves the simulation's clock. What happened goes to the page: a ``prediction``
message for every flight the mode planned (with the model version that served it), ``camera``
messages for the other events.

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
    CameraController,
    CameraTick,
    FlightController,
    ModeConfig,
    make_controller,
    relative_confidence,
)
from telecam.camera.driver import CameraDriver
from telecam.geometry.spherical import Viewpoint
from telecam.lifecycle.serving import VersionedPredictor
from telecam.sim import GripperCommand, Workplace
from telecam.station.outbound import CameraEvent, Notice, Prediction
from telecam.station.panel import PanelFeed

__all__ = ["CameraLink", "alternatives_settings"]

Post = Callable[[dict[str, Any], str | None], None]
SHORTENED = "the camera arm cannot reach further: the flight ends at the last view it can take"
"""The page's notice for a flight cut short by the camera arm's reach."""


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
        self.driver = CameraDriver(self.controller)
        self._post = post
        self._reject = reject
        self.prediction: Prediction | None = None
        """The last ``prediction`` message of the current attempt (``None`` after :meth:`forget`)."""
        self._panel = PanelFeed(post)

    @property
    def takes_requests(self) -> bool:
        return self.controller.takes_requests

    @property
    def follows_gripper(self) -> bool:
        return self.controller.follows_gripper

    @property
    def offers_alternatives(self) -> bool:
        return self.controller.offers_alternatives

    @property
    def masked(self) -> bool:
        """Whether the last step's frame is to be shown black (Study 1's masking)."""
        return self.driver.masked

    def flying(self, time: float) -> bool:
        return self.controller.flying(time)

    def reset(self) -> None:
        """A new trial: forget the log and any flight."""
        self.driver.reset()
        self.prediction = None

    def stop(self) -> None:
        """End any flight where the camera is now (the gripper takes over, or a final action)."""
        if isinstance(self.controller, FlightController):
            self.controller.stop()
        self.driver.masked = False

    def forget(self) -> None:
        """The attempt ended: its prediction is no longer the current one."""
        self.prediction = None

    def view(self, wp: Workplace) -> Viewpoint:
        """The camera's view about the current target (``dynamic`` looks elsewhere)."""
        return self.driver.view(wp)

    def idle(self, wp: Workplace, dt: float) -> None:
        """Let ``dt`` seconds pass; the camera mode is not asked."""
        self.driver.idle(wp, dt)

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
        next_view: bool = False,
    ) -> None:
        """One step of ``dt`` seconds (:meth:`telecam.camera.driver.CameraDriver.step`: the
        gripper's, ``gripper`` or ``holding``, or the camera's), what happened told to the page.
        ``next_view``: after the step, fly to the next alternative view."""
        tick = self.driver.step(wp, dt, gripper=gripper, holding=holding, manual=manual, request=request,
                                stationary=stationary)  # fmt: skip
        self._report(tick)
        if next_view and isinstance(self.controller, AutoCamera):
            if self.controller.next_alternative() is None:
                self._reject("next view: no other alternative for this request")
            else:
                self._prediction(self.controller, "alternative")
                if self.controller.shortened:
                    self._post(Notice(text=SHORTENED).dump(), None)

    def _report(self, tick: CameraTick) -> None:
        if tick.event is None:
            return
        if tick.event == "planned" and isinstance(self.controller, FlightController):
            self._prediction(self.controller, "request")
            if self.controller.shortened:
                self._post(Notice(text=SHORTENED).dump(), None)
        elif tick.event == "ignored":
            self._reject("view request ignored: the gripper is moving")
        elif tick.event == "unreachable":
            self._reject("view request: the camera arm can reach none of the model's best views")
        else:
            self._post(CameraEvent(event=tick.event).dump(), None)

    def _prediction(self, controller: FlightController, why: str) -> None:
        path = controller.path
        if path is None:
            return
        theta, phi = path.goal.degrees
        fields: dict[str, Any] = {"version": None, "score": None}
        if isinstance(controller, AutoCamera):
            ranked, index = controller.alternatives, controller.alternative_index
            fields = {"version": self.predictor.last_version, "score": None, "alternatives": len(ranked),
                      "index": index}  # fmt: skip
            if ranked:
                shares = relative_confidence([r.score for r in ranked])
                fields.update(score=ranked[index].score, rank=index + 1, confidence=round(shares[index], 4))
        msg = Prediction(why=why, mode=self.mode, theta=round(theta, 2), phi=round(phi, 2), **fields)
        self.prediction = msg
        self._post(msg.dump(), None)
        if isinstance(controller, AutoCamera):  # what the model thought of every candidate: the page's panel
            if why == "request":
                self._panel.request(self.predictor.last, path.start, [r.view for r in controller.alternatives])
            else:
                self._panel.moved(controller.alternative_index)
