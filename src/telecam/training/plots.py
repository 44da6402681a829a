"""The plots a learning tool is expected to write, as PNG and CSV (matplotlib's Agg canvas; no
pyplot, no global state; matplotlib is imported inside the functions).

- :func:`write_training_curves`: the training loss per epoch and, where a split was held out,
  the validation loss and the validation error (degrees), with the kept epoch marked;
- :func:`write_cv_curves`: the same for every fold of every row of a cross-validation;
- :func:`write_evaluation_plots`: the histogram of the prediction errors (degrees, with the
  10/20/30 deg thresholds of Table 1) and the error by task and by phase (box plots);
- :func:`evaluation_labels`: the task and phase of each sequence those errors belong to.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from telecam.data.record import ControlSequence
from telecam.errors import ConfigError
from telecam.training.evaluate import THRESHOLDS_DEG
from telecam.training.loop import EpochRecord

__all__ = [
    "CURVE_COLUMNS",
    "evaluation_labels",
    "write_cv_curves",
    "write_evaluation_plots",
    "write_training_curves",
]

CURVE_COLUMNS = ("epoch", "run", "train_loss", "val_loss", "val_error_deg", "seconds")
"""The columns of ``training_curves.csv`` (an :class:`EpochRecord`'s fields)."""
UNKNOWN = "unknown"
DPI = 110


def _rows(curve: Sequence[EpochRecord | Mapping[str, Any]]) -> list[dict[str, Any]]:
    rows = []
    for i, r in enumerate(curve):
        d = r.to_json() if isinstance(r, EpochRecord) else dict(r)
        missing = [c for c in CURVE_COLUMNS if c not in d and c != "run"]
        if missing:
            raise ConfigError(f"training curve row {i}: missing {missing[0]!r}; a row has {', '.join(CURVE_COLUMNS)}")
        rows.append({c: d.get(c, "train") for c in CURVE_COLUMNS})
    return rows


def _float(v: Any) -> float:
    return float("nan") if v is None else float(v)


def _save(fig: Any, path: Path) -> Path:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    fig.savefig(path, dpi=DPI)
    return path


def write_training_curves(
    curve: Sequence[EpochRecord | Mapping[str, Any]], out_dir: str | Path, best_epoch: int | None = None
) -> tuple[Path, Path]:
    """Write ``training_curves.csv`` and ``training_curves.png`` into ``out_dir`` (made if
    missing; a checkpoint's folder, beside ``model.safetensors``) and return their paths.

    ``curve``: :class:`EpochRecord` s or their JSON (``info.training.curve`` of a checkpoint);
    ``best_epoch``: the kept epoch (1-based), marked when given.
    """
    from matplotlib.figure import Figure

    rows = _rows(curve)
    if not rows:
        raise ConfigError("a training curve needs at least one epoch")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "training_curves.csv"
    with csv_path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=CURVE_COLUMNS)
        writer.writeheader()
        writer.writerows({k: ("" if v is None else v) for k, v in r.items()} for r in rows)
    fig = Figure(figsize=(9.0, 3.4), layout="constrained")
    loss_ax, err_ax = fig.subplots(1, 2)
    for run, style in (("train", "-"), ("refit", "--")):
        part = [r for r in rows if r["run"] == run]
        if not part:
            continue
        ep = [int(r["epoch"]) for r in part]
        loss_ax.plot(ep, [_float(r["train_loss"]) for r in part], style, color="C0", label=f"training ({run})")
        val = [_float(r["val_loss"]) for r in part]
        if any(math.isfinite(v) for v in val):
            loss_ax.plot(ep, val, style, color="C1", label="validation")
            err_ax.plot(ep, [_float(r["val_error_deg"]) for r in part], style, color="C1", label="validation")
    if best_epoch is not None:
        for ax in (loss_ax, err_ax):
            ax.axvline(best_epoch, color="0.5", lw=0.8, ls=":", label=f"kept epoch {best_epoch}")
    loss_ax.set(xlabel="epoch", ylabel="loss (Eq. 5)", title="loss")
    err_ax.set(xlabel="epoch", ylabel="mean angle error (deg)", title="validation error")
    if not err_ax.lines or all(not np.isfinite(line.get_ydata()).any() for line in err_ax.lines):
        err_ax.text(0.5, 0.5, "no held-out split\n(--validation 0.15 draws one)", ha="center", va="center",
                    transform=err_ax.transAxes, color="0.4")  # fmt: skip
    for ax in (loss_ax, err_ax):
        if ax.lines:
            ax.legend(fontsize=8)
    return csv_path, _save(fig, out / "training_curves.png")


