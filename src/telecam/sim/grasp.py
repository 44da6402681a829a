"""The pick rule, written once: a pick succeeds when the cube is *held off the table*, not when the pads touch it.

Closing the fingers (the pick's final action) on the red cube starts a :class:`GraspWatch`. The
cube is *in the gripper* while both finger pads touch it (:meth:`telecam.sim.rig.Rig.pads_touch_red`).
The watch then decides, at the first check that shows it (the workplace checks after every command,
so at the tick it happens):

- ``"held"``: the cube stayed in the gripper and at least :data:`~telecam.sim.constants.PICK_LIFT_M`
  above where it rested at the close for :data:`~telecam.sim.constants.PICK_HOLD_S` without a break:
  the pick succeeded (decided at that moment, not at the close);
- ``"dropped"``: the cube left the gripper, either before it was held (the pick failed: it slipped
  out while lifting) or after (a *drop* while carrying it, before the place).

Two outcomes are decided without a watch: ``"missed"`` (the fingers closed and the pads do not both
touch the cube) and ``"released"`` (the fingers opened again before the cube was held). These four
words are :data:`GRASP_OUTCOMES`, what a pick record's ``meta.grasp`` says. The pick's attempt
waits for the decision in :class:`telecam.sim.attempt.PickInHand`.
"""

from __future__ import annotations

from typing import Literal

from telecam.errors import ConfigError
from telecam.sim.constants import PICK_HOLD_S, PICK_LIFT_M, SAME_TIME_S

__all__ = ["GRASP_OUTCOMES", "GraspOutcome", "GraspWatch"]

GraspOutcome = Literal["held", "missed", "dropped", "released"]
GRASP_OUTCOMES: tuple[GraspOutcome, ...] = ("held", "missed", "dropped", "released")
"""What a pick came to (see the module docstring); a pick succeeds only when ``"held"``."""


class GraspWatch:
    """Watches one grasp from the close (simulated ``start`` seconds, the cube's centre at
    ``rest_z`` metres) until it is held, and then until the place (see the module docstring).

    ``lift_m`` and ``hold_s`` default to the named constants (tests may tighten them).

    >>> w = GraspWatch(start=1.0, rest_z=0.775)
    >>> w.update(1.1, in_gripper=True, cube_z=0.780), w.update(1.2, in_gripper=True, cube_z=0.800)
    (None, None)
    >>> w.update(1.4, in_gripper=True, cube_z=0.83), w.update(1.5, in_gripper=True, cube_z=0.84)
    (None, 'held')
    >>> w.held, w.update(2.0, in_gripper=False, cube_z=0.80), w.stage
    (True, 'dropped', 'dropped')
    """

    def __init__(
        self, start: float, rest_z: float, *, lift_m: float = PICK_LIFT_M, hold_s: float = PICK_HOLD_S
    ) -> None:
        if not (lift_m > 0 and hold_s >= 0):
            raise ConfigError(f"grasp watch: need lift_m > 0 and hold_s >= 0, got lift_m={lift_m}, hold_s={hold_s}")
        self.start, self.rest_z = float(start), float(rest_z)
        self.lift_m, self.hold_s = float(lift_m), float(hold_s)
        self.stage: Literal["lifting", "held", "dropped"] = "lifting"
        self.since: float | None = None
        """When the cube was last seen lifted in the gripper after not being so (``None``: not now)."""
        self.held_at: float | None = None
        """When the pick was decided held, simulated seconds."""

    @property
    def held(self) -> bool:
        """Whether the pick has been decided held (it stays decided after a later drop)."""
        return self.held_at is not None

    def update(self, time: float, *, in_gripper: bool, cube_z: float) -> Literal["held", "dropped"] | None:
        """Check the grasp at simulated ``time`` s: whether both pads touch the cube and the
        cube's centre height ``cube_z`` m; the decision taken now, if any."""
        if self.stage == "dropped":
            return None
        if not in_gripper:
            self.stage, self.since = "dropped", None
            return "dropped"
        if self.stage == "held":
            return None
        if cube_z - self.rest_z < self.lift_m:
            self.since = None
            return None
        if self.since is None:
            self.since = float(time)
        if time - self.since + SAME_TIME_S >= self.hold_s:
            self.stage, self.held_at = "held", float(time)
            return "held"
        return None
