"""The study's figures as PNG files (matplotlib's Agg canvas; no pyplot, no global state).

- :func:`plot_fig7`: the paper's Fig. 7: one panel per measure (success rate, IoU, task,
  camera and manipulation time), one bar per condition, error bars one SD over the trials;
- :func:`plot_fig11`: the paper's Fig. 11: how often each viewpoint (10-degree cells of theta
  and phi, world-aligned about the target) was the view right before the pick and before the
  place, for the predicting condition against ``manual``.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from telecam.study.analysis import visit_map
from telecam.study.measures import FIG7_MEASURES, to_frame

__all__ = ["LABELS", "plot_fig7", "plot_fig11"]

LABELS = {
    "success_rate": "success rate (%)",
    "iou": "IoU",
    "task_time": "task time (s)",
    "camera_time": "camera time (s)",
    "manipulation_time": "manipulation time (s)",
}
NAMES = {"manual": "Manu-Cam", "random": "Rand-Cam", "dynamic": "Dyna-Cam", "auto": "Auto-Cam", "assist": "Assist-Cam"}
COLOURS = {"manual": "#4c72b0", "random": "#8c8c8c", "dynamic": "#dd8452", "auto": "#55a868", "assist": "#8172b3"}
DPI = 110


def _save(fig: Figure, path: Path) -> Path:
    FigureCanvasAgg(fig)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI)
    return path


def plot_fig7(
    modes: Mapping[str, Mapping[str, Any]], path: str | Path, measures: Sequence[str] = FIG7_MEASURES
) -> Path:
    """Bars of each measure per condition (``modes`` as in ``analyze(...)["modes"]``) with SD
    error bars, written to ``path`` (PNG)."""
    names = list(modes)
    shown = [m for m in measures if any(modes[c].get(m) is not None for c in names)]
    fig = Figure(figsize=(2.6 * max(1, len(shown)), 3.4), layout="constrained")
    axes = fig.subplots(1, max(1, len(shown)), squeeze=False)[0]
    x = np.arange(len(names))
    for ax, m in zip(axes, shown, strict=False):
        mean = np.array([np.nan if modes[c].get(m) is None else modes[c][m] for c in names], dtype=float)
        sd = np.array([np.nan if modes[c].get(f"{m}_sd") is None else modes[c][f"{m}_sd"] for c in names], dtype=float)
        ax.bar(x, mean, yerr=np.nan_to_num(sd), capsize=3, color=[COLOURS.get(c, "#999999") for c in names])
        ax.set_xticks(x, [NAMES.get(c, c) for c in names], rotation=30, ha="right", fontsize=8)
        ax.set_title(LABELS.get(m, m), fontsize=9)
        for xi, (mu, s) in enumerate(zip(mean, sd, strict=True)):
            if np.isfinite(mu):
                text = f"{mu:.2f}" if m == "iou" else f"{mu:.1f}"
                ax.annotate(f"{text}\n({s:.2f})" if np.isfinite(s) else text, (xi, 0), xytext=(0, 2),
                            textcoords="offset points", ha="center", va="bottom", fontsize=6)  # fmt: skip
        if m == "success_rate":
            ax.set_ylim(0, 105)
        if m == "iou":
            ax.set_ylim(0, 1.05)
    fig.suptitle("Trial measures per camera mode (mean, error bars 1 SD over trials)", fontsize=10)
    return _save(fig, Path(path))


def plot_fig11(
    rows: Iterable[Mapping[str, Any]] | pd.DataFrame, path: str | Path, predicted: str, manual: str = "manual"
) -> Path:
    """Maps of the views right before the pick and the place: ``predicted`` against ``manual``."""
    frame = to_frame(rows)
    fig = Figure(figsize=(9.0, 6.0), layout="constrained")
    axes = fig.subplots(2, 2, squeeze=False)
    image = None
    for i, action in enumerate(("pick", "place")):
        for j, cond in enumerate((predicted, manual)):
            share, t_edges, p_edges = visit_map(frame, cond, action)
            ax = axes[i][j]
            image = ax.imshow(
                share, origin="upper", cmap="viridis", vmin=0.0, aspect="auto",
                extent=(p_edges[0], p_edges[-1], t_edges[-1], t_edges[0]),
            )  # fmt: skip
            n = (
                int(frame[(frame["condition"] == cond)][f"{action}_theta"].notna().sum())
                if f"{action}_theta" in frame
                else 0
            )
            ax.set_title(f"{NAMES.get(cond, cond)}: before the {action} (n = {n})", fontsize=9)
            ax.set_xlabel("phi (deg)", fontsize=8)
            ax.set_ylabel("theta (deg)", fontsize=8)
    if image is not None:
        fig.colorbar(image, ax=[a for row in axes for a in row], shrink=0.8, label="share of final views")
    fig.suptitle("Viewpoints right before the final action (world-aligned about the target)", fontsize=10)
    return _save(fig, Path(path))
