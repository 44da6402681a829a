"""Running trials: a simulated participant, a camera mode and the MuJoCo workplace in one loop.

Every :data:`~telecam.study.simulated.participant.DECISION_DT` seconds the runner shows the participant
the :class:`~telecam.study.simulated.participant.Scene` (geometry read from the workplace; nothing is
rendered), and applies its :class:`~telecam.study.simulated.participant.Action` through the station's own
workplace-camera bridge (:class:`~telecam.camera.driver.CameraDriver`): gripper commands in the
viewing frame, the camera mode's tick with the trackpad or a view request, and the final actions
``close_gripper`` / ``open_gripper``. The physics runs at its
own 2 ms step in between. A pick counts when the workplace's pick rule decides it (the cube held
off the table, :mod:`telecam.sim.grasp`): its ``pick_time`` is then. A trial ends with the last
final action, a failed pick or a drop (or after ``max_trial_s``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from telecam.camera.driver import CameraDriver
from telecam.camera.factory import make_controller
from telecam.camera.modes import CameraController, FlightController
from telecam.data.record import ControlSequence, Gripper, Target
from telecam.errors import ConfigError
from telecam.geometry.rotations import quat_to_yaw
from telecam.geometry.spherical import Viewpoint
from telecam.model.api import Predictor
from telecam.sim.commands import GripperCommand
from telecam.sim.scripted import RELEASE_GAP
from telecam.sim.workplace import Workplace
from telecam.study.design import TrialSpec, lay_out, masks_flights
from telecam.study.measures import trial_row
from telecam.study.simulated.participant import SimulatedParticipant
from telecam.study.simulated.scene import DECISION_DT, Action, Scene

__all__ = ["MAX_TRIAL_S", "TrialRun", "make_camera", "run_trial", "scene_of"]

MAX_TRIAL_S = 180.0
"""A trial still running after this many simulated seconds ends as a failure."""
NEIGHBOUR_TASKS = ("side-place", "top-side-place")
"""Tasks with cubes beside the place target: the fingers must open away from them."""


@dataclass(frozen=True, eq=False)
class TrialRun:
    """One finished trial: its row of measures and, if collected, its attempts as records."""

    row: dict[str, Any]
    records: tuple[ControlSequence, ...] = ()


def make_camera(mode: str, predictor: Predictor | None, rng: np.random.Generator, *, mask: bool) -> CameraController:
    """The camera controller of ``mode``; ``mask`` blacks out automatic moves (Study 1's
    ``auto`` and ``random``)."""
    settings: dict[str, Any] = {}
    if masks_flights(mode, mask):
        settings["mask_during_move"] = True
    if mode in ("auto", "assist") and predictor is None:
        raise ConfigError(f"study: camera mode {mode!r} needs a viewpoint model (train one or pass --model)")
    return make_controller(mode, predictor=predictor, rng=rng, **settings)


def _wrap(a: float, period: float) -> float:
    return float((a + period / 2) % period - period / 2)


def _yaw_error(wp: Workplace, target: Target, gripper: Gripper, red_quat: np.ndarray) -> tuple[float, float]:
    """The gripper turn still needed (rad) and the target object's yaw."""
    grip = float(quat_to_yaw(gripper.quaternion))
    target_yaw = float(quat_to_yaw(target.quaternion))
    if wp.phase == "pick":
        return _wrap(target_yaw + np.pi / 2 - grip, np.pi / 2), target_yaw
    cube = float(quat_to_yaw(red_quat))
    base = _wrap(target_yaw - cube, np.pi / 2)
    if wp.task not in NEIGHBOUR_TASKS:
        return base, target_yaw
    options = [base + k * np.pi / 2 for k in (-2, -1, 0, 1, 2)]
    clear = [d for d in options if abs(_wrap(grip + d - target_yaw - np.pi / 2, np.pi)) < np.pi / 4]
    return float(min(clear or options, key=abs)), target_yaw


