"""The mode structure of simulated demonstrations: what separates a scorer's argmax from regression.

Take two good views ``2a`` apart, of which the operator takes the leading one with
probability ``p``. The argmax of a calibrated scorer predicts the leading mode and errs
``(1 - p) 2a`` on average; the optimum of a ``1 - cos`` regression, the normalised
probability-weighted mean direction, lies between the modes and errs about ``2p(1 - p) 2a``.
Regression's penalty, about ``(1 - p)(2p - 1) 2a``, vanishes for a sure choice (``p = 1``) and
for a coin flip (``p = 1/2``) and is largest, ``2a / 8``, at ``p = 3/4``: it grows with the
number of modes, their spread, and a choice that the inputs make likely but not sure.

:func:`mode_structure` measures this per phase from the records' ``meta`` alone (the modes and
the operator's choice probabilities, never the trajectory), as expectations over the choice
without the settling noise; ``python -m telecam.operators.structure FILE.jsonl`` prints it.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from telecam.data.record import ControlSequence
from telecam.geometry.distance import angle_between
from telecam.geometry.spherical import deg, unit
from telecam.operators.oracle import mode_directions, operator_modes
from telecam.operators.scenario import PHASES

__all__ = ["expected_errors", "format_structure", "main", "mode_structure"]

SURE = 0.95
"""A leading mode at least this likely counts as a sure choice."""


def expected_errors(modes: np.ndarray) -> tuple[float, float, float]:
    """For modes ``(M, 3)`` rows ``[theta_deg, phi_deg, probability]``: the expected error
    (degrees, over the choice, no noise) of the leading mode and of the probability-weighted
    mean direction, and the largest angle between two modes.

    >>> a, m, s = expected_errors(np.array([[60.0, 0.0, 0.75], [60.0, 80.0, 0.25]]))
    >>> round(s, 1), round(a, 1), round(m, 1), m > a
    (67.7, 16.9, 24.6, True)
    """
    dirs, p = mode_directions(modes)
    lead, mean = dirs[int(np.argmax(p))], unit(p @ dirs)  # what oracle_view and mean_view predict
    argmax_err = float(deg(angle_between(dirs, lead[None, :])) @ p)
    mean_err = float(deg(angle_between(dirs, mean[None, :])) @ p)
    spread = float(deg(angle_between(dirs[:, None, :], dirs[None, :, :])).max())
    return argmax_err, mean_err, spread


def mode_structure(seqs: Iterable[ControlSequence]) -> dict[str, dict[str, Any]]:
    """Per phase (and ``"all"``), over the successful sequences: ``n``, ``share`` (of all, %),
    ``modes`` (mean number of feasible modes), ``sure`` (% with a leading mode of at least
    :data:`SURE`), ``p_lead`` (mean probability of the leading mode), ``spread_deg`` (mean
    largest angle between two modes, over the multi-modal ones), ``argmax_deg`` and ``mean_deg``
    (expected errors of the leading mode and of the mean direction, see :func:`expected_errors`)
    and ``penalty_deg`` (their difference)."""
    rows: dict[str, list[tuple[float, ...]]] = {}
    for s in seqs:
        if not s.success:
            continue
        modes = operator_modes(s)
        a, m, spread = expected_errors(modes)
        p_lead = float(mode_directions(modes)[1].max())
        rows.setdefault(str(s.meta.get("phase")), []).append((len(modes), p_lead, spread, a, m))
    total = sum(len(r) for r in rows.values())
    order = [p for p in PHASES if p in rows] + sorted(set(rows) - set(PHASES))
    out = {name: _summary(rows[name], total) for name in order}
    if rows:
        out["all"] = _summary([r for name in order for r in rows[name]], total)
    return out


def _summary(rows: Sequence[tuple[float, ...]], total: int) -> dict[str, Any]:
    a = np.asarray(rows, dtype=np.float64)
    multi = a[:, 0] > 1
    return {
        "n": len(a),
        "share": round(100.0 * len(a) / total, 1),
        "modes": round(float(a[:, 0].mean()), 2),
        "sure": round(100.0 * float((a[:, 1] >= SURE).mean()), 1),
        "p_lead": round(float(a[:, 1].mean()), 3),
        "spread_deg": round(float(a[multi, 2].mean()), 1) if multi.any() else 0.0,
        "argmax_deg": round(float(a[:, 3].mean()), 2),
        "mean_deg": round(float(a[:, 4].mean()), 2),
        "penalty_deg": round(float((a[:, 4] - a[:, 3]).mean()), 2),
    }


def format_structure(table: dict[str, dict[str, Any]]) -> str:
    """The table of :func:`mode_structure` as aligned text, one row per phase."""
    head = f"{'phase':<9} {'n':>5} {'share':>6} {'modes':>6} {'sure':>6} {'p_lead':>7} {'spread':>7} "
    head += f"{'argmax':>7} {'mean':>6} {'penalty':>8}"
    lines = [head]
    for name, r in table.items():
        lines.append(
            f"{name:<9} {r['n']:>5} {r['share']:>5.1f}% {r['modes']:>6.2f} {r['sure']:>5.1f}% {r['p_lead']:>7.3f} "
            f"{r['spread_deg']:>7.1f} {r['argmax_deg']:>7.2f} {r['mean_deg']:>6.2f} {r['penalty_deg']:>8.2f}"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m telecam.operators.structure FILE.jsonl [...]``: print the table per file."""
    from telecam.data.jsonl import read_sequences

    parser = argparse.ArgumentParser(prog="python -m telecam.operators.structure", description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+", metavar="FILE.jsonl", help="records written by telecam generate")
    args = parser.parse_args(argv)
    for path in args.files:
        print(f"{path} (angles in degrees; expected over the operator's choice, without the noise)")
        print(format_structure(mode_structure(read_sequences(path).sequences)))
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
