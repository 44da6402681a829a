"""The statistics on hand-made tables, against the formulas worked by hand (and statsmodels' power)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats
from statsmodels.stats.power import TTestPower

from telecam.study.measures import condition_summary
from telecam.study.stats import group_test, mean_sd, mean_sd_text, paired_tests, rm_anova

# 6 participants x 3 conditions, made up by hand
TABLE = pd.DataFrame(
    {"auto": [10.0, 12.0, 9.0, 14.0, 11.0, 13.0], "manual": [14.0, 15.0, 12.0, 18.0, 13.0, 17.0],
     "random": [11.0, 14.0, 9.5, 15.0, 12.5, 12.0]},
    index=[f"P{i}" for i in range(1, 7)],
)  # fmt: skip


def test_rm_anova_is_the_two_way_decomposition_by_hand() -> None:
    r = rm_anova(TABLE)
    assert (r["df_num"], r["df_den"], r["n"]) == (2.0, 10.0, 6)
    # by hand: F = MS_conditions / MS_error of the two-way decomposition without interaction
    y = TABLE.to_numpy()
    n, k = y.shape
    ss_c = n * ((y.mean(0) - y.mean()) ** 2).sum()
    ss_s = k * ((y.mean(1) - y.mean()) ** 2).sum()
    ss_e = ((y - y.mean()) ** 2).sum() - ss_c - ss_s
    f = (ss_c / (k - 1)) / (ss_e / ((k - 1) * (n - 1)))
    assert r["F"] == pytest.approx(f, rel=1e-6)
    assert r["p"] == pytest.approx(stats.f.sf(f, k - 1, (k - 1) * (n - 1)), rel=1e-6)  # the F distribution's tail
    assert r["eta_p2"] == pytest.approx(ss_c / (ss_c + ss_e), rel=1e-5)


def test_paired_tests_are_scipy_with_bonferroni_and_statsmodels_power() -> None:
    r = paired_tests(TABLE, "auto")
    assert list(r) == ["auto vs manual", "auto vs random"]
    for other in ("manual", "random"):
        got = r[f"auto vs {other}"]
        d = (TABLE["auto"] - TABLE[other]).to_numpy()  # by hand: t = mean / (sd / sqrt(n)), 5 degrees of freedom
        t = d.mean() / (d.std(ddof=1) / np.sqrt(len(d)))
        assert got["t"] == pytest.approx(t, rel=1e-6)
        assert got["p"] == pytest.approx(2 * stats.t.sf(abs(t), len(d) - 1), rel=1e-6)
        assert got["p_bonferroni"] == pytest.approx(min(1.0, 2 * got["p"]), rel=1e-9)
        dz = d.mean() / d.std(ddof=1)
        assert got["dz"] == pytest.approx(dz, rel=1e-6)
        assert got["power"] == pytest.approx(TTestPower().power(abs(dz), 6, 0.05), abs=1e-4)
        assert got["mean_reference"] == pytest.approx(TABLE["auto"].mean())
        assert got["other"] == other
    # the differences auto - manual are -4 -3 -3 -4 -2 -4: mean -10/3, SD sqrt(2/3), so t = -10 and dz = -5/sqrt(1.5)
    assert r["auto vs manual"]["t"] == pytest.approx(-10.0) and r["auto vs manual"]["dz"] == pytest.approx(
        -5 / 1.5**0.5
    )
    assert r["auto vs manual"]["power"] > r["auto vs random"]["power"]
    assert r["auto vs manual"]["n_for_power"] <= 6 < r["auto vs random"]["n_for_power"]


def test_degenerate_tables_give_notes_not_numbers() -> None:
    flat = pd.DataFrame({"auto": [100.0] * 4, "manual": [100.0] * 4})
    assert rm_anova(flat)["F"] is None and "variance" in rm_anova(flat)["note"]
    r = paired_tests(flat, "auto")["auto vs manual"]
    assert r["p"] is None and r["p_bonferroni"] is None and "note" in r
    assert rm_anova(flat.iloc[:1])["note"].startswith("needs")
    # one testable comparison and one that is not: Bonferroni over the testable one only
    mixed = pd.DataFrame({"auto": [1.0, 2.0, 4.0], "manual": [1.0, 2.0, 4.0], "random": [2.0, 2.5, 3.0]})
    m = paired_tests(mixed, "auto")
    assert m["auto vs manual"]["p"] is None
    assert m["auto vs random"]["p_bonferroni"] == pytest.approx(stats.ttest_rel(mixed["auto"], mixed["random"]).pvalue)


def test_group_test_is_welch() -> None:
    a, b = [0.9, 0.85, 0.7, 0.95], [0.2, 0.5, 0.4]
    ref = stats.ttest_ind(a, b, equal_var=False)
    r = group_test(a, b)
    assert r["t"] == pytest.approx(ref.statistic, rel=1e-6) and r["p"] == pytest.approx(ref.pvalue, rel=1e-6)
    assert group_test([1.0], b)["p"] is None
    rng = np.random.default_rng(0)
    assert group_test(rng.normal(size=30), rng.normal(size=30) + 3)["p"] < 1e-6


def test_power_of_very_large_effects_is_finite() -> None:
    table = pd.DataFrame({"auto": np.arange(24.0) + 10.0, "manual": np.arange(24.0) + 12.0 + np.tile([0.0, 1.5], 12)})
    r = paired_tests(table, "auto")["auto vs manual"]
    assert abs(r["dz"]) > 2.0 and r["power"] == pytest.approx(1.0, abs=1e-6)


def test_mean_and_sd_of_one_value_leave_the_sd_undefined() -> None:
    assert mean_sd([2.0, 4.0, float("nan"), None]) == (3.0, pytest.approx(2**0.5))
    assert mean_sd([2.0]) == (2.0, None) and mean_sd([]) == (None, None)
    assert mean_sd_text(*mean_sd([2.0])) == "2.00 (-)"
    one = condition_summary([{"participant": "P1", "condition": "auto", "success": True, "task_time": 9.5}])
    assert one["auto"]["task_time"] == 9.5 and one["auto"]["task_time_sd"] is None
