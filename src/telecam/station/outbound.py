"""The station's text messages to the page, as typed models: what each one carries, written once.

Each message is a frozen pydantic model whose ``type`` names it (what the page's ``app.js``
switches on); :meth:`Outbound.dump` gives the JSON-ready dict the outbox sends, with the fields
that were given (an optional field left out is not sent). Units: seconds, metres, degrees.

- :class:`Hello` (on connect), :class:`Status` (a few times a second), :class:`TrialStart`,
  :class:`Outcome` (``trial``: after a final action), :class:`Prediction`, :class:`CameraEvent`
  (``camera``), :class:`ScoreMap` (``scores``), :class:`Recorded`, :class:`ModelSwap` (``model``),
  :class:`Rejected`, :class:`Error` and :class:`Notice`.

>>> Rejected(reason="view request ignored: the gripper is moving").dump()
{'type': 'rejected', 'reason': 'view request ignored: the gripper is moving'}
>>> Prediction(why="request", mode="random", theta=40.0, phi=10.0, version=None, score=None).dump()["version"] is None
True
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict

__all__ = [
    "CameraEvent",
    "CameraStatus",
    "Error",
    "GripperStatus",
    "Hello",
    "ModelSwap",
    "MotionStatus",
    "Notice",
    "Outbound",
    "Outcome",
    "Prediction",
    "Recorded",
    "Rejected",
    "ScoreMap",
    "Status",
    "TrialStart",
]


class Outbound(BaseModel):
    """A message to the page (see the module docstring)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    type: str

    def dump(self) -> dict[str, Any]:
        """The JSON-ready message: ``type`` first, then the fields that were given."""
        return {"type": self.type, **self.model_dump(exclude_unset=True, exclude={"type"})}


class Hello(Outbound):
    """The session the page is connected to, and the station's settings it shows (``motion_frame``:
    the frame the gripper keys move in, :mod:`telecam.station.motion`)."""

    type: Literal["hello"] = "hello"
    session: str
    resumed: bool
    tasks: list[str]
    modes: list[str]
    task: str
    mode: str
    width: int
    height: int
    fps: float
    motion_frame: str
    model_version: int
    swap_every: int
    alternatives: int
    training: bool
    new_trial: bool = True
    """Whether the page may start a new trial (``Enter``); a study's trial may not."""


class GripperStatus(BaseModel):
    """The gripper: ``position`` (m, world), ``yaw_deg``, ``opening`` (m), whether ``stationary``."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    position: list[float]
    yaw_deg: float
    opening: float
    stationary: bool


class CameraStatus(BaseModel):
    """The camera's view about the target (``theta``, ``phi`` deg, ``r`` m) and ``position`` (m)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    theta: float
    phi: float
    r: float
    position: list[float]


class MotionStatus(BaseModel):
    """Where the gripper keys move it (:func:`telecam.station.motion.motion_hint`): the ``frame``,
    the gripper ``at`` ``[x, y]`` in the image and the image offsets of a short step along each
    of the frame's ``axes`` (``right``, ``up``, ``back``: D, W, F), fractions of the width and
    height from the top-left corner (empty when the gripper is behind the camera)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    frame: str
    at: list[float]
    axes: list[list[float]]


class Status(Outbound):
    """The session now: the simulated ``time`` (s), the ``phase``, the trial, who has control."""

    type: Literal["status"] = "status"
    time: float
    phase: str
    task: str
    mode: str
    trial: int
    owner: Literal["gripper", "camera"] | None
    flying: bool
    masked: bool
    seq: int
    model_version: int
    recorded: int
    gripper: GripperStatus
    camera: CameraStatus
    motion: MotionStatus


class TrialStart(Outbound):
    type: Literal["trial_start"] = "trial_start"
    trial: int
    task: str
    mode: str


class Outcome(Outbound):
    """After a final action: the attempt's ``action``, ``success``, ``iou``; the trial's ``done``,
    ``trial_success`` and times (s); the ``record`` id (``None``: not recorded)."""

    type: Literal["trial"] = "trial"
    action: str
    success: bool
    iou: float | None
    done: bool
    trial_success: bool
    task_time: float
    camera_time: float
    manipulation_time: float
    record: str | None
    model_version: int | None


class ScoreMap(Outbound):
    """What the model thought at a view request, for the page's live panel (sent by a worker thread
    after the request's ``prediction``, and again with a new ``index`` after ``N``): ``request``
    numbers the session's requests (1, 2, ...; a page keeps the newest); every feasible
    candidate's ``score`` in ``[0, 1]`` at its point ``x``, ``y`` on the sphere about the target seen
    from above (:func:`telecam.explain.equal_area`); the ``current`` view's point; the request's
    distinct ``views`` (best first) of which the camera flies to number ``index`` (the chosen view;
    the others are the alternatives); ``rings``: ``[theta deg, radius]`` of the circles of constant
    theta; ``palette``: the score colours (0, 0.5, 1; RGB); ``ms``: the server's time for it."""

    type: Literal["scores"] = "scores"
    request: int
    x: list[float]
    y: list[float]
    score: list[float]
    current: list[float]
    views: list[list[float]]
    index: int
    rings: list[list[float]]
    palette: list[list[int]]
    ms: float


class Prediction(Outbound):
    """A flight the camera mode planned (``why``: ``request`` or ``alternative``) to ``theta``,
    ``phi`` (deg); with the model's ``version`` and ``score`` (in ``[0, 1]``, unrounded) where a model
    chose it, which of how many ``alternatives`` it is (``index``, from 0; ``rank`` from 1) and its
    ``confidence``, the share of the model's confidence among the alternatives
    (:func:`~telecam.camera.alternatives.relative_confidence`, in ``[0, 1]``). A :class:`ScoreMap`
    follows (:mod:`telecam.station.panel`)."""

    type: Literal["prediction"] = "prediction"
    why: str
    mode: str
    theta: float
    phi: float
    version: int | None
    score: float | None
    alternatives: int | None = None
    index: int | None = None
    rank: int | None = None
    confidence: float | None = None


class CameraEvent(Outbound):
    type: Literal["camera"] = "camera"
    event: str


class Recorded(Outbound):
    """A record was committed: its ``id``, database ``row``, the ``total`` stored, whether ``late``."""

    type: Literal["recorded"] = "recorded"
    id: str
    row: int
    total: int
    late: bool


class ModelSwap(Outbound):
    type: Literal["model"] = "model"
    version: int
    swaps: int


class Rejected(Outbound):
    """Something the page asked for was refused (``reason``: one line)."""

    type: Literal["rejected"] = "rejected"
    reason: str


class Error(Outbound):
    """Something went wrong that the operator should see (``message``: one line)."""

    type: Literal["error"] = "error"
    message: str


class Notice(Outbound):
    """A short line shown briefly on the video (``text``: for example ``"cube dropped"``); any part may send one."""

    type: Literal["notice"] = "notice"
    text: str