def scene_of(
    wp: Workplace, camera: CameraController, look_at: np.ndarray | None, masked: bool
) -> tuple[Scene, Target, Gripper]:
    """What the participant sees now (the workplace's geometry and the camera's state; the camera
    looks at ``look_at``, ``None``: the target), with the target object and the gripper read for it."""
    target, gripper = wp.target(), wp.gripper()
    red_pos, red_quat = wp.rig.body_pose(wp.rig.red)
    if wp.phase == "pick":
        point, goal = gripper.position, target.position
    else:
        point, goal = red_pos, target.position + np.array([0.0, 0.0, RELEASE_GAP])
    yaw_error, cube_yaw = _yaw_error(wp, target, gripper, red_quat)
    flying = isinstance(camera, FlightController) and camera.flying(wp.time)
    path = camera.path if isinstance(camera, FlightController) else None
    scene = Scene(
        time=wp.time,
        phase="pick" if wp.phase == "pick" else "place",
        point=point,
        goal=goal,
        yaw_error=yaw_error,
        cube_yaw=cube_yaw,
        camera=wp.camera_position,
        look_at=target.position if look_at is None else look_at,
        view=wp.camera_view,
        visible=not masked,
        flying=flying,
        flight_goal=path.goal if flying and path is not None else None,
        flight_elapsed=wp.time - camera.path_start if flying and isinstance(camera, FlightController) else 0.0,
    )
    return scene, target, gripper


def run_trial(
    wp: Workplace,
    participant: SimulatedParticipant,
    mode: str,
    camera: CameraController,
    spec: TrialSpec,
    rng: np.random.Generator,
    *,
    max_trial_s: float = MAX_TRIAL_S,
    collect: bool = False,
    meta: dict[str, Any] | None = None,
) -> TrialRun:
    """Run one trial of ``spec`` in ``mode``; the row of measures (``meta`` added to it) and, with
    ``collect``, the attempts as telecam-sequence records (through the workplace's recorder)."""
    lay_out(wp, spec)
    driver = CameraDriver(camera)
    driver.reset()
    participant.begin_trial(mode, scene_of(wp, camera, driver.look_at, driver.masked)[0], rng)
    finals: dict[str, tuple[float, tuple[float, float]]] = {}
    while not wp.done and wp.time < max_trial_s:
        scene, target, _ = scene_of(wp, camera, driver.look_at, driver.masked)
        act = participant.step(scene)
        if act.kind == "final":
            view = Viewpoint.from_offset(scene.camera - target.position).degrees
            if wp.phase == "pick":
                wp.close_gripper()
                finals["pick"] = (wp.time, view)  # the time becomes the decision's, below
            elif wp.open_gripper() is not None and wp.trial.iou is not None:  # not a let-go while lifting
                finals["place"] = (wp.time, view)
            continue
        _apply(wp, driver, act)
    picked = [a.decided_time for a in wp.attempts if a.action == "pick" and a.decided_time is not None]
    if picked and "pick" in finals:
        finals["pick"] = (picked[-1], finals["pick"][1])
    summary = camera.log.summary()
    row = trial_row(wp, spec, mode, finals, summary, participant.counts, timed_out=not wp.done)
    row.update(meta or {})
    records: tuple[ControlSequence, ...] = ()
    if collect:
        prefix = f"{row.get('participant', 'p')}-{row.get('session', mode)}-{spec.task}-{spec.repeat}"
        records = tuple(
            wp.record_attempt(a, id=f"{prefix}-{a.action}", meta={"camera_mode": mode, **(meta or {})})
            for a in wp.attempts
        )
    return TrialRun(row, records)


def _apply(wp: Workplace, driver: CameraDriver, act: Action) -> None:
    """Carry out a non-final action for one decision of :data:`DECISION_DT` seconds: a gripper
    move in the viewing frame, or the camera's step (a request where the mode looks at the target)."""
    if act.kind == "move":
        driver.step(
            wp, DECISION_DT, gripper=GripperCommand(wp.camera_frame.T @ act.velocity, act.yaw_rate, DECISION_DT)
        )
        return
    request = act.kind == "request" and not driver.controller.follows_gripper
    manual = act.trackpad if act.kind == "trackpad" else None
    driver.step(wp, DECISION_DT, manual=manual, request=request, stationary=True)
