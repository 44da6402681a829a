"""The study tables: resume, the protocol's order, validation, nothing lost, the station's file."""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

import pytest

from telecam.data.sqlite import SequenceStore
from telecam.errors import DataError
from telecam.lab.plan import Step, StudyPlan, make_plan
from telecam.lab.questionnaires import TLX, condition_questionnaire
from telecam.lab.store import StudyStore

from .conftest import walk

MEASURES = {"success": True, "iou": 0.62, "task_time": 41.5, "camera_time": 9.0, "manipulation_time": 32.5,
            "pick_time": 20.0, "place_time": 21.5, "t_auto": 0.0, "t_manual": 9.0, "r_auto": 0.0,
            "mpai": 0.0}  # fmt: skip


def _trial(plan: StudyPlan, step: Step) -> dict[str, Any]:
    return {**MEASURES, "task_time": 40.0 + step.index}


def _answers(plan: StudyPlan, step: Step) -> dict[str, Any]:
    if step.kind == "demographics":
        return {"age": 25}
    if step.kind == "ranking":
        return {"ranking": list(plan.order)}
    q = condition_questionnaire(plan.design, str(step.condition), str(step.questionnaire))
    return {i.key: 1 + step.index % 7 for i in q.items}


@pytest.fixture
def short() -> StudyPlan:
    return make_plan("study1", "P1", trials=1, conditions=["manual", "auto"])


def test_begin_resumes_where_the_participant_was(tmp_path: Path, short: StudyPlan) -> None:
    db = tmp_path / "station.db"
    with StudyStore(db) as store:
        assert store.begin(short) == 0
        assert walk(store, short, _trial, _answers, stop=4) == 4
    with StudyStore(db) as store:  # the browser (and the station) went away and came back
        assert store.begin(make_plan("study1", "P1", trials=1, conditions=["manual", "auto"])) == 4
        assert store.progress("P1") == 4
        assert store.plan("P1") == short
        assert store.participants() == ["P1"]
        with pytest.raises(DataError, match="already in study1"):
            store.begin(make_plan("study2", "P1"))


def test_one_participant_per_number_and_design(tmp_path: Path, short: StudyPlan) -> None:
    with StudyStore(tmp_path / "s.db") as store:
        store.begin(short)  # P1
        for typo in ("P01", "S1", "1"):  # the same number: the same condition order and trials
            with pytest.raises(DataError) as e:
                store.begin(make_plan("study1", typo, trials=1, conditions=["manual", "auto"]))
            assert f"{typo!r} has the number 1 of the stored 'P1'" in str(e.value) and "\n" not in str(e.value)
        assert store.begin(make_plan("study2", "P01")) == 0  # another study may reuse the number
        assert store.participants() == ["P1", "P01"]


def test_steps_complete_in_order_and_only_with_their_data(tmp_path: Path, short: StudyPlan) -> None:
    with StudyStore(tmp_path / "s.db") as store:
        store.begin(short)
        with pytest.raises(DataError, match="current step is 0"):
            store.complete("P1", 1)
        assert store.complete("P1", 0) == 1
        assert store.complete("P1", 0) == 1  # twice: a no-op
        assert store.complete("P1", 1) == 2
        trial = short.steps[2]
        assert trial.kind == "trial"
        with pytest.raises(DataError, match="no stored trial"):
            store.complete("P1", 2)
        with pytest.raises(DataError, match="not the current step"):
            store.add_answers("P1", 3, "tlx", None, {i.key: 3 for i in TLX.items})
        store.add_trial("P1", 2, MEASURES)
        store.add_trial("P1", 2, {**MEASURES, "iou": 0.5})  # before completing: replaces
        assert store.complete("P1", 2) == 3
        store.add_trial("P1", 2, {**MEASURES, "iou": 0.5})  # a retry of the same data: no-op
        with pytest.raises(DataError, match="already complete"):
            store.add_trial("P1", 2, {**MEASURES, "iou": 0.9})
        with pytest.raises(DataError, match="no stored answers"):
            store.complete("P1", 3)
        with pytest.raises(DataError, match="asks 'tlx'"):
            store.add_answers("P1", 3, "control", None, {})
        with pytest.raises(DataError, match="is a trial step"):
            store.add_answers("P1", 2, "tlx", None, {})
        with pytest.raises(DataError, match="no step 99"):
            store.complete("P1", 99)
        with pytest.raises(DataError, match="no participant"):
            store.progress("P9")
        table = store.trial_table()
        assert table["iou"].tolist() == [0.5]


