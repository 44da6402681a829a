"""The remote workplace, simulated in MuJoCo: scene, tasks, measures and a Gymnasium env.

Rendering is headless: unless ``MUJOCO_GL`` is already set, importing this package sets it to
``egl`` (it must be set before :mod:`mujoco` is first imported).
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

from telecam.sim.attempt import FinishedAttempt
from telecam.sim.commands import CameraCommand, GripperCommand
from telecam.sim.measures import TrialResult, placement_iou, polygon_iou, square, top_face
from telecam.sim.tasks import TASKS, Placement, TaskSpec, random_spec, task_spec
from telecam.sim.workplace import Phase, Workplace

__all__ = [
    "TASKS",
    "CameraCommand",
    "FinishedAttempt",
    "GripperCommand",
    "Phase",
    "Placement",
    "TaskSpec",
    "TrialResult",
    "Workplace",
    "placement_iou",
    "polygon_iou",
    "random_spec",
    "square",
    "task_spec",
    "top_face",
]
