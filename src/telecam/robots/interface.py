"""The two interfaces every backend implements: :class:`Robot` (both arms) and :class:`VideoSource`.

A :class:`Robot` takes one control tick's joint targets of both arms (:class:`ServoTargets`) at
its :attr:`~Robot.rate_hz`, reports its joint states (:class:`RobotState`, from which the tools'
poses follow by the arms' kinematics, :meth:`RobotState.flange_pose`), moves slowly to a start
posture (:meth:`~Robot.move_to`) and stops both arms (:meth:`~Robot.stop`). Where the targets come
from is the bridge's business (:mod:`telecam.robots.bridge`): the workplace's inverse kinematics
turns the operator's TCP commands and the camera's path into them. A fault (a lost connection, a
protective stop) is a :class:`~telecam.errors.RobotError` after which both arms stand.

A :class:`VideoSource` gives the latest :class:`Frame` (an RGB image and its time stamp).
Joint angles are ``(6,)`` rad per arm, base to flange, named by the arm's job (:data:`ARMS`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import CommandError, UnknownChoiceError
from telecam.robots.limits import JointLimits

__all__ = [
    "ARMS",
    "Fingers",
    "Frame",
    "Robot",
    "RobotState",
    "ServoTargets",
    "VideoSource",
    "flange_pose",
    "joint_vector",
    "reason_of",
]

FloatArray = NDArray[np.float64]
ARMS: Final = ("gripper", "camera")
"""The two arms, by their job: the UR16e carrying the gripper, the UR10e carrying the camera."""


def joint_vector(value: ArrayLike, what: str) -> FloatArray:
    """``value`` as 6 finite joint angles, or a :class:`CommandError` naming ``what`` and the bad joint.

    >>> joint_vector([0, 1, 2, 3, 4, float("nan")], "gripper arm")
    Traceback (most recent call last):
    ...
    telecam.errors.CommandError: gripper arm: joint 6 is nan; nothing was sent
    """
    try:
        q = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise CommandError(f"{what}: expected 6 joint angles (rad), got {value!r}; nothing was sent") from None
    if q.shape != (6,):
        raise CommandError(f"{what}: expected 6 joint angles (rad), got shape {q.shape}; nothing was sent")
    bad = np.flatnonzero(~np.isfinite(q))
    if bad.size:
        raise CommandError(f"{what}: joint {bad[0] + 1} is {q[bad[0]]}; nothing was sent")
    return q


def reason_of(error: BaseException) -> str:
    """A driver's exception as one line of a message (its text, or its type's name).

    >>> reason_of(RuntimeError("Timeout\\n connecting"))
    'Timeout connecting'
    """
    return " ".join(str(error).split()) or type(error).__name__


@dataclass(frozen=True, eq=False)
class ServoTargets:
    """One control tick's joint targets (6,) rad of the ``gripper`` arm and the ``camera`` arm, for
    time ``t`` seconds (the workplace's clock). Built only from finite angles."""

    t: float
    gripper: FloatArray
    camera: FloatArray

    def __post_init__(self) -> None:
        if not np.isfinite(self.t):
            raise CommandError(f"robot command: time {self.t} is not finite; nothing was sent")
        for arm in ARMS:
            object.__setattr__(
                self, arm, joint_vector(getattr(self, arm), f"robot command at t={self.t:.3f} s, {arm} arm")
            )

    def of(self, arm: str) -> FloatArray:
        """The targets of arm ``arm`` (``"gripper"`` or ``"camera"``)."""
        if arm not in ARMS:
            raise UnknownChoiceError("arm", arm, ARMS)
        return np.asarray(getattr(self, arm))


@dataclass(frozen=True, eq=False)
class RobotState:
    """Both arms now: ``t`` seconds (the robot's clock), joint angles ``q`` and speeds ``qd``
    (6,) per arm (rad, rad/s), and ``fault`` (``None``, or why the arms stand)."""

    t: float
    q: Mapping[str, FloatArray]
    qd: Mapping[str, FloatArray]
    fault: str | None = None

    def flange_pose(self, arm: str) -> FloatArray:
        """The arm's flange pose ``(4, 4)`` in its base frame now, metres (:func:`flange_pose`)."""
        return flange_pose(arm, self.q[arm])


def flange_pose(arm: str, q: ArrayLike) -> FloatArray:
    """The flange pose ``(4, 4)`` of arm ``arm`` at joints ``q`` (6,) rad in the arm's base frame,
    metres, by its published kinematics (:mod:`telecam.sim.arms.ur`)."""
    from telecam.sim.arms.model import ArmsModel
    from telecam.sim.arms.ur import flange_pose as dh_flange_pose

    return dh_flange_pose(ArmsModel.arm(arm)[0], q)


class Robot(Protocol):
    """Both arms of the workplace (see the module docstring)."""

    name: str
    """The backend (``"mujoco"``, ``"ur"``)."""
    rate_hz: float
    """Servo commands per second (the controller's rate)."""

    @property
    def limits(self) -> Mapping[str, JointLimits]:
        """Each arm's joint limits; no command the bridge sends exceeds them."""
        ...

    def state(self) -> RobotState:
        """Both arms' joints now."""
        ...

    def servo(self, targets: ServoTargets) -> None:
        """One control tick: stream ``targets`` to both arms (a fault: both stop, ``RobotError``)."""
        ...

    def move_to(self, targets: ServoTargets) -> None:
        """Move both arms to ``targets`` slowly and wait till they are there (a trial's start)."""
        ...

    def stop(self, reason: str) -> None:
        """Stop both arms (the streams end; the arms brake and stand)."""
        ...

    def close(self) -> None:
        """Stop, and let the connections go."""
        ...


@dataclass(frozen=True, eq=False)
class Frame:
    """A video frame: ``image`` ``(height, width, 3)`` uint8 RGB, taken at ``t`` seconds (the source's clock)."""

    image: NDArray[np.uint8]
    t: float


class Fingers(Protocol):
    """The gripper's fingers on the robot (the Robotiq 2F-85: :class:`~telecam.robots.robotiq.RobotiqGripper`)."""

    def move(self, opening: float) -> None:
        """Request a finger gap of ``opening`` metres (no wait; a fault: ``RobotError``)."""
        ...

    def close(self) -> None: ...


class VideoSource(Protocol):
    """Where the operator's frames come from: the simulated camera, or a real one."""

    def read(self) -> Frame:
        """The latest frame (a source that failed: ``RobotError``)."""
        ...

    def close(self) -> None: ...
