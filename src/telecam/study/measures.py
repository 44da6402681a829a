"""Per-trial and per-condition measures (paper Sec. 4.1, Fig. 7, Tables 3 and 4).

The analysis works on a *plain table*: one row per trial, a mapping of column names to
numbers, strings, booleans or ``None`` (``TRIAL_COLUMNS`` lists the columns the simulator
writes). Only ``participant``, ``condition`` and the measures analysed are required, so the
same code analyses a study run with people, its rows read from a database.

- ``success``: the trial's final action succeeded (placement IoU > 0.3; a failed pick fails a
  place task); ``pick_success``: the cube was held off the table (:mod:`telecam.sim.grasp`);
  ``dropped``: it left the closed fingers (a failed pick, or after the hold a failed trial);
  ``iou``: the placement's IoU (0 after a failed pick or a drop, ``None`` in the pick task);
- ``task_time``, ``camera_time``, ``manipulation_time`` (= task - camera), ``pick_time`` (until
  the pick was decided), ``place_time``: seconds (the simulator's clock);
- ``t_auto``, ``t_manual``, ``r_auto`` (``t_auto / (t_auto + t_manual)``), ``mpai`` (the mean
  manual share per camera movement), ``movement_time``, ``movement_manual`` (per movement, s):
  from the camera mode's log (Table 4);
- ``pick_theta``, ``pick_phi``, ``place_theta``, ``place_phi``: the camera's view about the target
  (degrees, world-aligned) at the final actions, for Fig. 11.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from telecam.errors import DataError
from telecam.study.stats import mean_sd

if TYPE_CHECKING:  # the analysis below needs neither the simulator nor the camera modes
    from telecam.camera.log import CameraSummary
    from telecam.sim.workplace import Workplace
    from telecam.study.design import TrialSpec

__all__ = [
    "FIG7_MEASURES",
    "TRIAL_COLUMNS",
    "assist_groups",
    "condition_summary",
    "participant_means",
    "to_frame",
    "trial_row",
]

FIG7_MEASURES = ("success_rate", "iou", "task_time", "camera_time", "manipulation_time")
"""The measures of Fig. 7 (``success_rate`` is the mean of ``success``, in percent)."""
TRIAL_COLUMNS = (
    "participant", "style", "session", "condition", "order", "task", "trial", "success", "pick_success", "dropped",
    "iou", "task_time", "camera_time", "manipulation_time", "pick_time", "place_time", "timed_out", "t_auto",
    "t_manual", "r_auto", "mpai", "movements", "movement_time", "movement_manual", "requests", "flights", "overrides",
    "stuck", "gave_up", "pick_theta", "pick_phi", "place_theta", "place_phi", "start_theta", "start_phi", "layout_seed",
)  # fmt: skip
"""The columns of a simulated trial's row."""


def _r(x: float | None, digits: int = 4) -> float | None:
    return None if x is None else round(float(x), digits)


def trial_row(
    wp: Workplace,
    spec: TrialSpec,
    mode: str,
    finals: Mapping[str, tuple[float, tuple[float, float]]],
    camera: CameraSummary,
    counts: Mapping[str, int],
    *,
    timed_out: bool,
) -> dict[str, Any]:
    """The row of one finished trial (see the module docstring for the columns)."""
    trial = wp.trial
    place_task = wp.spec.kind == "place"
    iou = (trial.iou if trial.iou is not None else 0.0) if place_task else None
    pick_t = finals["pick"][0] if "pick" in finals else None
    place_t = finals["place"][0] - pick_t if "place" in finals and pick_t is not None else None
    moves = camera.movements
    row: dict[str, Any] = {
        "condition": mode,
        "task": spec.task,
        "trial": spec.repeat,
        "success": bool(trial.success and not timed_out),
        "pick_success": trial.pick_success,
        "dropped": trial.dropped,
        "iou": _r(iou),
        "task_time": _r(trial.task_time, 3),
        "camera_time": _r(trial.camera_time, 3),
        "manipulation_time": _r(trial.manipulation_time, 3),
        "pick_time": _r(pick_t, 3),
        "place_time": _r(place_t, 3),
        "timed_out": bool(timed_out),
        "t_auto": _r(camera.t_auto, 3),
        "t_manual": _r(camera.t_manual, 3),
        "r_auto": _r(camera.r_auto),
        "mpai": _r(camera.mpai),
        "movements": len(moves),
        "movement_time": _r(float(np.mean([m.total for m in moves])), 3) if moves else None,
        "movement_manual": _r(float(np.mean([m.t_manual for m in moves])), 3) if moves else None,
        **{k: int(v) for k, v in counts.items()},
    }
    for action in ("pick", "place"):
        view = finals[action][1] if action in finals else (None, None)
        row[f"{action}_theta"], row[f"{action}_phi"] = _r(view[0], 2), _r(view[1], 2)
    start = spec.view.degrees if spec.view is not None else (None, None)
    row["start_theta"], row["start_phi"] = _r(start[0], 2), _r(start[1], 2)
    row["layout_seed"] = spec.layout_seed
    return row