def write_cv_curves(
    curves: Mapping[str, Sequence[Sequence[EpochRecord | Mapping[str, Any]]]], out_dir: str | Path
) -> tuple[Path, Path]:
    """Write ``cv_curves.csv`` (a ``row`` and a ``fold`` column before :data:`CURVE_COLUMNS`) and
    ``cv_curves.png`` (one column of panels per row: the loss and the validation error of each
    fold) into ``out_dir``; ``curves`` maps each row of ``telecam cv`` to its folds' curves, in
    fold order (:func:`telecam.training.cv.cross_validate`'s ``curves``)."""
    from matplotlib.figure import Figure

    table = {row: [_rows(c) for c in folds] for row, folds in curves.items()}
    if not table or any(not folds or not all(folds) for folds in table.values()):
        raise ConfigError("cv curves need at least one row with at least one epoch per fold")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path = out / "cv_curves.csv"
    with csv_path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=("row", "fold", *CURVE_COLUMNS))
        writer.writeheader()
        for row, folds in table.items():
            for k, rows in enumerate(folds):
                writer.writerows({"row": row, "fold": k, **{c: ("" if v is None else v) for c, v in r.items()}}
                                 for r in rows)  # fmt: skip
    fig = Figure(figsize=(3.6 * len(table), 5.6), layout="constrained")
    axes = fig.subplots(2, len(table), squeeze=False)
    for j, (row, folds) in enumerate(table.items()):
        loss_ax, err_ax = axes[0, j], axes[1, j]
        for k, rows in enumerate(folds):
            part = [r for r in rows if r["run"] == "train"] or rows
            ep = [int(r["epoch"]) for r in part]
            loss_ax.plot(ep, [_float(r["train_loss"]) for r in part], color=f"C{k % 10}", lw=1, label=f"fold {k}")
            loss_ax.plot(ep, [_float(r["val_loss"]) for r in part], ":", color=f"C{k % 10}", lw=1)
            err_ax.plot(ep, [_float(r["val_error_deg"]) for r in part], color=f"C{k % 10}", lw=1)
        loss_ax.set(title=row, xlabel="epoch", ylabel="loss (solid: training, dotted: validation)")
        err_ax.set(xlabel="epoch", ylabel="validation error (deg)")
        loss_ax.legend(fontsize=7)
    return csv_path, _save(fig, out / "cv_curves.png")


def evaluation_labels(sequences: Sequence[ControlSequence]) -> tuple[list[str], list[str]]:
    """The task and the phase (``meta.phase`` of simulated operators; ``unknown`` elsewhere) of
    each *successful* sequence, in order: the ones :func:`telecam.training.evaluate.evaluate_network`
    gives errors for."""
    ok = [s for s in sequences if s.success]
    return [s.task for s in ok], [str(s.meta.get("phase", UNKNOWN)) for s in ok]


def _boxes(ax: Any, errors: np.ndarray, groups: np.ndarray, title: str) -> None:
    names = sorted(set(groups.tolist()))
    data = [errors[groups == n] for n in names]
    ax.boxplot(data, showmeans=True)
    ax.set_xticks(range(1, len(names) + 1), [f"{n}\n(n={len(d)})" for n, d in zip(names, data, strict=True)],
                  fontsize=8, rotation=30 if len(names) > 3 else 0)  # fmt: skip
    ax.set(ylabel="error (deg)", title=title)


def write_evaluation_plots(
    errors: ArrayLike, tasks: Sequence[str], phases: Sequence[str] | None, out_dir: str | Path
) -> list[Path]:
    """Write ``evaluation.csv`` (one row per error), ``error_histogram.png``, ``error_by_task.png``
    and ``error_by_phase.png`` into ``out_dir``; ``errors`` ``(S,)`` degrees, ``tasks`` and
    ``phases`` (``None``: all unknown) one per error (see :func:`evaluation_labels`)."""
    from matplotlib.figure import Figure

    e = np.asarray(errors, dtype=np.float64).reshape(-1)
    if e.size == 0 or not np.all(np.isfinite(e)):
        raise ConfigError(f"evaluation plots need finite errors (degrees), got {e.size} values")
    phase_list = [UNKNOWN] * e.size if phases is None else [str(p) for p in phases]
    if len(tasks) != e.size or len(phase_list) != e.size:
        raise ConfigError(f"evaluation plots: {e.size} errors but {len(tasks)} tasks and {len(phase_list)} phases")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "evaluation.csv"]
    with paths[0].open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["error_deg", "task", "phase"])
        writer.writerows([round(float(x), 4), t, p] for x, t, p in zip(e, tasks, phase_list, strict=True))
    fig = Figure(figsize=(5.6, 3.4), layout="constrained")
    ax = fig.subplots()
    ax.hist(e, bins=np.arange(0.0, max(10.0, float(e.max())) + 5.0, 5.0).tolist(), color="C0", edgecolor="w")
    for t in THRESHOLDS_DEG:
        ax.axvline(t, color="0.4", lw=0.8, ls=":")
    within = "\n".join(f"within {t}°: {100 * float((e <= t).mean()):.1f} %" for t in THRESHOLDS_DEG)
    ax.text(0.97, 0.95, within, transform=ax.transAxes, ha="right", va="top", fontsize=8,
            bbox={"boxstyle": "round", "fc": "w", "ec": "0.7"})  # fmt: skip
    ax.set(xlabel="angle to the operator's final view (deg)", ylabel="sequences",
           title=f"prediction error: mean {e.mean():.1f}°, n = {e.size}")  # fmt: skip
    paths.append(_save(fig, out / "error_histogram.png"))
    for name, groups in (("task", np.asarray(tasks)), ("phase", np.asarray(phase_list))):
        fig = Figure(figsize=(5.6, 3.4), layout="constrained")
        _boxes(fig.subplots(), e, groups, f"error by {name}")
        paths.append(_save(fig, out / f"error_by_{name}.png"))
    return paths
