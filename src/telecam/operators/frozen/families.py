"""The frozen operator families: each a view rule, a way of drawing situations, a way of
flying the camera, its noise and its success rate. See :mod:`telecam.operators.frozen`."""

from __future__ import annotations

from dataclasses import dataclass

from telecam.operators.frozen.flight import FlightStyle
from telecam.operators.frozen.rules import Anchored, Broadside, Economy, Rule, SquareFace
from telecam.operators.frozen.scene import SceneStyle

__all__ = ["FAMILIES", "FROZEN_VERSION", "Family"]

FROZEN_VERSION: int = 1
"""Bumped whenever :func:`telecam.operators.frozen.generate` would write different records
for the same arguments."""


@dataclass(frozen=True)
class Family:
    """One simulated operator family.

    ``rule`` gives the operator's modes for a state; the recorded final view of a successful
    attempt is the chosen mode plus isotropic angular noise of ``noise_deg`` per axis.
    ``success_rate`` is the share of successful attempts; a failed attempt either acts before
    the camera arrives (share ``p_early``: the final view is 30-80 % of the way from the
    current view to the mode) or settles sloppily (``failure_noise`` times the noise).
    ``asks_when_needed``: the operator asks for a view only when the current one is more than
    5 deg from its most probable mode (situations where it is not are drawn again with a new
    current view).
    """

    name: str
    summary: str
    rule: Rule
    scene: SceneStyle
    flight: FlightStyle
    noise_deg: float
    success_rate: float
    failure_noise: float = 3.0
    p_early: float = 0.5
    asks_when_needed: bool = False


_ALL = (
    Family(
        name="broadside",
        summary="low side view at right angles to the gripper's recent motion (depth along the approach)",
        rule=Broadside(),
        scene=SceneStyle(p_place=0.35, p_vertical=0.25, history_hz=(30.0, 90.0), p_moving=1.0, p_aligned=0.6),
        flight=FlightStyle(
            hz=(15.0, 40.0), speed_deg_s=(25.0, 50.0), p_overshoot=0.15, dwell_s=(0.3, 1.0), tremor_deg=1.2
        ),
        noise_deg=4.5,
        success_rate=0.88,
    ),
    Family(
        name="square_face",
        summary="square onto a face of the target, away from the gripper's side; long corrected flights, 60 % success",
        rule=SquareFace(),
        scene=SceneStyle(p_place=0.5, p_vertical=0.3, history_hz=(10.0, 30.0), p_moving=0.0, p_aligned=0.75),
        flight=FlightStyle(
            hz=(40.0, 90.0),
            speed_deg_s=(15.0, 35.0),
            p_detour=0.3,
            p_overshoot=0.6,
            overshoot_deg=(8.0, 25.0),
            dwell_s=(0.3, 1.5),
            tremor_deg=0.6,
        ),
        noise_deg=4.0,
        success_rate=0.6,
    ),
    Family(
        name="economy",
        summary="smallest camera turn into views that suit the gripper's height and avoid the arm's side",
        rule=Economy(),
        scene=SceneStyle(p_place=0.4, p_vertical=0.2, history_hz=(40.0, 90.0), p_moving=1.0, p_aligned=0.5),
        flight=FlightStyle(hz=(4.0, 12.0), speed_deg_s=(30.0, 60.0), dwell_s=(0.1, 0.4), tremor_deg=0.3),
        noise_deg=4.0,
        success_rate=0.92,
        asks_when_needed=True,
    ),
    Family(
        name="anchored",
        summary="far, high view from the direction of the operator's seat, so it follows the target's position",
        rule=Anchored(),
        scene=SceneStyle(
            p_place=0.5,
            p_marker_sym1=0.3,
            p_vertical=0.35,
            history_hz=(10.0, 25.0),
            p_moving=0.3,
            p_empty_history=0.03,
            p_aligned=0.7,
        ),
        flight=FlightStyle(
            hz=(10.0, 30.0), speed_deg_s=(20.0, 45.0), p_auto=0.7, p_overshoot=0.2, dwell_s=(0.2, 0.8), tremor_deg=0.8
        ),
        noise_deg=4.5,
        success_rate=0.8,
    ),
)

FAMILIES: dict[str, Family] = {f.name: f for f in _ALL}
"""The frozen families by name."""