def to_frame(rows: Iterable[Mapping[str, Any]] | pd.DataFrame, required: Sequence[str] = ()) -> pd.DataFrame:
    """The table as a DataFrame, with ``success_rate`` (percent) added from ``success``; a
    :class:`DataError` names a missing column.

    >>> to_frame([{"participant": "P1", "condition": "auto", "success": True}])["success_rate"].tolist()
    [100.0]
    """
    frame = rows.copy() if isinstance(rows, pd.DataFrame) else pd.DataFrame(list(rows))
    for col in ("participant", "condition", *required):
        if col not in frame.columns and not (col == "success_rate" and "success" in frame.columns):
            raise DataError(f"the trial table has no column {col!r}; it has: {', '.join(map(str, frame.columns))}")
    if "success" in frame.columns:
        frame["success_rate"] = frame["success"].astype(float) * 100.0
    frame["participant"] = frame["participant"].astype(str)
    frame["condition"] = frame["condition"].astype(str)
    return frame


def condition_summary(
    rows: Iterable[Mapping[str, Any]] | pd.DataFrame,
    conditions: Sequence[str] | None = None,
    measures: Sequence[str] = FIG7_MEASURES,
) -> dict[str, dict[str, Any]]:
    """Per condition: the mean of each measure over its trials, its SD (``<measure>_sd``) and
    ``n``, the number of trials (Fig. 7: rates in percent, times in seconds).

    >>> s = condition_summary([{"participant": "P1", "condition": "auto", "success": True, "task_time": 10.0},
    ...                        {"participant": "P2", "condition": "auto", "success": False, "task_time": 20.0}],
    ...                       measures=("success_rate", "task_time"))
    >>> s["auto"]["success_rate"], s["auto"]["task_time"], s["auto"]["n"]
    (50.0, 15.0, 2)
    """
    frame = to_frame(rows)
    names = list(conditions) if conditions is not None else sorted(frame["condition"].unique())
    out: dict[str, dict[str, Any]] = {}
    for c in names:
        part = frame[frame["condition"] == c]
        entry: dict[str, Any] = {}
        for m in measures:
            entry[m], entry[f"{m}_sd"] = mean_sd(part[m], 4) if m in part.columns else (None, None)
        entry["n"] = len(part)
        entry["participants"] = int(part["participant"].nunique())
        out[c] = entry
    return out


def participant_means(frame: pd.DataFrame, measure: str, conditions: Sequence[str]) -> pd.DataFrame:
    """Participants x conditions: each participant's mean ``measure`` per condition; participants
    missing any condition (or with no value in one) are dropped."""
    data = frame[frame["condition"].isin(conditions)].copy()
    data[measure] = pd.to_numeric(data[measure], errors="coerce")
    table = data.pivot_table(index="participant", columns="condition", values=measure, aggfunc="mean")
    table = table.reindex(columns=list(conditions))
    return table.dropna()


def assist_groups(frame: pd.DataFrame, condition: str = "assist") -> dict[str, Any]:
    """The participants' r_Auto in ``condition`` (their automatic share of all their camera
    time there) and the split at its median: G_A (r_Auto >= median) and G_M (below)."""
    part = frame[frame["condition"] == condition]
    if part.empty or "t_auto" not in part.columns or "t_manual" not in part.columns:
        return {}
    sums = part.groupby("participant")[["t_auto", "t_manual"]].sum(min_count=1)
    total = sums["t_auto"] + sums["t_manual"]
    r = (sums["t_auto"] / total.where(total > 0)).dropna()
    if r.empty:
        return {}
    median = float(r.median())
    ga = sorted(r[r >= median].index)
    gm = sorted(r[r < median].index)
    return {
        "r_auto": {k: round(float(v), 4) for k, v in r.items()},
        "median": round(median, 4),
        "G_A": ga,
        "G_M": gm,
    }
