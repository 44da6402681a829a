"""What passes between the runner and a simulated participant at each decision.

The runner reads a :class:`Scene` from the workplace (geometry, no pixels) and carries out the
participant's :class:`Action` through the simulator and the camera mode, every
:data:`DECISION_DT` seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.spherical import Viewpoint
from telecam.study.design import STUDY_MODES

__all__ = ["DECISION_DT", "STUDY_MODES", "WAIT", "Action", "ActionKind", "Scene"]

DECISION_DT = 0.1
"""Seconds between two decisions of a participant (physics runs at its own 2 ms step)."""

FloatArray = NDArray[np.float64]
ActionKind = Literal["wait", "move", "request", "trackpad", "final"]


@dataclass(frozen=True, eq=False)
class Scene:
    """What the participant can see at a decision (world frame, metres, radians, seconds).

    ``point``: the tool centre point (picking) or the held cube's centre (placing); ``goal``:
    where ``point`` must go for the final action; ``yaw_error``: the gripper turn still needed;
    ``cube_yaw``: the yaw of the target object; ``camera``, ``look_at``: the camera and the point
    it looks at; ``view``: its viewpoint about the target; ``visible``: the frame is not masked;
    ``flying``: an automatic flight is under way, ``flight_goal`` its goal, ``flight_elapsed``
    seconds since it began.
    """

    time: float
    phase: Literal["pick", "place"]
    point: FloatArray
    goal: FloatArray
    yaw_error: float
    cube_yaw: float
    camera: FloatArray
    look_at: FloatArray
    view: Viewpoint
    visible: bool = True
    flying: bool = False
    flight_goal: Viewpoint | None = None
    flight_elapsed: float = 0.0


@dataclass(frozen=True, eq=False)
class Action:
    """One decision: ``wait``; ``move`` the gripper at ``velocity`` (3,) m/s (world) and ``yaw_rate``
    rad/s; ``request`` a view; push the ``trackpad`` (2,) ``(right, up)``; the ``final`` action."""

    kind: ActionKind
    velocity: FloatArray = field(default_factory=lambda: np.zeros(3))
    yaw_rate: float = 0.0
    trackpad: FloatArray = field(default_factory=lambda: np.zeros(2))


WAIT = Action("wait")
