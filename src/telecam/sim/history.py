"""A ring buffer of gripper poses sampled at a fixed rate of simulated time."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError

__all__ = ["PoseHistory"]


class PoseHistory:
    """The last ``length - 1`` gripper poses sampled every ``period`` physics steps, plus now.

    Call :meth:`due` after every physics step and :meth:`record` when it says so.

    Poses are ``(7,)`` rows ``[x, y, z, qw, qx, qy, qz]``. :meth:`window` gives the rows of the
    manipulation state: ``(length, 8)`` rows ``[t, x, y, z, qw, qx, qy, qz]`` with ``t`` in
    seconds relative to now, increasing, the last row the current pose at ``t = 0``.

    >>> h = PoseHistory(length=3, period=2, timestep=0.5)
    >>> h.reset(0, [0, 0, 0, 1, 0, 0, 0])
    >>> for step in range(1, 5):
    ...     if h.due(step):
    ...         h.record(step, [step, 0, 0, 1, 0, 0, 0])
    >>> h.window(5, [5, 0, 0, 1, 0, 0, 0])[:, :2].tolist()
    [[-1.5, 2.0], [-0.5, 4.0], [0.0, 5.0]]
    """

    def __init__(self, length: int, period: int, timestep: float) -> None:
        if length < 2 or period < 1 or not timestep > 0:
            raise ConfigError(
                f"pose history needs length >= 2, period >= 1, timestep > 0; got {length}, {period}, {timestep}"
            )
        self.length = length
        self.period = period
        self.timestep = timestep
        # one sample more than a window needs: the newest may be the sample of now
        self._steps = np.zeros(length, dtype=np.int64)
        self._poses = np.zeros((length, 7))
        self._next = 0

    def reset(self, step: int, pose: ArrayLike) -> None:
        """Fill the buffer as if the gripper had rested at ``pose`` before ``step``."""
        last = step // self.period * self.period
        self._steps[:] = last - self.period * np.arange(self.length - 1, -1, -1)
        self._poses[:] = np.asarray(pose, dtype=np.float64)
        self._next = 0

    def due(self, step: int) -> bool:
        """Whether ``step`` falls on the sampling grid (then :meth:`record` the pose of that step)."""
        return step % self.period == 0

    def record(self, step: int, pose: ArrayLike) -> None:
        """Store the ``pose`` of physics ``step``, overwriting the oldest sample."""
        self._steps[self._next] = step
        self._poses[self._next] = pose
        self._next = (self._next + 1) % self.length

    def window(self, step: int, pose: ArrayLike) -> NDArray[np.float64]:
        """The ``(length, 8)`` rows of the state at ``step`` with the current ``pose``."""
        order = np.roll(np.arange(self.length), -self._next)
        before = order[self._steps[order] < step][-(self.length - 1) :]
        out = np.empty((self.length, 8))
        out[:-1, 0] = (self._steps[before] - step) * self.timestep
        out[:-1, 1:] = self._poses[before]
        out[-1, 0] = 0.0
        out[-1, 1:] = np.asarray(pose, dtype=np.float64)
        return out
