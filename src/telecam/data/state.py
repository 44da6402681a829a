"""The manipulation state ``s`` at a view request (paper Sec. 3.2.1), and the one way a
finished attempt becomes a telecam-sequence record."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.data.record import ControlSequence, Gripper, Target
from telecam.errors import DataError

__all__ = ["ManipulationState", "record_attempt"]


@dataclass(frozen=True, eq=False)
class ManipulationState:
    """What the model is given when the operator asks for a view (world frame).

    ``camera``: the current camera position ``v_cur``, shape ``(3,)``, metres.
    ``history``: gripper poses before the request, ``(H, 8)`` rows
    ``[t, x, y, z, qw, qx, qy, qz]`` with ``t <= 0``.
    """

    task: Literal["pick", "place"]
    target: Target
    gripper: Gripper
    history: NDArray[np.float64]
    camera: NDArray[np.float64]

    def __post_init__(self) -> None:
        cam = np.asarray(self.camera, dtype=np.float64)
        if cam.shape != (3,) or not np.all(np.isfinite(cam)):
            raise DataError(f"expected 3 finite numbers, got {self.camera!r}", field="camera")
        object.__setattr__(self, "camera", cam)
        object.__setattr__(self, "history", np.asarray(self.history, dtype=np.float64).reshape(-1, 8))

    @property
    def view_offset(self) -> NDArray[np.float64]:
        """``v_cur`` relative to the target, shape ``(3,)``, metres."""
        return self.camera - self.target.position

    @classmethod
    def of(cls, seq: ControlSequence) -> ManipulationState:
        """The state a recorded sequence started from."""
        return cls(seq.task, seq.target, seq.gripper, seq.history, seq.trajectory[0, 1:])


def record_attempt(
    state: ManipulationState,
    trajectory: ArrayLike,
    *,
    success: bool,
    id: str,
    sources: Sequence[str] | None = None,
    meta: Mapping[str, Any] | None = None,
) -> ControlSequence:
    """A validated record of one attempt: ``state`` at the request, the camera
    ``trajectory`` ``(K + 1, 4)`` rows ``[t, x, y, z]`` (row 0 the current view at
    ``t = 0``), and the outcome of the final action.

    Every writer of the format (simulated operators, the simulator, the station)
    goes through here, so that every record is checked the same way.
    """
    traj = np.asarray(trajectory, dtype=np.float64)
    return ControlSequence(
        id=id,
        task=state.task,
        success=bool(success),
        target=state.target,
        gripper=state.gripper,
        history=state.history,
        trajectory=traj,
        sources=tuple(sources) if sources is not None else None,
        meta=dict(meta or {}),
    )
