"""A Rerun recording (``.rrd``, ``rerun-sdk``, the ``rerun`` extra) of one or more attempts.

Per attempt, under ``attempts/<id>/`` in the world frame (metres, z up): the target, the
gripper's history and its pose at the request, the camera's flown path, and on the timeline
``t`` (seconds from the request) the camera's position and, at each trajectory row, the model's
score of every feasible candidate for a request from there (the candidates drawn as points on
the sphere of radius r about the target, coloured by score) with the chosen view and the best
score as a scalar. Where a record has the operator's recorded video (:mod:`telecam.data.video`),
its frames go to ``attempts/<id>/video`` (the JPEGs as they were shown) on the same timeline, each
at its time from the request, with the gripper's position at that frame.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.data.video import read_jpegs, recorded_video
from telecam.errors import ConfigError
from telecam.model.predictor import ViewpointPredictor

__all__ = ["SCORE_PALETTE", "score_colours", "write_recording"]

SCORE_PALETTE = ((40, 20, 110), (30, 160, 120), (250, 230, 30))
"""The score colours at 0, 0.5 and 1 (RGB), linear between them (the station's panel uses them too)."""


def score_colours(scores: np.ndarray) -> np.ndarray:
    """RGB ``uint8`` ``(N, 3)`` of scores in ``[0, 1]``: dark blue (0) through green to yellow (1).

    >>> score_colours(np.array([0.0, 1.0])).tolist()
    [[40, 20, 110], [250, 230, 30]]
    """
    s = np.clip(np.asarray(scores, dtype=np.float64), 0.0, 1.0)[:, None]
    low, mid, high = (np.array(c) for c in SCORE_PALETTE)
    out = np.where(s < 0.5, low + (mid - low) * (2 * s), mid + (high - mid) * (2 * s - 1))
    return np.round(out).astype(np.uint8)


def write_recording(
    predictor: ViewpointPredictor,
    sequences: Sequence[ControlSequence],
    path: str | Path,
    *,
    every: int = 1,
    videos: str | Path | None = None,
) -> Path:
    """Write the recording of ``sequences`` to ``path`` (``.rrd``); the scores are drawn at every
    ``every``-th trajectory row (1: each); ``videos``: the folder the records' video paths start
    from (``None``: no video). Needs ``rerun-sdk`` (``pip install -e '.[rerun]'``)."""
    try:
        import rerun as rr
    except ImportError:
        raise ConfigError("--rerun needs rerun-sdk: .venv/bin/pip install -e '.[rerun]'") from None
    if every < 1:
        raise ConfigError(f"every must be >= 1, got {every}")
    if not sequences:
        raise ConfigError("a recording needs at least one record")
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("telecam-explain")
    rec.save(out)
    radius = predictor.config.region.radius
    dirs = predictor.candidates.directions
    for seq in sequences:
        _log_attempt(rr, rec, predictor, seq, dirs, radius, every)
        if videos is not None:
            _log_video(rr, rec, seq, videos)
    rec.flush()
    rec.disconnect()
    return out


def _log_attempt(
    rr: Any, rec: Any, predictor: ViewpointPredictor, seq: ControlSequence, dirs: np.ndarray, radius: float, every: int
) -> None:
    base = f"attempts/{seq.id}"
    target = seq.target.position
    rec.log(f"{base}/target", rr.Points3D([target], radii=0.015, colors=[[220, 40, 40]], labels=[seq.task]),
            static=True)  # fmt: skip
    gripper = [*seq.history[:, 1:4].tolist(), seq.gripper.position.tolist()]
    rec.log(f"{base}/gripper/path", rr.LineStrips3D([gripper], colors=[[200, 200, 200]]), static=True)
    rec.log(f"{base}/gripper/pose", rr.Points3D([seq.gripper.position], radii=0.012, colors=[[240, 240, 240]]),
            static=True)  # fmt: skip
    rec.log(f"{base}/camera/path", rr.LineStrips3D([seq.trajectory[:, 1:]], colors=[[255, 255, 255]]), static=True)
    rec.log(f"{base}/camera/final", rr.Points3D([seq.trajectory[-1, 1:]], radii=0.02, colors=[[0, 0, 0]]), static=True)
    for k, row in enumerate(seq.trajectory):
        rec.set_time("t", duration=float(row[0]))
        rec.log(f"{base}/camera/position", rr.Points3D([row[1:]], radii=0.02, colors=[[255, 255, 255]]))
        if k % every and k != len(seq.trajectory) - 1:
            continue
        state = ManipulationState(seq.task, seq.target, seq.gripper, seq.history, row[1:])
        scores = np.asarray(predictor.scores(state), dtype=np.float64)
        best = int(np.argmax(scores))
        points = target + radius * dirs
        rec.log(f"{base}/scores", rr.Points3D(points, radii=0.006, colors=score_colours(scores)))
        rec.log(f"{base}/chosen", rr.Points3D([points[best]], radii=0.02, colors=[[255, 0, 0]]))
        rec.log(f"{base}/best_score", rr.Scalars(float(scores[best])))


def _log_video(rr: Any, rec: Any, seq: ControlSequence, root: str | Path) -> None:
    """The operator's frames of ``seq`` (if recorded) on the timeline ``t``, as shown."""
    video = recorded_video(seq, root)
    if video is None:
        return
    base = f"attempts/{seq.id}"
    grip = video.table.array("gripper")
    for t, (_, jpeg), g in zip(video.table.t, read_jpegs(video.path), grip, strict=True):
        rec.set_time("t", duration=float(t))
        rec.log(f"{base}/video", rr.EncodedImage(contents=jpeg, media_type="image/jpeg"))
        rec.log(f"{base}/gripper/position", rr.Points3D([g[:3]], radii=0.012, colors=[[240, 240, 240]]))
