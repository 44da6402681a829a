"""The picture of one request (matplotlib's Agg canvas; no pyplot, no global state).

The sphere around the target seen from straight above in Lambert's equal-area projection
(:func:`telecam.explain.scores.equal_area`: equal areas of the sphere stay equal, rings of
constant theta are circles, phi is the angle from +x towards +y). The feasible candidates'
scores are the heat map (from 0 to the state's best score); marked on it: the current view (a
white circle), the camera's flown path (a dotted line), the operator's final view (a black
cross), the chosen view (a red star, the argmax refined off the grid) and the alternatives (numbered diamonds).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from telecam.explain.scores import Explanation, equal_area

__all__ = ["MARKS", "explanation_figure", "plot_explanation"]

MARKS = ("current", "final", "chosen", "alternatives")
"""The labels of the marked views (the lines' labels in the figure)."""
DPI = 110
RINGS_DEG = (30, 45, 60, 75, 90)


def _xy(theta: Any, phi: Any) -> np.ndarray:
    return equal_area(np.atleast_1d(theta), np.atleast_1d(phi))


def explanation_figure(expl: Explanation) -> Any:
    """The :class:`matplotlib.figure.Figure` of ``expl`` (not saved; see :func:`plot_explanation`)."""
    from matplotlib.figure import Figure
    from matplotlib.tri import Triangulation

    fig = Figure(figsize=(6.4, 5.6), layout="constrained")
    ax = fig.subplots()
    xy = _xy(expl.theta, expl.phi)
    tri = Triangulation(xy[:, 0], xy[:, 1])
    ends = xy[tri.triangles]  # (T, 3, 2): drop the triangles that bridge the region's gaps (its hull)
    edges = np.linalg.norm(ends - np.roll(ends, 1, axis=1), axis=2).max(axis=1)
    tri.set_mask(edges > 2.5 * np.median(edges))
    top = max(0.05, float(expl.scores.max()))  # the colours span this state's scores: a low-scoring state shows too
    heat = ax.tricontourf(tri, expl.scores, levels=np.linspace(0.0, top, 21), cmap="viridis", vmin=0.0, vmax=top)
    ax.scatter(xy[:, 0], xy[:, 1], s=3, c="k", alpha=0.25, linewidths=0)
    fig.colorbar(heat, ax=ax, shrink=0.8, format="%.2f", label="score (the model's p of a good view)")
    path = _xy(expl.path[:, 0], expl.path[:, 1])
    shown = np.vstack([xy, path])
    lo, hi = shown.min(axis=0) - 0.2, shown.max(axis=0) + 0.2
    a = np.linspace(0.0, 2.0 * np.pi, 721)
    edge = float(np.degrees(expl.phi.min())) - 7.0
    for ring in RINGS_DEG:
        r = 2.0 * np.sin(np.radians(ring) / 2.0)
        ax.plot(r * np.cos(a), r * np.sin(a), color="0.75", lw=0.6, zorder=1)
        ax.annotate(f"θ {ring}°", (r * np.cos(np.radians(edge)), r * np.sin(np.radians(edge))), fontsize=7,
                    color="0.4", ha="center", va="center")  # fmt: skip
    outer = float(np.hypot(*shown.T).max()) + 0.07
    for az in range(-180, 180, 15):
        c, s = np.cos(np.radians(az)), np.sin(np.radians(az))
        ax.plot([0, 1.45 * c], [0, 1.45 * s], color="0.85", lw=0.5, zorder=1)
        ax.annotate(f"φ {az}°", (outer * c, outer * s), fontsize=7, color="0.4", ha="center", va="center")
    ax.plot(path[:, 0], path[:, 1], ":", color="#ff4fb0", lw=1.8, label="camera path (operator)", zorder=3)
    cur = path[0]
    ax.plot(*cur, "o", ms=9, mfc="w", mec="k", label="current", zorder=4)
    fin = path[-1]
    ax.plot(*fin, "X", ms=11, mfc="k", mec="w", label="final", zorder=5)
    if expl.alternatives:
        alt = xy[list(expl.alternatives)]
        ax.plot(alt[:, 0], alt[:, 1], "D", ms=7, mfc="orange", mec="k", ls="none", label="alternatives", zorder=5)
        for k, (x, y) in enumerate(alt, start=2):
            ax.annotate(str(k), (x, y), xytext=(6, 4), textcoords="offset points", fontsize=8, color="k",
                        bbox={"boxstyle": "round,pad=0.15", "fc": "w", "ec": "none", "alpha": 0.8})  # fmt: skip
    ch = _xy(*expl.view)[0]
    ax.plot(*ch, "*", ms=17, mfc="red", mec="w", label="chosen", zorder=6)
    ax.set_aspect("equal")
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_axis_off()
    fig.legend(loc="outside lower center", ncols=5, fontsize=8, frameon=False)
    ax.set_title(
        f"{expl.record_id} ({expl.task}): chosen {expl.scores[expl.chosen]:.2f}, "
        f"{expl.error_deg:.1f}° from the operator's final view",
        fontsize=9,
    )
    return fig


def plot_explanation(expl: Explanation, path: str | Path) -> Path:
    """Write the picture of ``expl`` to ``path`` (PNG; its folder is made); returns the path."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    out = Path(path)
    fig = explanation_figure(expl)
    FigureCanvasAgg(fig)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=DPI)
    return out
