"""One telecam-sequence v1 record as the frames of one LeRobot episode (numpy only).

A record holds the state at a view request and the camera's path from there to the final
action, one row per camera sample. Each trajectory row becomes one frame:

- ``observation.state`` ``(F, 14)`` float32: the gripper's pose at the request (position,
  quaternion w, x, y, z, metres) and its opening (metres), then the camera's position (metres,
  world) and its viewpoint about the target (theta, phi in degrees, r in metres; the
  convention of :mod:`telecam.geometry.spherical`). The record keeps the gripper's pose at the
  request only, so the gripper part is the same on every frame of an episode.
- ``action`` ``(F, 5)`` float32: the camera position commanded next (the following row; the
  last row's own), who moved it there (1 manual, 0 auto, -1 not recorded), and the final
  action (1 on the last frame: the gripper closes for ``pick``, opens for ``place``). The records
  keep no gripper commands, so the action holds none; an export with the operator's video adds
  them from its frame table (:func:`action_names`, :mod:`telecam.export.video`).
- ``next.done`` (the last frame) and ``next.success`` (the last frame of a successful attempt).

The gripper's history before the request (its ``t <= 0`` rows) has no camera samples and is
not a frame; it stays in the JSONL record.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from telecam.data.record import ControlSequence
from telecam.data.video import COMMAND_NAMES
from telecam.errors import DataError
from telecam.geometry.spherical import directions_to_spherical

__all__ = [
    "ACTION_NAMES",
    "COMMAND_ACTION_NAMES",
    "STATE_NAMES",
    "TASK_TEXT",
    "EpisodeFrames",
    "action_names",
    "episode_frames",
    "frame_rate",
]

STATE_NAMES = (
    "gripper.x", "gripper.y", "gripper.z", "gripper.qw", "gripper.qx", "gripper.qy", "gripper.qz",
    "gripper.opening", "camera.x", "camera.y", "camera.z", "camera.theta_deg", "camera.phi_deg", "camera.r",
)  # fmt: skip
"""The columns of ``observation.state``."""
ACTION_NAMES = ("camera.x", "camera.y", "camera.z", "camera.manual", "final_action")
"""The columns of ``action``."""
COMMAND_ACTION_NAMES = tuple(f"command.{name}" for name in COMMAND_NAMES)
"""The columns ``action`` adds in an export with video: the operator's held inputs at the next
frame (:data:`telecam.data.video.COMMAND_NAMES`: the gripper's move right, up, back in the viewing
frame of the trigger, its yaw, the camera's trackpad right, up; fractions of full input in [-1, 1])."""


def action_names(video: bool) -> tuple[str, ...]:
    """The columns of ``action``: with the operator's commands in an export with video.

    >>> len(action_names(False)), action_names(True)[-1]
    (5, 'command.camera.up')
    """
    return ACTION_NAMES + COMMAND_ACTION_NAMES if video else ACTION_NAMES


TASK_TEXT = {
    "pick": "Pick up the cube the camera looks at.",
    "place": "Place the held cube on the target the camera looks at.",
}
"""The task of each record, as the text LeRobot keeps in ``meta/tasks.parquet``."""


@dataclass(frozen=True, eq=False)
class EpisodeFrames:
    """The frames of one episode: ``timestamp`` ``(F,)`` seconds from the request, ``state``
    ``(F, 14)`` and ``action`` ``(F, 5)`` float32, ``done`` and ``success`` ``(F,)`` bool."""

    record_id: str
    task: str
    timestamp: NDArray[np.float32]
    state: NDArray[np.float32]
    action: NDArray[np.float32]
    done: NDArray[np.bool_]
    success: NDArray[np.bool_]

    def __post_init__(self) -> None:
        n = len(self.timestamp)
        if n < 1:
            raise DataError("an episode needs at least one frame", where=self.record_id)
        width = self.action.shape[1] if self.action.ndim == 2 else -1
        if width not in (len(action_names(False)), len(action_names(True))):
            raise DataError(f"action has shape {self.action.shape}, expected (F, 5) or (F, 11)", where=self.record_id)
        shapes = {"state": (n, len(STATE_NAMES)), "action": (n, width), "done": (n,), "success": (n,)}
        for name, shape in shapes.items():
            if getattr(self, name).shape != shape:
                raise DataError(f"{name} has shape {getattr(self, name).shape}, expected {shape}", where=self.record_id)

    def __len__(self) -> int:
        return len(self.timestamp)


def episode_frames(seq: ControlSequence) -> EpisodeFrames:
    """The frames of ``seq``, one per trajectory row (see the module's docstring).

    >>> from telecam.operators import generate
    >>> ep = episode_frames(generate(1, seed=0)[0])
    >>> ep.state.shape[1], ep.action.shape[1], bool(ep.done[-1]), int(ep.done.sum())
    (14, 5, True, 1)
    """
    traj = seq.trajectory
    n = len(traj)
    g = seq.gripper
    gripper = np.concatenate([g.position, g.quaternion, [g.opening]])
    offsets = seq.camera_offsets
    radius = np.linalg.norm(offsets, axis=1)
    theta, phi, _ = directions_to_spherical(offsets / radius[:, None])
    state = np.empty((n, len(STATE_NAMES)), dtype=np.float64)
    state[:, :8] = gripper
    state[:, 8:11] = traj[:, 1:]
    state[:, 11] = np.degrees(theta)
    state[:, 12] = np.degrees(phi)
    state[:, 13] = radius
    nxt = np.minimum(np.arange(n) + 1, n - 1)
    if seq.sources is None:
        manual = np.full(n, -1.0)
    else:
        manual = np.array([1.0 if s == "manual" else 0.0 for s in seq.sources])[nxt]
    action = np.empty((n, len(ACTION_NAMES)), dtype=np.float64)
    action[:, 0:3] = traj[nxt, 1:]
    action[:, 3] = manual
    action[:, 4] = 0.0
    action[-1, 4] = 1.0
    done = np.zeros(n, dtype=np.bool_)
    done[-1] = True
    return EpisodeFrames(
        record_id=seq.id,
        task=TASK_TEXT[seq.task],
        timestamp=traj[:, 0].astype(np.float32),
        state=state.astype(np.float32),
        action=action.astype(np.float32),
        done=done,
        success=done & bool(seq.success),
    )


def frame_rate(sequences: list[ControlSequence]) -> int:
    """The frames per second LeRobot's ``info.json`` declares: the median rate of the records'
    trajectory rows, rounded, at least 1 (a record's own ``timestamp`` stays exact).

    >>> from telecam.operators import generate
    >>> frame_rate(generate(3, seed=0)) >= 1
    True
    """
    steps = [np.diff(s.trajectory[:, 0]) for s in sequences if len(s.trajectory) > 1]
    dt = np.concatenate(steps) if steps else np.zeros(0)
    dt = dt[dt > 0]
    if dt.size == 0:
        return 1
    return max(1, round(1.0 / float(np.median(dt))))
