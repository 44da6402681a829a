"""Camera control: the path planner and the paper's camera modes, independent of the simulator.

Controllers are tick-driven: ``tick = controller.update(ctx, dt)`` with a :class:`CameraContext`
in, a :class:`CameraTick` out, and every tick recorded in ``controller.log`` (a
:class:`CameraLog`: r_Auto, MPaI, and :func:`attempt_record` for telecam-sequence records).
See ``docs/camera.md``.
"""

from telecam.camera.alternatives import distinct_views, relative_confidence, tangent_direction, view_in_direction
from telecam.camera.auto import AssistCamera, AutoCamera
from telecam.camera.context import EVENTS, TRACKPAD_DIRECTIONS, CameraContext, CameraTick, Source, trackpad_vector
from telecam.camera.factory import PLANNER_SETTINGS, make_controller
from telecam.camera.log import CameraLog, CameraMovement, CameraSummary, LogEntry, attempt_record
from telecam.camera.modes import (
    CameraController,
    DynamicCamera,
    FlightController,
    ManualCamera,
    RandomCamera,
    manual_step,
)
from telecam.camera.path import CameraPath, angular_speed
from telecam.camera.planner import PathPlanner, PlannerConfig
from telecam.camera.profiles import PROFILES, ProfileName, TimeProfile, time_profile
from telecam.camera.settings import MODE_NAMES, MODE_SETTINGS, MODES, ModeConfig

__all__ = [
    "EVENTS",
    "MODES",
    "MODE_NAMES",
    "MODE_SETTINGS",
    "PLANNER_SETTINGS",
    "PROFILES",
    "TRACKPAD_DIRECTIONS",
    "AssistCamera",
    "AutoCamera",
    "CameraContext",
    "CameraController",
    "CameraLog",
    "CameraMovement",
    "CameraPath",
    "CameraSummary",
    "CameraTick",
    "DynamicCamera",
    "FlightController",
    "LogEntry",
    "ManualCamera",
    "ModeConfig",
    "PathPlanner",
    "PlannerConfig",
    "ProfileName",
    "RandomCamera",
    "Source",
    "TimeProfile",
    "angular_speed",
    "attempt_record",
    "distinct_views",
    "make_controller",
    "manual_step",
    "relative_confidence",
    "tangent_direction",
    "time_profile",
    "trackpad_vector",
    "view_in_direction",
]
