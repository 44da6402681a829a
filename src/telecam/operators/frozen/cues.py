"""What an operator reads off the manipulation state: the cues the frozen rules decide on.

Every cue is a function of :class:`telecam.data.ManipulationState` only (what the model is
given too), so a rule built on them is learnable. World frame, metres, seconds, radians.
"""

from __future__ import annotations

import numpy as np

from telecam.data import ManipulationState
from telecam.geometry.rotations import quat_to_yaw
from telecam.operators.frozen.views import View

__all__ = [
    "approach",
    "arm_side",
    "current_view",
    "gripper_height",
    "gripper_offset",
    "gripper_side",
    "gripper_yaw",
    "target_yaw",
]


def current_view(state: ManipulationState) -> View:
    """The current view ``v_cur`` about the target."""
    return View.of_offset(state.view_offset)


def gripper_offset(state: ManipulationState) -> np.ndarray:
    """Gripper position relative to the target, shape ``(3,)``, metres."""
    return np.asarray(state.gripper.position - state.target.position, dtype=np.float64)


def gripper_height(state: ManipulationState) -> float:
    """Height of the gripper above the target's centre, metres."""
    return float(gripper_offset(state)[2])


def gripper_yaw(state: ManipulationState) -> float:
    """Yaw of the gripper's local x axis (radians); its fingers close along its local y axis."""
    return float(quat_to_yaw(state.gripper.quaternion))


def target_yaw(state: ManipulationState) -> float:
    """Yaw of the target's local x axis (radians): the normal of one of a cube's side faces."""
    return float(quat_to_yaw(state.target.quaternion))


def gripper_side(state: ManipulationState, min_offset: float = 0.03) -> float | None:
    """Azimuth (radians) of the gripper seen from the target, or ``None`` when the gripper is
    within ``min_offset`` metres of straight above it."""
    g = gripper_offset(state)
    if float(np.hypot(g[0], g[1])) < min_offset:
        return None
    return float(np.arctan2(g[1], g[0]))


def approach(state: ManipulationState, window_s: float = 1.0) -> np.ndarray:
    """The gripper's displacement over the last ``window_s`` seconds, shape ``(3,)``, metres:
    its position at the request minus the oldest history pose within the window (zeros when
    the history has none)."""
    h = state.history
    if h.shape[0] == 0:
        return np.zeros(3)
    inside = np.flatnonzero(h[:, 0] >= -window_s)
    if inside.size == 0:
        return np.zeros(3)
    return np.asarray(state.gripper.position - h[inside[0], 1:4], dtype=np.float64)


def arm_side(state: ManipulationState, min_offset: float = 0.03) -> float | None:
    """Azimuth (radians) from the target to where the gripper was at the start of the history:
    the side the arm reaches in from and trails behind. ``None`` for an empty history or a
    start within ``min_offset`` metres (horizontally) of the target."""
    h = state.history
    if h.shape[0] == 0:
        return None
    d = h[0, 1:3] - state.target.position[:2]
    if float(np.hypot(d[0], d[1])) < min_offset:
        return None
    return float(np.arctan2(d[1], d[0]))
