"""``analyze_study`` and ``telecam report`` on small stored studies, against figures computed here by hand."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy import stats

from telecam.cli import main
from telecam.lab.analysis import analyze_study
from telecam.lab.plan import Step, StudyPlan, make_plan
from telecam.lab.questionnaires import CONTROL, TLX, condition_questionnaire
from telecam.lab.report import write_study_report
from telecam.lab.store import StudyStore

from .conftest import walk

MODES = ("manual", "random", "dynamic", "auto")
REVERSED = {"goal_2", "contribution_1", "contribution_3"}  # Table 2's "–" statements
SCALES = {"goal_understanding": ["goal_1", "goal_2", "goal_3"], "fluency": ["fluency_1", "fluency_2"],
          "robot_contribution": ["contribution_1", "contribution_2", "contribution_3", "contribution_4"],
          "ease_of_use": ["ease_1", "ease_2", "ease_3"]}  # fmt: skip
RANKINGS = {"P1": ["auto", "manual", "random", "dynamic"], "P2": ["auto", "dynamic", "manual", "random"],
            "P3": ["manual", "auto", "random", "dynamic"]}  # fmt: skip
AGES = {"P1": 23, "P2": 31, "P3": 40}
KEYS = [i.key for i in (*TLX.items, *CONTROL.items)]


def answer(pid: str, cond: str, item: str) -> int:
    """A hand-made answer 1..7 that varies with participant, condition and item."""
    p, c = int(pid[1:]), MODES.index(cond) if cond in MODES else 3 + ("assist", "manual").index(cond)
    k = KEYS.index(item)
    return 1 + (3 * p + 5 * c + 2 * k + p * c * (k % 3)) % 7


def score(pid: str, cond: str, scale: str) -> float:
    """The scale score by hand: the mean of the items, reversed ones as 8 - answer."""
    values = [8 - answer(pid, cond, k) if k in REVERSED else answer(pid, cond, k) for k in SCALES[scale]]
    return sum(values) / len(values)


def _answers(plan: StudyPlan, step: Step) -> dict[str, Any]:
    if step.kind == "demographics":
        return {"age": AGES.get(plan.participant, 30), "gender": "female" if plan.number % 2 else "male"}
    if step.kind == "ranking":
        return {"ranking": RANKINGS[plan.participant]}
    q = condition_questionnaire(plan.design, str(step.condition), str(step.questionnaire))
    return {i.key: answer(plan.participant, str(step.condition), i.key) for i in q.items}


R_AUTO = {"P1": 0.9, "P2": 0.8, "P3": 0.3, "P4": 0.1}


def _trial(plan: StudyPlan, step: Step) -> dict[str, Any]:
    p, repeat = plan.number, int(step.repeat or 1)
    base = 30.0 + 4 * p + (0 if step.condition == "manual" else -3.0 * (p <= 2) + 2.0 * (p > 2)) + repeat
    r = R_AUTO[plan.participant] if step.condition == "assist" else 0.0
    return {"success": (p + step.index) % 4 != 0, "iou": 0.5 + 0.05 * p, "task_time": base, "camera_time": 10.0,
            "manipulation_time": base - 10.0, "pick_time": base / 2, "place_time": base / 2,
            "t_auto": 10.0 * r, "t_manual": 10.0 * (1 - r), "r_auto": r, "mpai": 1 - r}  # fmt: skip


@pytest.fixture(scope="module")
def study1(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    db = tmp_path_factory.mktemp("study1") / "station.db"
    with StudyStore(db) as store:
        for pid in ("P1", "P2", "P3"):
            walk(store, make_plan("study1", pid, trials=1), _trial, _answers)
        p4 = make_plan("study1", "P4", trials=1)
        blocks = [s.index for s in p4.steps if s.kind == "break"]
        walk(store, p4, _trial, _answers, stop=blocks[1] + 2)  # two conditions and a tutorial, then the browser closed
        trial = p4.step(blocks[1] + 2)
        assert trial.kind == "trial"
        store.add_trial("P4", trial.index, _trial(p4, trial))  # stored, never completed: not counted
        result = analyze_study(store)
    return db, result


def test_study1_questionnaire_scores_by_hand(study1: tuple[Path, dict[str, Any]]) -> None:
    _, result = study1
    p4 = make_plan("study1", "P4", trials=1).order[:2]
    for scale in SCALES:
        entry = result["questionnaires"]["scales"][scale]
        for cond in MODES:
            who = ["P1", "P2", "P3"] + (["P4"] if cond in p4 else [])
            values = [score(p, cond, scale) for p in who]
            assert entry["summary"][cond]["n"] == len(who)
            assert entry["summary"][cond]["mean"] == pytest.approx(np.mean(values), abs=1e-4)
            assert entry["summary"][cond]["sd"] == pytest.approx(np.std(values, ddof=1), abs=1e-4)
            assert entry["scores"]["P1"][cond] == pytest.approx(score("P1", cond, scale), abs=1e-4)
    for cond in MODES:  # a TLX subscale's score is the answer itself
        who = ["P1", "P2", "P3"] + (["P4"] if cond in p4 else [])
        tlx = result["questionnaires"]["scales"]["performance"]["summary"][cond]["mean"]
        assert tlx == pytest.approx(np.mean([answer(p, cond, "performance") for p in who]), abs=1e-4)


def test_study1_tests_by_hand(study1: tuple[Path, dict[str, Any]]) -> None:
    _, result = study1
    complete = ["P1", "P2", "P3"]  # P4 did not do all four conditions: left out of the tests
    for scale in ("fluency", "goal_understanding"):
        entry = result["questionnaires"]["scales"][scale]
        a = [score(p, "auto", scale) for p in complete]
        m = [score(p, "manual", scale) for p in complete]
        pair = entry["pairs"]["auto vs manual"]
        raw = stats.ttest_rel(a, m).pvalue
        assert pair["n"] == 3 and pair["p"] == pytest.approx(raw, rel=1e-5)
        assert pair["p_bonferroni"] == pytest.approx(min(1.0, 3 * raw), rel=1e-5)
        # one-way RM-ANOVA from the sums of squares
        y = np.array([[score(p, c, scale) for c in MODES] for p in complete])
        n, k = y.shape
        ss_cond = n * ((y.mean(axis=0) - y.mean()) ** 2).sum()
        ss_subj = k * ((y.mean(axis=1) - y.mean()) ** 2).sum()
        ss_err = ((y - y.mean()) ** 2).sum() - ss_cond - ss_subj
        f = (ss_cond / (k - 1)) / (ss_err / ((n - 1) * (k - 1)))
        assert entry["anova"]["F"] == pytest.approx(f, rel=1e-5) and entry["anova"]["n"] == 3
    assert result["questionnaires"]["scales"]["goal_understanding"]["p_used"] == "p"  # uncorrected, as the paper
    assert result["questionnaires"]["scales"]["fluency"]["p_used"] == "p_bonferroni"


def test_study1_alpha_by_the_covariance_formula(study1: tuple[Path, dict[str, Any]]) -> None:
    _, result = study1
    done = {"P1": MODES, "P2": MODES, "P3": MODES, "P4": make_plan("study1", "P4", trials=1).order[:2]}
    for scale, keys in {**SCALES, "tlx": [i.key for i in TLX.items]}.items():  # TLX: its six subscales as items
        x = np.array([[8 - answer(p, c, k) if k in REVERSED else answer(p, c, k) for k in keys]
                      for p, conds in done.items() for c in conds], dtype=float)  # fmt: skip
        cov = np.cov(x, rowvar=False)
        n = len(keys)
        mean_cov = (cov.sum() - np.trace(cov)) / (n * (n - 1))
        expected = n * mean_cov / (np.trace(cov) / n + (n - 1) * mean_cov)
        alpha = result["questionnaires"]["alpha"][scale]
        assert alpha["responses"] == 14 and alpha["items"] == n
        assert alpha["alpha"] == pytest.approx(expected, abs=1e-4)


def test_study1_ranking_demographics_progress(study1: tuple[Path, dict[str, Any]]) -> None:
    _, result = study1
    ranking = result["ranking"]
    assert ranking["n"] == 3
    for cond in MODES:
        assert ranking["counts"][cond] == [sum(r.index(cond) == k for r in RANKINGS.values()) for k in range(4)]
    assert ranking["first"] == {"manual": 1, "random": 0, "dynamic": 0, "auto": 2}
    assert result["demographics"]["age"]["mean"] == pytest.approx(np.mean(list(AGES.values())), abs=0.01)
    assert result["demographics"]["gender"]["female"] == 2  # P1, P3
    progress = {p["participant"]: p for p in result["progress"]}
    assert [p["finished"] for p in progress.values()] == [True, True, True, False]
    plan = make_plan("study1", "P4", trials=1)
    third = plan.order[2]
    assert progress["P4"]["next"] == f"trial ({third})" and progress["P4"]["trials"] == 2
    assert result["finished"] == 3
    # the trial measures: only completed trials count (P4's third trial was stored but never completed)
    assert {c: s["n"] for c, s in result["modes"].items()} == {c: 3 + (c in plan.order[:2]) for c in MODES}
    for cond in MODES:  # Fig. 7's task time: the mean over the completed trials, by hand
        who = [1, 2, 3] + ([4] if cond in plan.order[:2] else [])
        expected = [30.0 + 4 * p + (0 if cond == "manual" else -3.0 * (p <= 2) + 2.0 * (p > 2)) + 1 for p in who]
        assert result["modes"][cond]["task_time"] == pytest.approx(np.mean(expected), abs=1e-3)
    assert result["reference"] == "auto" and set(result["tests"]["task_time"]["pairs"]) == {
        "auto vs manual", "auto vs random", "auto vs dynamic"}  # fmt: skip


@pytest.fixture(scope="module")
def study2(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    db = tmp_path_factory.mktemp("study2") / "station.db"
    with StudyStore(db) as store:
        for pid in R_AUTO:
            walk(store, make_plan("study2", pid, trials=2), _trial, _answers)
        result = analyze_study(store)
    return db, result


def test_study2_groups_and_group_tests(study2: tuple[Path, dict[str, Any]]) -> None:
    _, result = study2
    assert result["assist"]["G_A"] == ["P1", "P2"] and result["assist"]["G_M"] == ["P3", "P4"]  # median 0.55
    entry = result["questionnaires"]["scales"]["ease_of_use"]
    assert "anova" not in entry and "goal_understanding" not in result["questionnaires"]["scales"]
    for group, who in (("G_A", ["P1", "P2"]), ("G_M", ["P3", "P4"])):
        a = [score(p, "assist", "ease_of_use") for p in who]
        m = [score(p, "manual", "ease_of_use") for p in who]
        pair = entry["groups"][group]["pairs"]["assist vs manual"]
        assert pair["mean_reference"] == pytest.approx(np.mean(a)) and pair["mean_other"] == pytest.approx(np.mean(m))
        assert np.std(np.subtract(a, m)) > 0  # the hand-made answers give each group a defined t-test
        assert pair["p"] == pytest.approx(stats.ttest_rel(a, m).pvalue, rel=1e-5)
    all_a = [score(p, "assist", "fluency") for p in R_AUTO]
    all_m = [score(p, "manual", "fluency") for p in R_AUTO]
    fluency = result["questionnaires"]["scales"]["fluency"]["pairs"]["assist vs manual"]
    assert fluency["n"] == len(R_AUTO) and fluency["other"] == "manual"
    assert fluency["p"] == pytest.approx(stats.ttest_rel(all_a, all_m).pvalue, rel=1e-5)
    table3 = result["assist"]["table3"]["G_A"]["task_time"]
    assist = np.mean([np.mean([_trial(make_plan("study2", p, trials=2), s)["task_time"]
                               for s in make_plan("study2", p, trials=2).trials if s.condition == "assist"])
                      for p in ("P1", "P2")])  # fmt: skip
    assert table3["assist"] == pytest.approx(assist)
    assert "ranking" not in result


def test_write_study_report_files(study2: tuple[Path, dict[str, Any]], tmp_path: Path) -> None:
    _, result = study2
    page = write_study_report(result, tmp_path / "out")
    names = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"result.json", "report.html", "fig7.png", "fig9.png", "fig10a.png", "fig10b.png"} <= names
    assert "fig8.png" not in names
    text = page.read_text()
    assert "Table 3" in text and "Table 4" in text and "G_A" in text and "data:image/png;base64," in text
    assert json.loads((tmp_path / "out" / "result.json").read_text())["assist"]["G_A"] == ["P1", "P2"]


def test_study2_before_any_assist_trial_is_still_study2(tmp_path: Path) -> None:
    with StudyStore(tmp_path / "station.db") as store:
        for pid in ("P2", "P4"):  # manual first: both stop at the break, before any assist trial
            plan = make_plan("study2", pid, trials=2)
            assert plan.order[0] == "manual"
            walk(store, plan, _trial, _answers, stop=next(s.index for s in plan.steps if s.kind == "break") + 1)
        result = analyze_study(store)
    assert result["design"] == "study2" and not result.get("assist") and "ranking" not in result
    fluency = result["questionnaires"]["scales"]["fluency"]
    assert "anova" not in fluency and set(fluency["groups"]) == {"G_A", "G_M"}
    assert fluency["summary"]["manual"]["n"] == 2 and fluency["groups"]["G_A"]["summary"]["manual"]["n"] == 0
    assert [p["next"] for p in result["progress"]] == ["tutorial (assist)", "tutorial (assist)"]
    write_study_report(result, tmp_path / "out")
    names = {p.name for p in (tmp_path / "out").iterdir()}
    assert {"fig9.png", "fig10a.png", "fig10b.png", "report.html"} <= names  # Study 2's figures, not Fig. 6
    assert not {"fig6_tlx.png", "fig6_control.png", "fig8.png"} & names


def _cli(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(args)
    return code, out.getvalue(), err.getvalue()


def test_report_command(study1: tuple[Path, dict[str, Any]], tmp_path: Path) -> None:
    db, result = study1
    code, out, _ = _cli(["report", "--db", str(db), "--out", str(tmp_path / "r"), "--json"])
    assert code == 0
    printed = json.loads(out)
    assert printed["ranking"] == result["ranking"] and printed["questionnaires"]["alpha"] == (
        result["questionnaires"]["alpha"])  # fmt: skip
    names = {p.name for p in (tmp_path / "r").iterdir()}
    assert {"report.html", "fig6_tlx.png", "fig6_control.png", "fig7.png", "fig8.png", "trials.csv",
            "answers.csv"} <= names  # fmt: skip
    html = (tmp_path / "r" / "report.html").read_text()
    fluency = [score(p, "auto", "fluency") for p in ("P1", "P2", "P3")]
    assert f"{np.mean(fluency):.2f} ({np.std(fluency, ddof=1):.2f})" in html  # Auto-Cam's fluency M (SD)
    code, out, _ = _cli(["report", "--db", str(db)])
    assert code == 0 and "P4:" in out and "ranked first: manual 1, random 0, dynamic 0, auto 2" in out


def test_report_errors_are_one_line(study1: tuple[Path, dict[str, Any]], tmp_path: Path) -> None:
    db, _ = study1
    from telecam.data.sqlite import SequenceStore

    SequenceStore(tmp_path / "records.db").close()
    StudyStore(tmp_path / "empty-study.db").close()
    (tmp_path / "file").write_text("x")
    cases = [
        (["--db", str(tmp_path / "missing.db")], "no such database file"),
        (["--db", str(tmp_path / "records.db")], "no study in this database"),
        (["--db", str(tmp_path / "empty-study.db")], "no study in this database (no participants)"),
        (["--db", str(db), "--out", str(tmp_path / "file")], "not a folder"),
        (["--db", str(db), "--design", "study2"], "no study2 participants"),
    ]
    for args, message in cases:
        code, _, err = _cli(["report", *args])
        assert code == 2 and message in err and err.count("\n") == 1, (args, err)


def test_report_of_one_participant_says_what_is_undefined(tmp_path: Path) -> None:
    """One participant: no SD (not 0.00), the alpha undefined where it is, "1 participant"."""
    db = tmp_path / "station.db"
    with StudyStore(db) as store:
        walk(store, make_plan("study1", "P1", trials=1), _trial, _answers)
    code, out, _ = _cli(["report", "--db", str(db)])
    assert code == 0 and "study1: 1 participant, 1 finished," in out
    assert "(0.00)" not in out and " (-)" in out
    assert "None" not in out
    assert main(["report", "--db", str(db), "--out", str(tmp_path / "r")]) == 0
    html = (tmp_path / "r" / "report.html").read_text()
    assert "<p class='note'>study1, 1 participant, 4 trials, tested against auto</p>" in html and "&#34;" not in html
