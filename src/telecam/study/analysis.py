"""The analysis of a study from its plain per-trial table: what the report and ``--json`` show.

:func:`analyze` takes rows (mappings, or a DataFrame; see :mod:`telecam.study.measures`) and
returns one JSON-ready dict:

- ``modes``: per condition the Fig. 7 measures (mean, ``*_sd``, ``n`` trials), rates in
  percent, times in seconds; ``by_task``: the same per task;
- ``tests``: per measure the one-way RM-ANOVA over the conditions and the paired t-tests of the
  reference condition (``auto``, else ``assist``) against each other one, Bonferroni-corrected,
  with post hoc power (:mod:`telecam.study.stats`);
- ``assist`` (when the table has it): each participant's r_Auto, the median split into G_A and
  G_M with the test between them, Table 3 (pick/place/total time, assist against manual, per
  group) and Table 4 (camera time per trial and per camera movement, 1 - r_Auto, MPaI);
- ``visits``: how much the views right before the final actions agree between the predicting
  condition and ``manual`` (Fig. 11): histogram intersection over 10-degree cells.

Nothing here touches the simulator: a table of trials run with people analyses the same way.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.study.measures import FIG7_MEASURES, assist_groups, condition_summary, participant_means, to_frame
from telecam.study.stats import group_test, mean_sd, paired_tests, rm_anova

__all__ = ["VISIT_BIN_DEG", "analyze", "reference_condition", "visit_map"]

VISIT_BIN_DEG = 10.0
"""Cell size (degrees) of the viewpoint-visit maps."""
TABLE3_MEASURES = ("pick_time", "place_time", "task_time")
TABLE4_TRIAL = ("camera_total", "t_manual", "manual_share")
TABLE4_MOVEMENT = ("movement_time", "movement_manual", "mpai")


def reference_condition(conditions: Sequence[str]) -> str:
    """The condition the others are tested against: ``auto``, else ``assist``, else the first."""
    for c in ("auto", "assist"):
        if c in conditions:
            return c
    return conditions[0]


def _ordered_conditions(frame: pd.DataFrame) -> list[str]:
    known = ["manual", "random", "dynamic", "auto", "assist"]
    present = list(dict.fromkeys(frame["condition"]))
    return [c for c in known if c in present] + sorted(c for c in present if c not in known)


def visit_map(
    frame: pd.DataFrame, condition: str, action: str, region: FeasibleRegion = DEFAULT_REGION
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The share of ``condition``'s ``action`` (``pick``/``place``) final views in each cell:
    ``(theta cells, phi cells)`` summing to 1 (zeros without views), and the cell edges (degrees)."""
    t_edges = np.arange(region.theta_min, region.theta_max + VISIT_BIN_DEG, VISIT_BIN_DEG)
    p_edges = np.arange(region.phi_min, region.phi_max + VISIT_BIN_DEG, VISIT_BIN_DEG)
    cols = (f"{action}_theta", f"{action}_phi")
    part = frame[frame["condition"] == condition]
    if not set(cols) <= set(part.columns):
        return np.zeros((len(t_edges) - 1, len(p_edges) - 1)), t_edges, p_edges
    views = part[list(cols)].apply(pd.to_numeric, errors="coerce").dropna().to_numpy()
    theta = np.clip(views[:, 0], t_edges[0], t_edges[-1] - 1e-9) if len(views) else views[:, 0]
    phi = np.clip(views[:, 1], p_edges[0], p_edges[-1] - 1e-9) if len(views) else views[:, 1]
    counts, _, _ = np.histogram2d(theta, phi, bins=[t_edges, p_edges])
    total = counts.sum()
    return (counts / total if total else counts), t_edges, p_edges


def _visits(frame: pd.DataFrame, predicted: str) -> dict[str, Any]:
    out: dict[str, Any] = {"predicted": predicted, "manual": "manual", "bin_deg": VISIT_BIN_DEG}
    for action in ("pick", "place"):
        p, _, _ = visit_map(frame, predicted, action)
        m, _, _ = visit_map(frame, "manual", action)
        if p.sum() and m.sum():
            out[f"{action}_intersection"] = round(float(np.minimum(p, m).sum()), 4)
    return out


def _assist(frame: pd.DataFrame, condition: str = "assist", baseline: str = "manual") -> dict[str, Any]:
    groups = assist_groups(frame, condition)
    if not groups:
        return {}
    r = groups["r_auto"]
    members = {"All": sorted(r), "G_A": groups["G_A"], "G_M": groups["G_M"]}
    out: dict[str, Any] = {
        **groups,
        "group_test": group_test([r[p] for p in groups["G_A"]], [r[p] for p in groups["G_M"]]),
    }
    trials = frame[frame["condition"] == condition].copy()
    trials["camera_total"] = pd.to_numeric(trials["t_auto"]) + pd.to_numeric(trials["t_manual"])
    trials["manual_share"] = 1.0 - pd.to_numeric(trials["r_auto"], errors="coerce")
    table4, table3 = {}, {}
    for name, ids in members.items():
        part = trials[trials["participant"].isin(ids)]
        table4[name] = {
            m: dict(zip(("mean", "sd"), mean_sd(part[m], 4), strict=True))
            for m in (*TABLE4_TRIAL, *TABLE4_MOVEMENT)
            if m in part.columns
        }
        if baseline not in set(frame["condition"]):
            continue
        sub = frame[frame["participant"].isin(ids)]
        entry = {}
        for m in TABLE3_MEASURES:
            if m not in sub.columns:
                continue
            pm = participant_means(sub, m, [condition, baseline])
            test = paired_tests(pm, condition, [baseline])[f"{condition} vs {baseline}"]
            a, b = test["mean_reference"], test["mean_other"]
            rel = round((b - a) / b, 4) if a is not None and b else None
            entry[m] = {condition: a, baseline: b, "reduction": rel, "p": test["p"]}
        table3[name] = entry
    out["table4"] = table4
    if table3:
        out["table3"] = table3
    return out


def analyze(
    rows: Iterable[Mapping[str, Any]] | pd.DataFrame,
    *,
    conditions: Sequence[str] | None = None,
    reference: str | None = None,
    measures: Sequence[str] = FIG7_MEASURES,
) -> dict[str, Any]:
    """The study's results from its trial table (see the module docstring)."""
    frame = to_frame(rows)
    if "session" in frame.columns:
        frame = frame[frame["session"].fillna("study") == "study"]
    conds = list(conditions) if conditions is not None else _ordered_conditions(frame)
    ref = reference if reference is not None else reference_condition(conds)
    present = [m for m in measures if m in frame.columns]
    out: dict[str, Any] = {
        "conditions": conds,
        "reference": ref,
        "participants": int(frame["participant"].nunique()),
        "trials": len(frame),
        "modes": condition_summary(frame, conds, present),
    }
    if "task" in frame.columns:
        out["by_task"] = {
            t: condition_summary(frame[frame["task"] == t], conds, present) for t in sorted(set(frame["task"]))
        }
    tests: dict[str, Any] = {}
    for m in present:
        pm = participant_means(frame, m, conds)
        tests[m] = {"anova": rm_anova(pm), "pairs": paired_tests(pm, ref, conds)}
    out["tests"] = tests
    if "assist" in conds and "t_auto" in frame.columns:
        out["assist"] = _assist(frame)
    predicted = "auto" if "auto" in conds else "assist" if "assist" in conds else None
    if predicted is not None and "manual" in conds:
        out["visits"] = _visits(frame, predicted)
    return out
