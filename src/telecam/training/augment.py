"""Requests along the flight: more training states from the camera trajectories operators flew.

A record holds one request (the state at ``t = 0``) and the flight that answered it, ``tau_0 ..
tau_K``. Had the operator asked from a view ``tau_j`` on the way, in the same manipulation state,
the view they wanted was still ``tau_K``: they flew through ``tau_j`` and did not stop there.
So each flight also answers requests from views along it, with the rest of the flight
(``tau_j .. tau_K``) as their trajectory: positives near ``tau_K`` and seen negatives on the
remaining path for a success, every candidate negative for a failure (Eqs. 2-3, unchanged).

These derived requests are training data only. They are taken at evenly spread shares
``k / (n + 1)``, ``k = 1 .. n``, of the flight's angular length about the target up to where it
enters ``D_T`` of the final view for good (the approach and the hold after it ask for nothing),
each at the first row at or past its share; never from a flight shorter than
:data:`MIN_FLIGHT_DEG`. Held-out and test sequences are always the recorded requests alone
(:class:`~telecam.training.dataset.TrainingSet` keeps each derived row's origin).

An approximation: a derived request keeps the gripper's history as recorded at ``t = 0``
(during a flight the gripper mostly waits; the recorded window is what the operator had
just done).
"""

from __future__ import annotations

import numpy as np

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError
from telecam.geometry.distance import angle_between
from telecam.geometry.spherical import rad
from telecam.training.labels import D_T_DEG

__all__ = ["MIN_FLIGHT_DEG", "requests_along"]

MIN_FLIGHT_DEG = 15.0
"""Flights shorter than this (degrees of arc) give no derived requests."""


def requests_along(seq: ControlSequence, n: int) -> list[ControlSequence]:
    """Up to ``n`` requests derived from ``seq``'s flight (see the module docstring), each with id
    ``"<id>@<k>"``, the rest of the flight as its trajectory (times from 0, and the rest of the
    rows' sources) and everything else as recorded.

    >>> from telecam.data import ControlSequence, Gripper, Target
    >>> q, target = [1.0, 0.0, 0.0, 0.0], np.array([0.3, 0.2, 0.0])
    >>> a = np.radians([0, 7, 14, 21, 28, 35, 42, 49, 57, 60])  # azimuths about the target; D_T of the end at 49
    >>> arc = [[0.1 * i, *(target + 0.6 * np.array([np.cos(x), np.sin(x), 0.0]))] for i, x in enumerate(a)]
    >>> seq = ControlSequence("s", "pick", True, Target(target, q, 1), Gripper(target + [0, 0, 0.1], q, 0.08), [], arc)
    >>> [(r.id, len(r.trajectory), float(r.trajectory[0, 0])) for r in requests_along(seq, 2)]
    [('s@1', 7, 0.0), ('s@2', 5, 0.0)]
    >>> requests_along(seq, -1)
    Traceback (most recent call last):
    ...
    telecam.errors.ConfigError: requests along the flight: n must be an integer >= 0, got -1
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ConfigError(f"requests along the flight: n must be an integer >= 0, got {n!r}")
    n = int(n)
    traj = seq.trajectory
    if n == 0 or len(traj) < 3:
        return []
    off = seq.camera_offsets
    cum = np.concatenate([[0.0], np.cumsum(angle_between(off[1:], off[:-1]))])  # arc length along the flight
    outside = np.flatnonzero(angle_between(off, off[-1]) > rad(D_T_DEG))  # rows farther than D_T from the end
    if cum[-1] < rad(MIN_FLIGHT_DEG) or not len(outside):
        return []
    usable = cum[outside[-1]]  # the arc before the flight enters D_T of the final view for good
    out: list[ControlSequence] = []
    last = 0
    for k in range(1, n + 1):
        j = int(np.searchsorted(cum, k / (n + 1) * usable))
        if j <= last or j > outside[-1]:
            continue
        last = j
        rest = traj[j:].copy()
        rest[:, 0] -= rest[0, 0]
        sources = None if seq.sources is None else seq.sources[j:]
        out.append(ControlSequence(f"{seq.id}@{k}", seq.task, seq.success, seq.target, seq.gripper, seq.history,
                                   rest, sources, seq.meta))  # fmt: skip
    return out
