"""The participant's hand: gripper commands towards what it believes, and noticing a blocked gripper.

The command is proportional to the believed error, capped at the participant's speed, in
three stages (the way a person lines up a grasp or a stack): ``approach`` to :data:`HOVER_M`
above the goal (lifting clear first when far off to the side), ``descend`` (lower the more
aligned it is), ``align`` (slow, at the goal). The hand executes it with relative and additive
noise (``motor_noise``); the participant's belief follows what it *meant* to do.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from telecam.study.simulated.styles import ParticipantStyle

__all__ = ["HOVER_M", "MOTOR_FLOOR_M_S", "STUCK_S", "Stage", "StuckDetector", "execute", "gripper_command"]

HOVER_M = 0.06
"""Height above the goal at which the participant lines things up before it descends."""
MOTOR_FLOOR_M_S = 0.01
"""Additive gripper speed error (m/s) per unit of ``motor_noise``."""
STUCK_S = 1.5
"""Commanded motion that moved the gripper less than a third as far for this long: it is stuck."""
STAGE_SPEED = {"approach": 1.0, "descend": 0.6, "align": 0.3}
"""Share of the participant's top speed in each stage."""

FloatArray = NDArray[np.float64]
Stage = Literal["approach", "descend", "align"]


def gripper_command(
    stage: Stage, error: FloatArray, yaw: float, tol: FloatArray, style: ParticipantStyle
) -> tuple[FloatArray, float]:
    """The intended world velocity (3,) m/s and yaw rate (rad/s) for the believed ``error``
    (goal - point, metres) and yaw error (rad) in ``stage``.

    >>> from telecam.study.simulated.styles import ARCHETYPES
    >>> v, w = gripper_command("align", np.array([0.002, 0.0, 0.0]), 0.0, np.full(3, 0.005), ARCHETYPES["expert"])
    >>> v.round(4).tolist(), w
    ([0.006, 0.0, 0.0], 0.0)
    """
    target = np.array(error, dtype=np.float64)
    horizontal = float(np.hypot(error[0], error[1]))
    if stage == "approach":
        target[2] += HOVER_M
        if target[2] > 0.01 and horizontal > 0.02:
            target[:2] *= 0.2  # lift clear first
    elif stage == "descend":
        target[2] += float(np.clip(2.0 * (horizontal - tol[0]), 0.0, HOVER_M))
    v = style.gain_per_s * target
    speed = STAGE_SPEED[stage] * style.speed_m_s
    n = float(np.linalg.norm(v))
    if n > speed:
        v *= speed / n
    return v, float(np.clip(style.gain_per_s * yaw, -1.0, 1.0))


def execute(
    velocity: FloatArray, yaw_rate: float, style: ParticipantStyle, rng: np.random.Generator
) -> tuple[FloatArray, float]:
    """What the hand actually commands: the intention with the style's motor noise."""
    noisy = velocity * (1.0 + rng.normal(0.0, style.motor_noise, 3))
    noisy += rng.normal(0.0, MOTOR_FLOOR_M_S * style.motor_noise, 3)
    return noisy, yaw_rate * (1.0 + float(rng.normal(0.0, style.motor_noise)))


class StuckDetector:
    """Compares commanded and actual displacements over the last :data:`STUCK_S` seconds.

    >>> d = StuckDetector(0.1)
    >>> any(d.update(0.005, 0.0) for _ in range(15))
    True
    """

    def __init__(self, dt: float) -> None:
        self.window = max(1, round(STUCK_S / dt))
        self._moves: list[tuple[float, float]] = []

    def reset(self) -> None:
        self._moves = []

    def update(self, commanded: float, actual: float) -> bool:
        """Add one decision's commanded and actual displacement (metres); whether it is stuck."""
        self._moves = [*self._moves[-(self.window - 1) :], (commanded, actual)]
        if len(self._moves) < self.window:
            return False
        asked = sum(c for c, _ in self._moves)
        got = sum(a for _, a in self._moves)
        if asked > 0.01 and got < asked / 3.0:
            self._moves = []
            return True
        return False
