"""Readable tables of evaluation results, in the layout of the paper's Table 1."""

from __future__ import annotations

from collections.abc import Mapping

__all__ = ["LABELS", "format_table"]

LABELS = {
    "regression": "Regression", "contrastive-0s": "Contrastive-0s", "contrastive-2s": "Contrastive-2s",
    "paper": "Paper's inputs", "oracle": "Oracle (ceiling)",
}  # fmt: skip


def format_table(rows: Mapping[str, Mapping[str, float | int]]) -> str:
    """A text table: method, mean (SD) error, the within-threshold rates, n.

    >>> print(format_table({"regression": {"mean_deg": 19.8, "sd_deg": 11.3, "within_10": 22.8,
    ...     "within_20": 55.7, "within_30": 65.4, "n": 400}}))
    Method            Mean (SD) error (deg)   <=10 deg   <=20 deg   <=30 deg      n
    Regression        19.8 (11.3)                22.8%      55.7%      65.4%    400
    """
    lines = [
        f"{'Method':<17} {'Mean (SD) error (deg)':<22} {'<=10 deg':>9}  {'<=20 deg':>9}  {'<=30 deg':>9}  {'n':>5}"
    ]
    for key, r in rows.items():
        name = LABELS.get(key, key)
        err = f"{r['mean_deg']:.1f} ({r['sd_deg']:.1f})"
        rates = "  ".join(f"{r[f'within_{t}']:>8.1f}%" for t in (10, 20, 30))
        lines.append(f"{name:<17} {err:<22} {rates}  {r['n']:>5}")
    return "\n".join(lines)
