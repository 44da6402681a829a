"""The paper's statistics (Sec. 4.2, 4.4), from statsmodels and scipy.

All functions take a *participant table*: participants x conditions, each cell one
participant's mean of a measure in one condition (:func:`telecam.study.measures.participant_means`).

- :func:`rm_anova`: one-way repeated-measures ANOVA over the conditions (``AnovaRM``), with the
  partial eta squared ``F df1 / (F df1 + df2)``;
- :func:`paired_tests`: paired t-tests (``scipy.stats.ttest_rel``) of a reference condition
  against each other one, p values Bonferroni-corrected (``multipletests``), with the effect size
  ``d_z`` (mean / SD of the differences) and the post hoc power of each test at ``alpha`` and
  the participants needed for a power of 0.8 (``TTestPower``; for effects so large that its
  noncentral t returns NaN, the normal limit, ``NormalIndPower`` with ``ratio=0``);
- :func:`group_test`: two independent groups (Welch's t-test), as for G_A against G_M;
- :func:`mean_sd`: the mean and SD of some values (every summary's ``M (SD)``; the SD of one
  value is undefined, ``None``), and :func:`mean_sd_text` its ``"M (SD)"`` cell.

A test that the data cannot support (fewer than 2 participants, no variance) gives ``None``
figures and a ``note`` instead of a number.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import ArrayLike
from scipy import stats
from statsmodels.stats.anova import AnovaRM
from statsmodels.stats.multitest import multipletests
from statsmodels.stats.power import NormalIndPower, TTestPower

__all__ = ["ALPHA", "TARGET_POWER", "group_test", "mean_sd", "mean_sd_text", "paired_tests", "rm_anova"]

ALPHA = 0.05
TARGET_POWER = 0.8


def _num(x: Any, digits: int = 7) -> float | None:
    """``x`` as a float with ``digits`` significant digits, or ``None`` when not finite."""
    try:
        v = float(x)
    except (TypeError, ValueError):
        return None
    return float(f"{v:.{digits}g}") if math.isfinite(v) else None


def mean_sd(values: ArrayLike | pd.Series, digits: int | None = None) -> tuple[float | None, float | None]:
    """The mean and the sample SD (``ddof=1``) of the finite numbers among ``values`` (other
    entries dropped), rounded to ``digits`` decimals when given: ``(None, None)`` when there are
    none; the SD is ``None`` (undefined, not 0) when there is one.

    >>> mean_sd([1.0, 2.0, None, "x"]), mean_sd([3.0]), mean_sd([])
    ((1.5, 0.7071067811865476), (3.0, None), (None, None))
    >>> mean_sd(pd.Series([1.0, 2.0, 4.0]), digits=2)
    (2.33, 1.53)
    """
    v = pd.to_numeric(pd.Series(values, dtype=object) if not isinstance(values, pd.Series) else values, errors="coerce")
    v = v[np.isfinite(v.astype(float))]
    if v.empty:
        return None, None
    mean, sd = float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else None
    if digits is None:
        return mean, sd
    return round(mean, digits), None if sd is None else round(sd, digits)


def mean_sd_text(mean: float | None, sd: float | None, digits: int = 2) -> str | None:
    """A table cell ``"M (SD)"`` with ``digits`` decimals, ``"M (-)"`` when the SD is undefined,
    ``None`` when there is no mean.

    >>> mean_sd_text(*mean_sd([1.0, 2.0])), mean_sd_text(*mean_sd([1.0])), mean_sd_text(None, None)
    ('1.50 (0.71)', '1.00 (-)', None)
    """
    if mean is None:
        return None
    return f"{mean:.{digits}f} ({'-' if sd is None else f'{sd:.{digits}f}'})"


def rm_anova(table: pd.DataFrame) -> dict[str, Any]:
    """One-way repeated-measures ANOVA of ``table`` (participants x conditions).

    >>> t = pd.DataFrame({"a": [1.0, 2.0, 3.0, 4.0], "b": [2.0, 2.5, 4.5, 5.0]}, index=list("pqrs"))
    >>> r = rm_anova(t)
    >>> r["df_num"], r["df_den"], bool(np.isclose(r["F"], stats.ttest_rel(t["a"], t["b"]).statistic ** 2))
    (1.0, 3.0, True)
    """
    n, k = table.shape
    out: dict[str, Any] = {"F": None, "df_num": None, "df_den": None, "p": None, "eta_p2": None, "n": int(n)}
    if n < 2 or k < 2:
        return {**out, "note": "needs at least 2 participants and 2 conditions"}
    values = table.to_numpy(dtype=np.float64)
    residual = values - values.mean(axis=1, keepdims=True) - values.mean(axis=0, keepdims=True) + values.mean()
    if not np.any(np.abs(residual) > 1e-12):
        return {**out, "note": "no within-participant variance left (the conditions do not vary or vary identically)"}
    long = (
        table.rename_axis("participant")
        .reset_index()
        .melt(id_vars="participant", var_name="condition", value_name="value")
    )
    long["participant"] = long["participant"].astype(str)
    long["condition"] = long["condition"].astype(str)
    row = AnovaRM(long, "value", "participant", within=["condition"]).fit().anova_table.iloc[0]
    f, df1, df2 = float(row["F Value"]), float(row["Num DF"]), float(row["Den DF"])
    eta = f * df1 / (f * df1 + df2) if math.isfinite(f) else None
    return {**out, "F": _num(f), "df_num": df1, "df_den": df2, "p": _num(row["Pr > F"]), "eta_p2": _num(eta)}


def _power(dz: float | None, n: int, alpha: float) -> tuple[float | None, float | None]:
    """Post hoc power of a two-sided paired test of effect ``dz`` with ``n`` pairs, and the
    pairs needed for :data:`TARGET_POWER`."""
    if dz is None or dz == 0.0 or n < 2:
        return None, None
    analysis = TTestPower()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        power = float(analysis.power(effect_size=abs(dz), nobs=n, alpha=alpha))
    if not math.isfinite(power):  # the noncentral t fails for very large effects: its normal limit
        power = float(NormalIndPower().power(effect_size=abs(dz), nobs1=n, alpha=alpha, ratio=0))
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            needed = analysis.solve_power(effect_size=abs(dz), alpha=alpha, power=TARGET_POWER)
    except (ValueError, RuntimeError):  # pragma: no cover - solver failure on extreme effects
        needed = None
    needed_f = _num(needed)
    return _num(power), (None if needed_f is None else float(math.ceil(needed_f)))


def paired_tests(
    table: pd.DataFrame, reference: str, others: Sequence[str] | None = None, *, alpha: float = ALPHA
) -> dict[str, dict[str, Any]]:
    """Paired t-tests of ``reference`` against each of ``others`` (default: every other column),
    keyed ``"<reference> vs <other>"``, each entry naming its ``other`` condition; p values
    Bonferroni-corrected over the tests.

    >>> t = pd.DataFrame({"auto": [1.0, 2.0, 3.0, 4.0], "manual": [2.0, 2.5, 4.5, 5.0]})
    >>> r = paired_tests(t, "auto")["auto vs manual"]
    >>> bool(np.isclose(r["p"], stats.ttest_rel(t["auto"], t["manual"]).pvalue)), r["p_bonferroni"] == r["p"]
    (True, True)
    >>> r["other"]
    'manual'
    """
    rest = [c for c in (others if others is not None else table.columns) if c != reference]
    results: dict[str, dict[str, Any]] = {}
    raw: list[float] = []
    for other in rest:
        a, b = table[reference].to_numpy(float), table[other].to_numpy(float)
        diff = a - b
        n = len(diff)
        entry: dict[str, Any] = {"other": str(other), "n": n, "mean_reference": _num(a.mean()) if n else None}
        entry["mean_other"] = _num(b.mean()) if n else None
        mean_diff, sd = mean_sd(diff)
        if mean_diff is None or sd is None or sd == 0.0:
            entry.update(t=None, p=None, dz=None, power=None, n_for_power=None)
            entry["note"] = "needs at least 2 participants with differences that vary"
        else:
            res = stats.ttest_rel(a, b)
            dz = mean_diff / sd
            power, needed = _power(dz, n, alpha)
            entry.update(t=_num(res.statistic), p=_num(res.pvalue), dz=_num(dz), power=power, n_for_power=needed)
            raw.append(float(res.pvalue))
        results[f"{reference} vs {other}"] = entry
    if raw:
        adjusted = iter(multipletests(raw, alpha=alpha, method="bonferroni")[1])
        for entry in results.values():
            entry["p_bonferroni"] = _num(next(adjusted)) if entry["p"] is not None else None
    else:
        for entry in results.values():
            entry["p_bonferroni"] = None
    return results


def group_test(a: ArrayLike, b: ArrayLike) -> dict[str, Any]:
    """Welch's t-test of two independent groups (e.g. the r_Auto of G_A against G_M).

    >>> r = group_test([0.9, 0.8, 0.85], [0.2, 0.3, 0.4])
    >>> bool(np.isclose(r["p"], stats.ttest_ind([0.9, 0.8, 0.85], [0.2, 0.3, 0.4], equal_var=False).pvalue))
    True
    """
    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    out: dict[str, Any] = {"n_a": len(x), "n_b": len(y), "t": None, "p": None}
    if len(x) < 2 or len(y) < 2 or (x.std() == 0 and y.std() == 0):
        return {**out, "note": "needs 2 or more varying values in each group"}
    res = stats.ttest_ind(x, y, equal_var=False)
    return {**out, "t": _num(res.statistic), "p": _num(res.pvalue)}
