"""What the study page is told at each step: the questionnaires it renders, the keys of a camera mode."""

from __future__ import annotations

from telecam.lab.plan import make_plan
from telecam.lab.questionnaires import CONTROL, TLX
from telecam.lab.scoring import scale_scores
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


def test_the_control_page_says_what_its_scale_means_and_the_scores_reverse_its_negative_statements() -> None:
    control = next(s["page"]["questionnaire"] for s in states("study1") if s["step"]["questionnaire"] == "control")
    assert "higher" not in control["title"] and "1 = strongly disagree, 7 = strongly agree" in control["instructions"]
    negative = {i.key for i in CONTROL.items if i.reverse}
    assert len(negative) == 3 and {i["key"] for i in control["items"]} >= negative
    worst = {i.key: 7 if i.key in negative else 1 for i in CONTROL.items}  # agrees with every negative statement
    assert set(scale_scores(CONTROL, worst).values()) == {1.0}  # ... which scores as the worst experience
    assert "higher = better" in f"{CONTROL.title} ({CONTROL.scored})"  # what the report's figure says of the scores


def test_the_keys_say_that_c_asks_only_when_held_alone() -> None:
    pages = states("study2")
    keys = {k for s in pages if s["step"]["kind"] == "trial" for row in s["page"]["keys"] for k in row}
    assert "hold C alone, or V" in keys and not any("tap" in k for k in keys)
