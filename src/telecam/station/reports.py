"""What the page and the database are told about a session: typed messages, degrees at the edge.

- :func:`status_message`: the session now (sent a few times per second);
- :func:`attempt_meta`: the ``meta`` of a finished attempt's record (who, which mode, which
  model version served the view it was flown to; in a study, the participant and the step);
- :func:`outcome_message`: the trial outcome after a final action (IoU, success, times), or
  after the pick rule decided a pick later (:mod:`telecam.sim.grasp`), or (``action`` ``"drop"``)
  after a drop ended the trial.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.rotations import quat_to_yaw
from telecam.geometry.spherical import Viewpoint, deg
from telecam.sim import FinishedAttempt, TrialResult, Workplace
from telecam.sim.constants import FOVY_DEG
from telecam.station.motion import motion_hint
from telecam.station.outbound import CameraStatus, GripperStatus, MotionStatus, Outcome, Prediction, Status

__all__ = ["attempt_meta", "outcome_message", "status_message"]


def _round(values: NDArray[np.float64], digits: int = 4) -> list[float]:
    return [round(float(v), digits) for v in values]


def status_message(
    wp: Workplace, view: Viewpoint, *, stationary: bool, frame: str, axes: NDArray[np.float64], **fields: Any
) -> Status:
    """The ``status`` message: the workplace's clock and phase, the gripper (position m, yaw deg,
    opening m, whether ``stationary``), the camera ``view`` about the target (deg, m) and position
    (m), where the gripper keys move it in the image (motion ``frame``, its ``axes`` ``(3, 3)``:
    :func:`~telecam.station.motion.motion_hint`), plus the session's ``fields`` (see
    :class:`~telecam.station.outbound.Status`)."""
    g = wp.gripper()
    at, steps = motion_hint(g.position, axes, wp.camera_position, wp.camera_frame, FOVY_DEG, wp.width / wp.height)
    motion = MotionStatus(frame=frame, at=at, axes=steps)
    theta, phi = view.degrees
    gripper = GripperStatus(position=_round(g.position), yaw_deg=round(float(deg(quat_to_yaw(g.quaternion))), 2),
                            opening=round(g.opening, 4), stationary=stationary)  # fmt: skip
    camera = CameraStatus(theta=round(theta, 2), phi=round(phi, 2), r=round(view.r, 4),
                          position=_round(wp.camera_position))  # fmt: skip
    return Status(time=round(wp.time, 3), phase=wp.phase, **fields, gripper=gripper, camera=camera, motion=motion)


def attempt_meta(
    mode: str, session: str, trial: int, prediction: Prediction | None, **study: str | int
) -> dict[str, Any]:
    """A station record's ``meta``: ``source``, ``camera_mode``, ``session`` (id prefix), ``trial``,
    and, when the attempt flew to a model's view, ``model_version``, ``predicted`` ``[theta, phi]`` deg
    and ``predicted_score`` (the model's score of that view, 0..1, ``None`` for a mode without a model);
    ``study``: what a study session adds (``study``, ``participant``, ``study_step``, ``study_kind``).

    >>> flown = Prediction(why="request", mode="auto", theta=40.0, phi=10.0, version=3, score=0.9)
    >>> attempt_meta("assist", "abcd1234", 2, flown)["model_version"]
    3
    >>> attempt_meta("manual", "abcd1234", 1, None, participant="P07", study_step=12)["participant"]
    'P07'
    """
    meta: dict[str, Any] = {"source": "station", "camera_mode": mode, "session": session, "trial": trial, **study}
    if prediction is not None:
        meta["model_version"] = prediction.version
        meta["predicted"] = [prediction.theta, prediction.phi]
        meta["predicted_score"] = prediction.score
    return meta


def outcome_message(
    attempt: FinishedAttempt | None, trial: TrialResult, record_id: str | None, model_version: int | None
) -> Outcome:
    """The ``trial`` message after a final action: the attempt's ``action``, ``success`` and ``iou``
    (no attempt: ``"drop"``, a failure); the trial's ``done``, ``trial_success`` and times (s); the
    ``record`` id (``None``: not recorded)."""
    if attempt is None:
        action, success, iou = "drop", False, None
    else:
        action, success, iou = attempt.action, attempt.success, attempt.iou
    return Outcome(
        action=action, success=success, iou=None if iou is None else round(iou, 4),
        done=trial.done, trial_success=trial.success, task_time=round(trial.task_time, 3),
        camera_time=round(trial.camera_time, 3), manipulation_time=round(trial.task_time - trial.camera_time, 3),
        record=record_id, model_version=model_version,
    )  # fmt: skip
