"""Operator commands for the simulated workplace, validated before they reach the physics.

Policy (the same for every command):

- **Rejected** with :class:`~telecam.errors.CommandError`: a wrong shape, a value that is not a
  real number, NaN or an infinity, a duration ``dt`` outside ``(0, MAX_COMMAND_DT]`` seconds.
- **Clamped**: a speed above the limit is scaled down to it (the direction is kept), a rate above
  its limit is clipped. ``clamped`` tells whether that happened.

A rejected command never changes the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.errors import CommandError
from telecam.sim.constants import MAX_CAMERA_RATE, MAX_COMMAND_DT, MAX_GRIPPER_SPEED, MAX_RADIAL_RATE, MAX_YAW_RATE

__all__ = ["CameraCommand", "GripperCommand", "as_vector", "check_dt"]


def as_vector(value: Any, n: int, what: str) -> NDArray[np.float64]:
    """``value`` as ``n`` finite floats, or :class:`CommandError` naming ``what``.

    >>> as_vector([1, 2, 3], 3, "velocity").tolist()
    [1.0, 2.0, 3.0]
    >>> as_vector([1, float("nan"), 3], 3, "velocity")
    Traceback (most recent call last):
    ...
    telecam.errors.CommandError: velocity: expected 3 finite numbers, got [1, nan, 3]
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):  # ragged nesting
        raise CommandError(f"{what}: expected {n} finite numbers, got {_show(value)}") from None
    # real numbers only: no strings, booleans or objects, even when numpy could convert them
    if raw.dtype.kind not in "iuf" or raw.shape != (n,) or not np.all(np.isfinite(raw)):
        raise CommandError(f"{what}: expected {n} finite numbers, got {_show(value)}")
    return raw.astype(np.float64)


def _scalar(value: Any, what: str) -> float:
    if np.ndim(value) != 0:
        raise CommandError(f"{what}: expected a finite number, got {_show(value)}")
    return float(as_vector(np.reshape(np.asarray(value), (1,)), 1, what)[0])


def check_dt(dt: Any, what: str = "dt") -> float:
    """A command duration in ``(0, MAX_COMMAND_DT]`` seconds, or :class:`CommandError`."""
    value = _scalar(dt, what)
    if not 0.0 < value <= MAX_COMMAND_DT:
        raise CommandError(f"{what}: must be in (0, {MAX_COMMAND_DT}] seconds, got {value!r}")
    return value


def _show(value: Any) -> str:
    text = repr(value.tolist() if isinstance(value, np.ndarray) else value)
    return text if len(text) <= 60 else text[:57] + "..."


@dataclass(frozen=True)
class GripperCommand:
    """Move the gripper for ``dt`` seconds (paper Sec. 3.3: 4 DoF).

    ``velocity``: shape ``(3,)``, m/s, in the *viewing frame* captured when the gripper hold
    began (x to the image's right, y to the image's top, z out of the screen towards the
    viewer); its norm is limited to ``MAX_GRIPPER_SPEED``. ``yaw_rate``: rad/s about world +z
    (gravity), limited to ``MAX_YAW_RATE``.

    >>> c = GripperCommand([1.0, 0.0, 0.0], 0.0, 0.1)
    >>> c.velocity.tolist(), c.clamped
    ([0.25, 0.0, 0.0], True)
    """

    velocity: NDArray[np.float64]
    yaw_rate: float = 0.0
    dt: float = 0.1
    clamped: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        v = as_vector(self.velocity, 3, "gripper velocity")
        w = _scalar(self.yaw_rate, "gripper yaw_rate")
        dt = check_dt(self.dt, "gripper dt")
        speed = float(np.linalg.norm(v))
        clamped = speed > MAX_GRIPPER_SPEED or abs(w) > MAX_YAW_RATE
        if speed > MAX_GRIPPER_SPEED:
            v = v * (MAX_GRIPPER_SPEED / speed)
        object.__setattr__(self, "velocity", v)
        object.__setattr__(self, "yaw_rate", float(np.clip(w, -MAX_YAW_RATE, MAX_YAW_RATE)))
        object.__setattr__(self, "dt", dt)
        object.__setattr__(self, "clamped", clamped)

    @classmethod
    def from_normalized(cls, action: Any, dt: float) -> GripperCommand:
        """From 4 numbers in ``[-1, 1]`` (``vx, vy, vz, yaw``), scaled by the limits."""
        a = np.clip(as_vector(action, 4, "gripper action"), -1.0, 1.0)
        return cls(a[:3] * MAX_GRIPPER_SPEED, float(a[3]) * MAX_YAW_RATE, dt)


@dataclass(frozen=True)
class CameraCommand:
    """Move the camera for ``dt`` seconds on the sphere about the target (the trackpad of Sec. 3.3).

    ``rates``: shape ``(3,)``: ``dtheta/dt``, ``dphi/dt`` in rad/s (each limited to
    ``MAX_CAMERA_RATE``) and ``dr/dt`` in m/s (limited to ``MAX_RADIAL_RATE``). The view that
    results is clamped into the feasible region by the simulator.

    >>> CameraCommand([0.0, 9.0, 0.0], 0.1).rates.tolist()
    [0.0, 1.5, 0.0]
    """

    rates: NDArray[np.float64]
    dt: float = 0.1
    clamped: bool = field(default=False, init=False)

    def __post_init__(self) -> None:
        r = as_vector(self.rates, 3, "camera rates")
        dt = check_dt(self.dt, "camera dt")
        limit = np.array([MAX_CAMERA_RATE, MAX_CAMERA_RATE, MAX_RADIAL_RATE])
        clipped = np.clip(r, -limit, limit)
        object.__setattr__(self, "rates", clipped)
        object.__setattr__(self, "dt", dt)
        object.__setattr__(self, "clamped", bool(np.any(clipped != r)))

    @classmethod
    def from_normalized(cls, action: Any, dt: float) -> CameraCommand:
        """From 3 numbers in ``[-1, 1]`` (``dtheta, dphi, dr``), scaled by the limits."""
        a = np.clip(as_vector(action, 3, "camera action"), -1.0, 1.0)
        return cls(a * np.array([MAX_CAMERA_RATE, MAX_CAMERA_RATE, MAX_RADIAL_RATE]), dt)
