"""telecam-sequence v1: one control sequence (paper Sec. 3.2.2), validated on construction.

See ``docs/format.md`` for the file format. Frames and units follow
:mod:`telecam.geometry.spherical` and :mod:`telecam.geometry.rotations`:
world frame, z up, metres, seconds, quaternions ``(w, x, y, z)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from telecam.errors import DataError

__all__ = ["FORMAT", "SOURCES", "TASKS", "VERSION", "ControlSequence", "Gripper", "Target"]

FORMAT = "telecam-sequence"
VERSION = 1
TASKS = ("pick", "place")
SOURCES = ("auto", "manual")
QUAT_TOLERANCE = 1e-3
"""A quaternion is unit when its norm is within this of 1."""
TIME_TOLERANCE_S = 1e-6

FIELDS = ("format", "version", "id", "task", "success", "target", "gripper", "history", "trajectory", "sources", "meta")
REQUIRED = ("format", "version", "id", "task", "success", "target", "gripper", "history", "trajectory")

FloatArray = NDArray[np.float64]


def _vector(value: Any, n: int, name: str) -> FloatArray:
    if not isinstance(value, list | tuple | np.ndarray) or len(value) != n:
        raise DataError(f"expected a list of {n} numbers, got {_show(value)}", field=name)
    return _floats(value, name)


def _has_bool(value: Any) -> bool:
    if isinstance(value, np.ndarray):
        return value.dtype == np.bool_
    if isinstance(value, list | tuple):
        return any(_has_bool(v) for v in value)
    return isinstance(value, bool | np.bool_)


def _floats(value: Any, name: str) -> FloatArray:
    if isinstance(value, np.ndarray) and value.dtype == np.float64:
        arr = value
    else:
        if _has_bool(value):
            raise DataError("expected numbers, got a boolean", field=name)
        try:
            arr = np.asarray(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise DataError(f"expected numbers, got {_show(value)}", field=name) from None
    if not np.all(np.isfinite(arr)):
        raise DataError("values must be finite (no NaN or infinity)", field=name)
    return arr


def _rows(value: Any, width: int, name: str, *, allow_empty: bool) -> FloatArray:
    if not isinstance(value, list | tuple | np.ndarray):
        raise DataError(f"expected a list of rows, got {_show(value)}", field=name)
    if len(value) == 0:
        if allow_empty:
            return np.zeros((0, width))
        raise DataError("must not be empty", field=name)
    for i, row in enumerate(value):
        if not isinstance(row, list | tuple | np.ndarray) or len(row) != width:
            raise DataError(f"row {i}: expected {width} numbers, got {_show(row)}", field=name)
    return _floats(value, name)


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _check_quaternion(q: FloatArray, name: str) -> None:
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > QUAT_TOLERANCE:
        raise DataError(f"quaternion must be unit (w, x, y, z), its norm is {norm:.6g}", field=name)


def _check_times(t: FloatArray, name: str) -> None:
    if t.size > 1 and np.any(np.diff(t) <= 0):
        i = int(np.argmax(np.diff(t) <= 0)) + 1
        raise DataError(f"row {i}: t={t[i]:g} is not after t={t[i - 1]:g}; rows must be in time order", field=name)


@dataclass(frozen=True, eq=False)
class Target:
    """The object the camera looks at: pose in the world and symmetry order about its own z."""

    position: FloatArray
    quaternion: FloatArray
    symmetry: int = 1

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vector(self.position, 3, "target.position"))
        object.__setattr__(self, "quaternion", _vector(self.quaternion, 4, "target.quaternion"))
        _check_quaternion(self.quaternion, "target.quaternion")
        if isinstance(self.symmetry, bool) or not isinstance(self.symmetry, int | np.integer) or self.symmetry < 1:
            raise DataError(f"expected an integer >= 1, got {_show(self.symmetry)}", field="target.symmetry")


@dataclass(frozen=True, eq=False)
class Gripper:
    """The gripper's pose at the request time and its finger opening (metres)."""

    position: FloatArray
    quaternion: FloatArray
    opening: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vector(self.position, 3, "gripper.position"))
        object.__setattr__(self, "quaternion", _vector(self.quaternion, 4, "gripper.quaternion"))
        _check_quaternion(self.quaternion, "gripper.quaternion")
        opening = _floats(self.opening, "gripper.opening")
        if opening.shape != () or opening < 0:
            raise DataError(f"expected a number >= 0 (metres), got {_show(self.opening)}", field="gripper.opening")
        object.__setattr__(self, "opening", float(opening))


