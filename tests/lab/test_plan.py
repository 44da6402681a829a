"""The per-participant protocol: order, trials, questionnaires, breaks, the end of the study."""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
import pytest

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.region import DEFAULT_REGION
from telecam.lab.plan import STEP_KINDS, Step, StudyPlan, make_plan, parse_participant
from telecam.study.design import latin_square


def _blocks(plan: StudyPlan) -> dict[str, list[Step]]:
    out: dict[str, list[Step]] = {}
    for s in plan.steps:
        if s.condition is not None:
            out.setdefault(s.condition, []).append(s)
    return out


def test_study1_plan_follows_the_paper() -> None:
    plan = make_plan("study1", "P07")
    assert plan.number == 7 and plan.design == "study1"
    kinds = [s.kind for s in plan.steps]
    assert kinds[0] == "intro" and kinds[-3:] == ["demographics", "ranking", "done"]
    assert Counter(kinds) == {"intro": 1, "tutorial": 4, "trial": 24, "questionnaire": 8, "break": 3,
                              "demographics": 1, "ranking": 1, "done": 1}  # fmt: skip
    assert [s.index for s in plan.steps] == list(range(len(plan.steps)))
    blocks = _blocks(plan)
    assert list(blocks) == list(plan.order)
    for k, cond in enumerate(plan.order):
        block = [s.kind for s in blocks[cond]]
        tail = ["questionnaire", "questionnaire"] + (["break"] if k < 3 else [])
        assert block == ["tutorial"] + ["trial"] * 6 + tail
        assert [s.questionnaire for s in blocks[cond] if s.kind == "questionnaire"] == ["tlx", "control"]
    trials = {c: [(s.task, s.repeat, s.initial_view) for s in b if s.kind == "trial"] for c, b in blocks.items()}
    first = trials[plan.order[0]]
    assert all(t == first for t in trials.values())  # the same trials and initial views in every condition
    tasks = ("top-place", "side-place", "top-side-place")
    assert [(t, r) for t, r, _ in first] == [(t, r) for t in tasks for r in (1, 2)]  # each twice in succession
    views = [v for _, _, v in first]
    assert len(set(views)) == 6
    for theta, phi, r in views:  # type: ignore[misc]
        assert DEFAULT_REGION.contains(np.radians(theta), np.radians(phi)) and r == pytest.approx(DEFAULT_REGION.radius)


def test_conditions_are_counterbalanced_over_participant_numbers() -> None:
    modes = ("manual", "random", "dynamic", "auto")
    orders = [make_plan("study1", f"P{i}").order for i in range(1, 5)]
    rows = latin_square(4)
    assert orders == [tuple(modes[j] for j in rows[i % 4]) for i in range(1, 5)]
    for position in range(4):
        assert sorted(o[position] for o in orders) == sorted(modes)
    views = {make_plan("study1", f"P{i}").trials[0].initial_view for i in range(1, 5)}
    assert len(views) == 4  # each participant draws their own views


def test_study2_plan() -> None:
    plans = [make_plan("study2", pid) for pid in ("P1", "P2")]
    assert [p.order for p in plans] == [("assist", "manual"), ("manual", "assist")]
    plan = plans[0]
    kinds = [s.kind for s in plan.steps]
    assert "ranking" not in kinds and kinds[-2:] == ["demographics", "done"]
    blocks = _blocks(plan)
    layouts = [[s.layout_seed for s in b if s.kind == "trial"] for b in blocks.values()]
    assert layouts[0] == layouts[1] and len(set(layouts[0])) == 4 and None not in layouts[0]
    trials = [s for s in plan.steps if s.kind == "trial"]
    assert {(s.task, s.initial_view) for s in trials} == {("top-place", None)}
    tutorials = {s.condition: s.minutes for s in plan.steps if s.kind == "tutorial"}
    assert tutorials == {"manual": 8.0, "assist": 4.0}


def test_every_tutorial_has_its_practice_task(monkeypatch) -> None:
    from telecam.lab import plan as plan_module

    tasks = {s.condition: s.task for s in make_plan("study1", "P1").steps if s.kind == "tutorial"}
    assert tasks == {"manual": "top-place", "dynamic": "side-place", "auto": "top-side-place",
                     "random": "top-side-place"}  # fmt: skip
    monkeypatch.setitem(plan_module.TUTORIAL_TASKS, "study2", {})  # no task given: the design's first
    assert {s.task for s in make_plan("study2", "P1").steps if s.kind == "tutorial"} == {"top-place"}


def test_short_plans_for_tests() -> None:
    plan = make_plan("study1", "3", trials=1, conditions=["manual", "auto"])
    assert set(plan.order) == {"manual", "auto"}
    assert [s.kind for s in plan.steps].count("trial") == 2
    assert len(plan.steps) == 1 + 2 * 4 + 1 + 3  # intro, 2 x (tutorial, trial, tlx, control), break, end
    with pytest.raises(UnknownChoiceError):
        make_plan("study2", "P1", conditions=["manual", "auto"])
    for bad in (0, 5, True):
        with pytest.raises(ConfigError):
            make_plan("study2", "P1", trials=bad)
    with pytest.raises(UnknownChoiceError):
        make_plan("study9", "P1")


@pytest.mark.parametrize("pid", ["", "P", "P-1", "P7a", "7 ", "Ä1", "12345678"])
def test_bad_participant_ids(pid: str) -> None:
    with pytest.raises(ConfigError) as e:
        parse_participant(pid)
    assert repr(pid) in str(e.value) and "P07" in str(e.value) and "\n" not in str(e.value)


def test_ids_and_numbers() -> None:
    assert [parse_participant(p) for p in ("P07", "7", "p12", "S003")] == [7, 7, 12, 3]


def test_plan_round_trips_through_json() -> None:
    plan = make_plan("study1", "P2", trials=2)
    again = StudyPlan.from_dict(json.loads(json.dumps(plan.to_dict())))
    assert again == plan


def test_steps_validate_themselves() -> None:
    assert set(STEP_KINDS) >= {"trial", "questionnaire"}
    with pytest.raises(UnknownChoiceError):
        Step(0, "interview")
    with pytest.raises(ConfigError):
        Step(3, "trial", "manual")  # no task
    with pytest.raises(ConfigError):
        StudyPlan("study1", "P1", 2, ("manual",), (Step(0, "done"),))  # number does not match the ID