@pytest.mark.parametrize(
    ("measures", "field"),
    [({"iou": 1.2}, "iou"), ({"task_time": -1.0}, "task_time"), ({"task_time": float("nan")}, "task_time"),
     ({"success": "yes"}, "success"), ({"condition": "manual"}, "condition"), ({"task": "pick"}, "task"),
     ({"tasktime": 3.0}, "tasktime"), ({"r_auto": "0.3"}, "r_auto")],
)  # fmt: skip
def test_add_trial_names_the_bad_measure(tmp_path: Path, short: StudyPlan, measures: dict, field: str) -> None:
    with StudyStore(tmp_path / "s.db") as store:
        walk(store, short, _trial, _answers, stop=2)
        assert short.steps[2].condition == "auto"
        with pytest.raises(DataError) as e:
            store.add_trial("P1", 2, {**MEASURES, **measures})
        assert e.value.field == field and "\n" not in str(e.value)
        assert store.trial_table(completed_only=False).empty  # nothing half-stored


def test_trial_and_answer_tables(tmp_path: Path, short: StudyPlan) -> None:
    with StudyStore(tmp_path / "s.db") as store:
        walk(store, short, _trial, _answers)
        trials = store.trial_table()
        assert trials[["participant", "condition", "order", "task", "repeat", "trial"]].values.tolist() == [
            ["P1", c, k, "top-place", 1, 1] for k, c in enumerate(short.order, start=1)
        ]
        assert trials["task_time"].tolist() == [40.0 + s.index for s in short.trials]
        assert trials["success"].tolist() == [True, True]
        answers = store.answers_table()
        assert list(answers.columns) == ["participant", "step", "questionnaire", "condition", "item", "value",
                                         "answered_at"]  # fmt: skip
        counts = answers["questionnaire"].value_counts().to_dict()
        assert counts == {"tlx": 12, "control": 24, "demographics": 1, "ranking": 2}
        ranking = answers[answers["questionnaire"] == "ranking"]
        assert dict(zip(ranking["item"], ranking["value"], strict=True)) == {
            f"rank_{c}": k for k, c in enumerate(short.order, start=1)
        }
        assert answers.loc[answers["item"] == "age", "value"].tolist() == [25]
        store.begin(make_plan("study1", "P2", trials=1, conditions=["manual", "auto"]))
        progress = store.progress_table()
        assert progress[["participant", "finished", "next_kind"]].values.tolist() == [
            ["P1", True, None],
            ["P2", False, "intro"],
        ]


def test_ranking_answers_in_either_form(tmp_path: Path) -> None:
    plan = make_plan("study1", "P2", trials=1, conditions=["manual", "auto"])
    with StudyStore(tmp_path / "s.db") as store:
        walk(store, plan, _trial, _answers, stop=plan.done_index - 1)
        step = plan.done_index - 1
        with pytest.raises(DataError):
            store.add_answers("P2", step, "ranking", None, {"rank_manual": 1, "rank_auto": 1})
        store.add_answers("P2", step, "ranking", None, {"rank_manual": "2", "rank_auto": 1})
        answers = store.answers_table(completed_only=False)
        assert answers[answers["questionnaire"] == "ranking"]["value"].tolist() == [1, 2]
        assert store.answers_table()["questionnaire"].isin(["ranking"]).sum() == 0  # not completed yet


def test_each_call_commits_and_shares_the_station_file(tmp_path: Path, short: StudyPlan, make_sequence) -> None:
    db = tmp_path / "station.db"
    with SequenceStore(db) as records, StudyStore(db) as study:
        records.add(make_sequence(id="demo-1"))
        study.begin(short)
        study.complete("P1", 0)
        with StudyStore(db, readonly=True) as reader:  # another connection sees every committed call
            assert reader.progress("P1") == 1
            with pytest.raises(DataError, match="read-only"):
                reader.complete("P1", 1)
        records.add(make_sequence(id="demo-2"))
    with SequenceStore(db, readonly=True) as records:
        assert records.count() == 2
    fresh = tmp_path / "study-first.db"
    StudyStore(fresh).close()
    with SequenceStore(fresh) as records:  # a study database is a station database too
        assert records.count() == 0


def test_readonly_needs_a_study(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="no such database file"):
        StudyStore(tmp_path / "missing.db", readonly=True)
    SequenceStore(tmp_path / "records.db").close()
    with pytest.raises(DataError, match="no study in this database"):
        StudyStore(tmp_path / "records.db", readonly=True)
    (tmp_path / "notes.txt").write_text("not a database")
    with pytest.raises(DataError):
        StudyStore(tmp_path / "notes.txt")


def test_threads_share_one_store(tmp_path: Path) -> None:
    plans = [make_plan("study2", f"P{i}", trials=1) for i in range(1, 7)]
    errors: list[BaseException] = []
    with StudyStore(tmp_path / "s.db") as store:

        def run(plan: StudyPlan) -> None:
            try:
                walk(store, plan, _trial, _answers)
            except BaseException as e:  # pragma: no cover - reported below
                errors.append(e)

        threads = [threading.Thread(target=run, args=(p,)) for p in plans]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors
        assert sorted(store.participants()) == [p.participant for p in plans]
        assert len(store.trial_table()) == 12
        assert store.progress_table()["finished"].all()
