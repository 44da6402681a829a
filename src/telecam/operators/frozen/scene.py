"""Drawing the manipulation state at a view request: target, gripper, its history, the camera.

The workspace is the paper's table top (Sec. 4.1): 5 cm cubes and place markers at
``x, y in [-0.2, 0.2]`` m. A pick target is a cube resting on the table (centre
z = 0.025 m, symmetry 4, any yaw); a place target is a marker (z 0.02-0.03 m, symmetry 1 or 4)
with the gripper carrying a cube over it. The gripper is controlled in 4 DF (paper Sec. 3.3):
its quaternion is a pure yaw. The current camera view is drawn uniformly in the arm's reach
(theta, phi as the paper's Rand-Cam), at 0.54-0.66 m.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from telecam.data import Gripper, ManipulationState, Target
from telecam.geometry.region import DEFAULT_REGION
from telecam.geometry.rotations import quat_from_yaw
from telecam.geometry.spherical import spherical_to_directions
from telecam.operators.frozen.motion import gripper_history

__all__ = ["HISTORY_S", "SceneStyle", "sample_camera", "sample_state"]

HISTORY_S = 2.0
"""Seconds of gripper history kept before the request (the paper's 2 s)."""
TABLE_XY_M = 0.2
CUBE_Z_M = 0.025
DEG = np.pi / 180.0


@dataclass(frozen=True)
class SceneStyle:
    """How a family's situations are drawn.

    ``p_place``: share of place tasks; ``p_marker_sym1``: share of place markers without
    symmetry; ``p_vertical``: share of approaches that come mostly straight down;
    ``history_hz``: the history's nominal rate range (Hz); ``p_moving``: share of requests made
    while the gripper still moves; ``p_empty_history``: share of records without history;
    ``p_aligned``: share of grippers already turned square to the target's faces.
    """

    p_place: float = 0.4
    p_marker_sym1: float = 0.5
    p_vertical: float = 0.25
    history_hz: tuple[float, float] = (20.0, 60.0)
    p_moving: float = 0.5
    p_empty_history: float = 0.0
    p_aligned: float = 0.7


def _gripper_yaw(rng: np.random.Generator, target_yaw: float, aligned: bool) -> float:
    if not aligned:
        return float(rng.uniform(-np.pi / 2, np.pi / 2))
    base = (target_yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4  # the face axis nearest yaw 0
    return float(base + rng.normal(0.0, 6.0 * DEG))


def sample_state(style: SceneStyle, rng: np.random.Generator) -> ManipulationState:
    """One situation at a view request, drawn with ``rng``."""
    task: Literal["pick", "place"] = "place" if rng.random() < style.p_place else "pick"
    xy = rng.uniform(-TABLE_XY_M, TABLE_XY_M, size=2)
    yaw_t = float(rng.uniform(-np.pi, np.pi))
    if task == "pick":
        z, symmetry = CUBE_Z_M + float(rng.uniform(-0.001, 0.001)), 4
        height = float(rng.uniform(0.02, 0.15))
        opening = float(rng.uniform(0.055, 0.085))
    else:
        z = float(rng.uniform(0.02, 0.03))
        symmetry = 1 if rng.random() < style.p_marker_sym1 else 4
        height = float(rng.uniform(0.06, 0.2))
        opening = float(rng.uniform(0.046, 0.05))  # holding the 5 cm cube
    target_pos = np.array([xy[0], xy[1], z])
    target = Target(target_pos, quat_from_yaw(yaw_t), symmetry)

    # Approach: a horizontal azimuth of motion and a descent angle below the horizontal.
    alpha = float(rng.uniform(-np.pi, np.pi))
    vertical = rng.random() < style.p_vertical
    beta = float(rng.uniform(55.0, 85.0) if vertical else rng.uniform(0.0, 25.0)) * DEG
    behind = float(rng.uniform(0.0, 0.03) if vertical else rng.uniform(0.02, 0.12))
    heading = np.array([np.cos(alpha), np.sin(alpha)])
    lateral = np.array([-heading[1], heading[0]]) * float(rng.normal(0.0, 0.015))
    p_now = np.array([*(xy - heading * behind + lateral), z + height])
    dist = float(rng.uniform(0.05, 0.22))
    displacement = dist * np.array([np.cos(beta) * heading[0], np.cos(beta) * heading[1], -np.sin(beta)])

    yaw_g = _gripper_yaw(rng, yaw_t, rng.random() < style.p_aligned)
    if rng.random() < style.p_empty_history:
        history = np.zeros((0, 8))
    else:
        history = gripper_history(
            rng,
            p_now,
            yaw_g,
            displacement,
            hz=float(rng.uniform(*style.history_hz)),
            duration_s=HISTORY_S,
            end_speed=float(rng.uniform(0.3, 1.0)) if rng.random() < style.p_moving else 0.0,
            yaw_turn=float(rng.normal(0.0, 20.0 * DEG)),
            floor_z=z,
        )
    gripper = Gripper(p_now, quat_from_yaw(yaw_g), opening)

    return ManipulationState(task, target, gripper, history, sample_camera(rng, target_pos))


def sample_camera(rng: np.random.Generator, target: np.ndarray) -> np.ndarray:
    """A current camera position (shape ``(3,)``, metres) for a target at ``target``: theta and
    phi uniform in the arm's reach (the paper's Rand-Cam), 0.54-0.66 m away."""
    theta, phi = DEFAULT_REGION.sample(rng)
    r = float(rng.uniform(0.54, 0.66))
    return np.asarray(target + r * spherical_to_directions(float(theta), float(phi)), dtype=np.float64)
