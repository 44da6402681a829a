"""What the study page is told at each step: the questionnaires it renders, the keys of a camera mode."""

from __future__ import annotations

from telecam.lab.plan import make_plan
from telecam.lab.questionnaires import CONTROL, TLX
from telecam.lab.web.pages import state_message
from telecam.lab.web.requests import MAX_TEXT


def states(design: str, participant: str = "P01", **kw: object) -> list[dict]:
    plan = make_plan(design, participant, **kw)  # type: ignore[arg-type]
    return [state_message(plan, i, mask=design == "study1").dump() for i in range(len(plan.steps))]


def test_study2_asks_no_goal_understanding_and_ranks_nothing() -> None:
    pages = states("study2")
    asked = [s["page"]["questionnaire"] for s in pages if s["step"]["kind"] == "questionnaire"]
    assert [q["key"] for q in asked] == ["tlx", "control"] * 2
    control = next(q for q in asked if q["key"] == "control")
    keys = [i["key"] for i in control["items"]]
    assert keys == [i.key for i in CONTROL.items if i.scale != "goal_understanding"] and len(keys) == 9
    assert all(i["low"] == "Strongly disagree" and i["high"] == "Strongly agree" for i in control["items"])
    assert "ranking" not in [s["step"]["kind"] for s in pages] and pages[-1]["finished"]


def test_study1_items_anchors_ranking_and_the_keys_of_each_mode() -> None:
    pages = states("study1", conditions=("manual", "auto"), trials=1)
    tlx = next(s["page"]["questionnaire"] for s in pages if s["step"]["questionnaire"] == "tlx")
    assert [i["key"] for i in tlx["items"]] == [i.key for i in TLX.items] and (tlx["min"], tlx["max"]) == (1, 7)
    performance = next(i for i in tlx["items"] if i["key"] == "performance")
    assert (performance["low"], performance["high"]) == ("Perfect", "Failure")
    ranking = next(s for s in pages if s["step"]["kind"] == "ranking")
    assert [c["key"] for c in ranking["page"]["choices"]] == ranking["order"]
    assert {c["name"] for c in ranking["page"]["choices"]} == {"Manu-Cam", "Auto-Cam"}
    by_mode = {
        (s["step"]["kind"], s["step"]["condition"]): s for s in pages if s["step"]["kind"] in ("tutorial", "trial")
    }
    manual_keys = " ".join(k for row in by_mode[("trial", "manual")]["page"]["keys"] for k in row)
    auto = by_mode[("trial", "auto")]["page"]
    assert "arrow keys" in manual_keys and "Space" in manual_keys
    assert "screen stays black" in auto["note"] and by_mode[("trial", "manual")]["page"]["note"] is None
    assert "Enter" in str(by_mode[("tutorial", "auto")]["page"]["keys"]) and "Enter" not in str(auto["keys"])
    trial = by_mode[("trial", "auto")]["step"]
    assert (trial["trial"], trial["trials_in_condition"], trial["name"]) == (1, 1, "Auto-Cam")
    assert len(trial["initial_view"]) == 3


def test_the_demographics_text_fields_carry_their_length_limit() -> None:
    (page,) = [s["page"] for s in states("study2") if s["step"]["kind"] == "demographics"]
    limits = {f["key"]: f["max_length"] for f in page["fields"]}
    assert limits["field"] == MAX_TEXT and limits["age"] is None and limits["gender"] is None