@dataclass(frozen=True, eq=False)
class ControlSequence:
    """One control sequence ``{s, Gamma, alpha}``: the state at a view request, the camera
    trajectory to the final action, and whether that action succeeded.

    ``history``: gripper poses before the request, shape ``(H, 8)`` rows
    ``[t, x, y, z, qw, qx, qy, qz]``, ``t <= 0`` increasing. ``trajectory``:
    camera positions, shape ``(K + 1, 4)`` rows ``[t, x, y, z]``, row 0 at
    ``t = 0`` is the current view, the last row the view of the final action.
    """

    id: str
    task: Literal["pick", "place"]
    success: bool
    target: Target
    gripper: Gripper
    history: FloatArray
    trajectory: FloatArray
    sources: tuple[str, ...] | None = None
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise DataError(f"expected a non-empty string, got {_show(self.id)}", field="id")
        if self.task not in TASKS:
            raise DataError(f"unknown task {self.task!r}; choose one of: {', '.join(TASKS)}", field="task")
        if not isinstance(self.success, bool | np.bool_):
            raise DataError(f"expected true or false, got {_show(self.success)}", field="success")
        object.__setattr__(self, "success", bool(self.success))
        history = _rows(self.history, 8, "history", allow_empty=True)
        if history.size and history[-1, 0] > TIME_TOLERANCE_S:
            raise DataError(f"times must be <= 0 (before the request), last is {history[-1, 0]:g}", field="history")
        _check_times(history[:, 0], "history")
        if history.size:
            norms = np.linalg.norm(history[:, 4:], axis=1)
            off = np.flatnonzero(np.abs(norms - 1.0) > QUAT_TOLERANCE)
            if off.size:
                _check_quaternion(history[off[0], 4:], f"history[{off[0]}]")
        trajectory = _rows(self.trajectory, 4, "trajectory", allow_empty=False)
        if abs(trajectory[0, 0]) > TIME_TOLERANCE_S:
            raise DataError(f"row 0 is the request and must have t=0, got t={trajectory[0, 0]:g}", field="trajectory")
        _check_times(trajectory[:, 0], "trajectory")
        if np.any(np.linalg.norm(trajectory[:, 1:] - self.target.position, axis=1) < 1e-6):
            raise DataError("a camera position coincides with the target position", field="trajectory")
        object.__setattr__(self, "history", history)
        object.__setattr__(self, "trajectory", trajectory)
        if self.sources is not None:
            src = tuple(self.sources) if isinstance(self.sources, list | tuple) else None
            if src is None or len(src) != len(trajectory):
                raise DataError(
                    f"expected a list of {len(trajectory)} sources, one per trajectory row", field="sources"
                )
            bad = [s for s in src if s not in SOURCES]
            if bad:
                raise DataError(f"unknown source {bad[0]!r}; choose one of: {', '.join(SOURCES)}", field="sources")
            object.__setattr__(self, "sources", src)
        if not isinstance(self.meta, Mapping):
            raise DataError(f"expected an object, got {_show(self.meta)}", field="meta")

    # -- views -------------------------------------------------------------------------------
    @property
    def camera_offsets(self) -> FloatArray:
        """Camera positions relative to the target, shape ``(K + 1, 3)``, metres."""
        return self.trajectory[:, 1:] - self.target.position

    @property
    def final_offset(self) -> FloatArray:
        """The view of the final action, ``tau_K``, relative to the target, shape ``(3,)``."""
        return self.camera_offsets[-1]

    @property
    def duration(self) -> float:
        """Seconds from the request to the final action."""
        return float(self.trajectory[-1, 0])

    # -- JSON --------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The record as a JSON-ready dict, in the field order of the format."""
        out: dict[str, Any] = {
            "format": FORMAT,
            "version": VERSION,
            "id": self.id,
            "task": self.task,
            "success": self.success,
            "target": {
                "position": _round(self.target.position),
                "quaternion": _round(self.target.quaternion),
                "symmetry": int(self.target.symmetry),
            },
            "gripper": {
                "position": _round(self.gripper.position),
                "quaternion": _round(self.gripper.quaternion),
                "opening": round(self.gripper.opening, 6),
            },
            "history": _round(self.history),
            "trajectory": _round(self.trajectory),
        }
        if self.sources is not None:
            out["sources"] = list(self.sources)
        if self.meta:
            out["meta"] = dict(self.meta)
        return out

    @classmethod
    def from_dict(cls, obj: Any) -> ControlSequence:
        """Parse and validate one decoded JSON object; raises :class:`DataError` naming the field."""
        if not isinstance(obj, Mapping):
            raise DataError(f"expected a JSON object, got {_show(obj)}")
        unknown = [k for k in obj if k not in FIELDS]
        if unknown:
            raise DataError(f"unknown field; valid fields: {', '.join(FIELDS)}", field=str(unknown[0]))
        missing = [k for k in REQUIRED if k not in obj]
        if missing:
            raise DataError("missing required field", field=missing[0])
        if obj["format"] != FORMAT:
            raise DataError(f"expected {FORMAT!r}, got {_show(obj['format'])}", field="format")
        if obj["version"] != VERSION or isinstance(obj["version"], bool):
            raise DataError(
                f"unknown version {_show(obj['version'])}; this reader knows version {VERSION}", field="version"
            )
        target = _object(obj, "target", ("position", "quaternion", "symmetry"))
        gripper = _object(obj, "gripper", ("position", "quaternion", "opening"))
        return cls(
            id=obj["id"],
            task=obj["task"],
            success=obj["success"],
            target=Target(target["position"], target["quaternion"], target["symmetry"]),
            gripper=Gripper(gripper["position"], gripper["quaternion"], gripper["opening"]),
            history=obj["history"],
            trajectory=obj["trajectory"],
            sources=obj.get("sources"),
            meta=obj.get("meta", {}),
        )


def _object(obj: Mapping[str, Any], name: str, keys: Sequence[str]) -> Mapping[str, Any]:
    value = obj[name]
    if not isinstance(value, Mapping):
        raise DataError(f"expected an object, got {_show(value)}", field=name)
    for k in keys:
        if k not in value:
            raise DataError("missing required field", field=f"{name}.{k}")
    unknown = [k for k in value if k not in keys]
    if unknown:
        raise DataError(f"unknown field; valid fields: {', '.join(keys)}", field=f"{name}.{unknown[0]}")
    return value


def _round(values: FloatArray) -> list[Any]:
    """Values (any shape) rounded to 6 decimals (micrometres, microseconds) as nested lists."""
    out: list[Any] = np.round(values, 6).tolist()
    return out
