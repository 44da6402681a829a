"""The study's figures as PNG files (matplotlib's Agg canvas; no pyplot, no global state).

- :func:`plot_fig7`: the paper's Fig. 7: one panel per measure (success rate, IoU, task,
  camera and manipulation time), one bar per condition, error bars one SD over the trials;
- :func:`plot_fig11`: the paper's Fig. 11: how often each viewpoint (10-degree cells of theta
  and phi, world-aligned about the target) was the view right before the pick and before the
  place, for the predicting condition against ``manual``;
- :func:`plot_boxes`: box plots in the style of Figs. 6, 9 and 10 (one panel per measure, one
  box per condition, optionally in groups such as G_A / G_M, mean (SD) under each box);
- :func:`plot_ranking`: the paper's Fig. 8: how many participants gave each condition each rank.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from telecam.camera.settings import MODE_NAMES
from telecam.study.analysis import visit_map
from telecam.study.measures import FIG7_MEASURES, to_frame
from telecam.study.stats import mean_sd, mean_sd_text

__all__ = ["LABELS", "plot_boxes", "plot_fig7", "plot_fig11", "plot_ranking", "stars"]

LABELS = {
    "success_rate": "success rate (%)",
    "iou": "IoU",
    "task_time": "task time (s)",
    "camera_time": "camera time (s)",
    "manipulation_time": "manipulation time (s)",
}
NAMES = MODE_NAMES
"""The modes' names in the figures (defined in :mod:`telecam.camera.settings`)."""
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


def stars(p: float | None) -> str:
    """The paper's significance marks: ``"**"`` for p < 0.01, ``"*"`` for p < 0.05, else ``""``.

    >>> stars(0.004), stars(0.03), stars(0.2), stars(None)
    ('**', '*', '', '')
    """
    return "" if p is None else "**" if p < 0.01 else "*" if p < 0.05 else ""


def plot_boxes(
    panels: Mapping[str, Mapping[str, Mapping[str, Sequence[float]]]],
    path: str | Path,
    *,
    title: str,
    marks: Mapping[tuple[str, str, str], str] | None = None,
    ylim: tuple[float, float] | None = None,
    columns: int = 5,
) -> Path:
    """Box plots: ``panels[panel][group][condition]`` are the values (one per participant) of one
    box; a panel shows its groups side by side (one group ``""``: no group labels), boxes coloured
    by condition, the mean (SD) under each box, and ``marks[(panel, group, condition)]`` (e.g.
    ``"**"``) above a box. Written to ``path`` (PNG)."""
    names = list(panels)
    cols = max(1, min(columns, len(names)))
    rows = max(1, -(-len(names) // cols))
    fig = Figure(figsize=(2.9 * cols, 3.0 * rows), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False)
    conditions = list(dict.fromkeys(c for g in panels.values() for box in g.values() for c in box))
    for ax, name in zip(axes.flat, names, strict=False):
        pos, data, colours, labels, texts, tops, centres = [], [], [], [], [], [], {}
        x = 0.0
        for g, boxes in panels[name].items():
            first = x
            for c in (c for c in conditions if c in boxes):
                v = np.asarray([b for b in boxes[c] if b is not None and np.isfinite(b)], dtype=float)
                pos.append(x)
                data.append(v)
                colours.append(COLOURS.get(c, "#999999"))
                labels.append(NAMES.get(c, c))
                text = mean_sd_text(*mean_sd(v))
                texts.append("n = 0" if text is None else text.replace(" (", "\n("))
                tops.append((marks or {}).get((name, g, c), ""))
                x += 1.0
            if g:
                centres[g] = (first + x - 1.0) / 2
            x += 0.6
        parts = ax.boxplot(data, positions=pos, widths=0.6, patch_artist=True, showmeans=True,
                           meanprops={"marker": "^", "markerfacecolor": "white", "markersize": 4})  # fmt: skip
        for patch, colour in zip(parts["boxes"], colours, strict=True):
            patch.set_facecolor(colour)
            patch.set_alpha(0.8)
        ax.set_xticks(pos, labels, rotation=30, ha="right", fontsize=7)
        if ylim is not None:
            ax.set_ylim(*ylim)
        low, high = ax.get_ylim()
        ax.set_yticks([t for t in ax.get_yticks() if low <= t <= high])
        band = 0.2 * (high - low)  # below: mean (SD) of each box; above: group names and stars
        ax.set_ylim(low - band, high + (band if centres else band / 2))
        ax.axhline(low, color="#cccccc", linewidth=0.6)
        for xi, text, mark in zip(pos, texts, tops, strict=True):
            ax.text(xi, low - band * 0.95, text, ha="center", va="bottom", fontsize=6)
            if mark:
                ax.text(xi, high, mark, ha="center", va="bottom", fontsize=10, color="#c0392b")
        for g, xc in centres.items():
            ax.text(xc, high + band * 0.95, g, ha="center", va="top", fontsize=8)
        ax.set_title(name, fontsize=9)
    for ax in list(axes.flat)[len(names) :]:
        ax.set_visible(False)
    fig.suptitle(title, fontsize=10)
    return _save(fig, Path(path))


def plot_ranking(counts: Mapping[str, Sequence[int]], path: str | Path) -> Path:
    """Fig. 8: one bar per condition split by rank, ``counts[condition][r - 1]`` participants gave
    it rank ``r`` (1 = best), written to ``path`` (PNG)."""
    names = list(counts)
    k = max((len(v) for v in counts.values()), default=0)
    fig = Figure(figsize=(6.5, 0.6 * max(2, len(names)) + 1.2), layout="constrained")
    ax = fig.subplots()
    left = np.zeros(len(names))
    shades = [str(0.25 + 0.6 * r / max(1, k - 1)) for r in range(k)]
    for r in range(k):
        width = np.array([counts[c][r] if r < len(counts[c]) else 0 for c in names], dtype=float)
        ax.barh(np.arange(len(names)), width, left=left, color=shades[r], edgecolor="white", label=f"rank {r + 1}")
        for y, (w, lft) in enumerate(zip(width, left, strict=True)):
            if w:
                ax.annotate(str(int(w)), (lft + w / 2, y), ha="center", va="center", fontsize=8,
                            color="white" if r < k / 2 else "black")  # fmt: skip
        left += width
    ax.set_yticks(np.arange(len(names)), [NAMES.get(c, c) for c in names], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("participants", fontsize=8)
    ax.legend(fontsize=7, ncols=max(1, k), loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
    fig.suptitle("Preference ranking (1 = most preferred)", fontsize=10)
    return _save(fig, Path(path))
