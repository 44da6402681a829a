"""The questionnaires: the paper's items, validation, reverse scoring, scale scores, Cronbach's alpha."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from telecam.errors import DataError, UnknownChoiceError
from telecam.lab.questionnaires import (
    CONTROL,
    DEMOGRAPHICS,
    TLX,
    as_int,
    condition_questionnaire,
    condition_questionnaires,
    questionnaire,
    validate_answers,
    validate_demographics,
    validate_ranking,
)
from telecam.lab.scoring import cronbach_alpha, scale_scores, score_item

# Table 2 of the paper: the statements marked "–" (reverse-scored), and the number of items per scale.
TABLE2_NEGATIVE = {
    "The robot does not understand what I am trying to accomplish.",
    "I had to carry the weight to make the human-robot team better.",
    "I was the most important team member on the team.",
}
TABLE2_SIZES = {"goal_understanding": 3, "fluency": 2, "robot_contribution": 4, "ease_of_use": 3}


def test_tlx_has_the_six_subscales_one_item_each_higher_is_more_load() -> None:
    assert TLX.scales == ("mental", "physical", "temporal", "performance", "effort", "frustration")
    assert [i.key for i in TLX.items] == list(TLX.scales)
    assert not any(i.reverse for i in TLX.items)
    performance = TLX.items_of("performance")[0]
    assert (performance.low, performance.high) == ("Perfect", "Failure")  # NASA's anchors: 7 = failure = more load
    assert all((i.low, i.high) == ("Very low", "Very high") for i in TLX.items if i.key != "performance")


def test_control_follows_table_2() -> None:
    sizes = {s: len(CONTROL.items_of(s)) for s in CONTROL.scales}
    assert sizes == TABLE2_SIZES
    assert {i.text for i in CONTROL.items if i.reverse} == TABLE2_NEGATIVE
    assert questionnaire("control") is CONTROL
    with pytest.raises(UnknownChoiceError):
        questionnaire("sus")


def test_reverse_scoring_on_every_answer() -> None:
    reverse = next(i for i in CONTROL.items if i.reverse)
    forward = next(i for i in CONTROL.items if not i.reverse)
    assert [score_item(reverse, v) for v in range(1, 8)] == [7, 6, 5, 4, 3, 2, 1]
    assert [score_item(forward, v) for v in range(1, 8)] == [1, 2, 3, 4, 5, 6, 7]
    with pytest.raises(DataError):
        score_item(reverse, 8)


def test_scale_scores_on_hand_made_answers() -> None:
    answers = {"goal_1": 6, "goal_2": 2, "goal_3": 5, "fluency_1": 7, "fluency_2": 4, "contribution_1": 3,
               "contribution_2": 4, "contribution_3": 6, "contribution_4": 5, "ease_1": 1, "ease_2": 2,
               "ease_3": 6}  # fmt: skip
    scores = scale_scores(CONTROL, answers)
    # by hand: goal (6 + (8-2) + 5) / 3; fluency (7 + 4) / 2; contribution ((8-3) + 4 + (8-6) + 5) / 4; ease 9 / 3
    assert scores == pytest.approx(
        {"goal_understanding": 17 / 3, "fluency": 5.5, "robot_contribution": 4.0, "ease_of_use": 3.0}
    )
    tlx = {"mental": 2, "physical": 7, "temporal": 1, "performance": 6, "effort": 3, "frustration": 5}
    assert scale_scores(TLX, tlx) == {k: float(v) for k, v in tlx.items()}


@pytest.mark.parametrize(
    ("change", "field"),
    [({"mental": 0}, "mental"), ({"mental": 8}, "mental"), ({"mental": True}, "mental"), ({"mental": 2.5}, "mental"),
     ({"mental": "a"}, "mental"), ({"mental": None}, "mental"), ({"mentl": 3}, "mentl")],
)  # fmt: skip
def test_validate_answers_names_the_bad_item(change: dict, field: str) -> None:
    answers = {i.key: 4 for i in TLX.items} | change
    with pytest.raises(DataError) as e:
        validate_answers(TLX, answers)
    assert e.value.field == field
    assert "\n" not in str(e.value)


def test_validate_answers_accepts_form_strings_and_needs_every_item() -> None:
    answers = {i.key: str(k % 7 + 1) for k, i in enumerate(TLX.items)}
    assert validate_answers(TLX, answers) == {i.key: k % 7 + 1 for k, i in enumerate(TLX.items)}
    del answers["effort"]
    with pytest.raises(DataError, match="not answered"):
        validate_answers(TLX, answers)


def test_study2_leaves_goal_understanding_out() -> None:
    tlx, control = condition_questionnaires("study2", "assist")
    assert tlx is TLX and control.key == "control"
    assert control.scales == ("fluency", "robot_contribution", "ease_of_use")
    assert condition_questionnaires("study1", "manual") == (TLX, CONTROL)
    with pytest.raises(UnknownChoiceError):
        condition_questionnaires("study3", "manual")
    with pytest.raises(UnknownChoiceError):
        condition_questionnaires("study1", "joystick")


def test_condition_questionnaire_by_key() -> None:
    assert condition_questionnaire("study1", "auto", "control") is CONTROL
    assert condition_questionnaire("study2", "assist", "control") == condition_questionnaires("study2", "assist")[1]
    assert condition_questionnaire("study2", "manual", "tlx") is TLX
    with pytest.raises(
        UnknownChoiceError, match="unknown questionnaire of study1 'ranking'; choose one of: control, tlx"
    ):
        condition_questionnaire("study1", "auto", "ranking")


def test_as_int_takes_what_a_form_sends() -> None:
    assert [as_int(v) for v in (3, np.int64(4), 5.0, " 6 ", "-2")] == [3, 4, 5, 6, -2]
    assert [as_int(v) for v in (True, 2.5, "2.5", "", None, "x")] == [None] * 6


def test_demographics_only_age_is_required() -> None:
    assert [f.key for f in DEMOGRAPHICS if f.required] == ["age"]
    assert validate_demographics({"age": 30}) == {"age": 30}
    assert validate_demographics({"age": "30", "gender": "male", "games": None}) == {"age": 30, "gender": "male"}
    cases: list[tuple[dict[str, object], str]] = [({}, "age"), ({"age": 12}, "age"), ({"age": "thirty"}, "age"),
                       ({"age": 30, "gender": "robot"}, "gender"), ({"age": 30, "field": "x" * 201}, "field"),
                       ({"age": 30, "height": 180}, "height")]  # fmt: skip
    for bad, field in cases:
        with pytest.raises(DataError) as e:
            validate_demographics(bad)
        assert e.value.field == field


def test_validate_ranking_is_a_permutation() -> None:
    conds = ["manual", "random", "dynamic", "auto"]
    assert validate_ranking(conds, ["auto", "manual", "random", "dynamic"]) == ["auto", "manual", "random", "dynamic"]
    for bad in (["auto", "auto", "manual", "random"], ["auto", "manual"], ["auto", "manual", "random", "assist"],
                "auto"):  # fmt: skip
        with pytest.raises(DataError):
            validate_ranking(conds, bad)


# mtcars (Henderson & Velleman 1981; R's datasets), columns cyl, gear, carb, hp
MTCARS = {
    "cyl": [6, 6, 4, 6, 8, 6, 8, 4, 4, 6, 6, 8, 8, 8, 8, 8, 8, 4, 4, 4, 4, 8, 8, 8, 8, 4, 4, 4, 8, 6, 8, 4],
    "gear": [4, 4, 4, 3, 3, 3, 3, 4, 4, 4, 4, 3, 3, 3, 3, 3, 3, 4, 4, 4, 3, 3, 3, 3, 3, 4, 5, 5, 5, 5, 5, 4],
    "carb": [4, 4, 1, 1, 2, 1, 4, 2, 2, 4, 4, 3, 3, 3, 4, 4, 4, 1, 2, 1, 1, 2, 2, 4, 2, 1, 2, 2, 4, 6, 8, 2],
    "hp": [110, 110, 93, 110, 175, 105, 245, 62, 95, 123, 123, 180, 180, 180, 205, 215, 230, 66, 52, 65, 97, 150,
           150, 245, 175, 66, 91, 113, 264, 175, 335, 109],
}  # fmt: skip


def test_cronbach_alpha_matches_published_examples() -> None:
    # easystats/performance tests: cronbachs_alpha(mtcars[, c("cyl", "gear", "carb", "hp")]) == 0.09463206
    assert cronbach_alpha(pd.DataFrame(MTCARS)) == pytest.approx(0.09463206, abs=1e-7)
    # StatsBase.jl's cronbachalpha docstring: this covariance matrix gives 0.8136; data with exactly that covariance
    cov = np.array([[10, 6, 6, 6], [6, 11, 6, 6], [6, 6, 12, 6], [6, 6, 6, 13]], dtype=float)
    z = np.random.default_rng(3).normal(size=(40, 4))
    z -= z.mean(axis=0)
    z = z @ np.linalg.inv(np.linalg.cholesky(np.cov(z, rowvar=False)).T)  # sample covariance exactly I
    data = pd.DataFrame(z @ np.linalg.cholesky(cov).T + 4.0)
    assert np.cov(data.to_numpy(), rowvar=False) == pytest.approx(cov)
    assert round(cronbach_alpha(data), 4) == 0.8136


def test_cronbach_alpha_edge_cases() -> None:
    with pytest.raises(DataError):
        cronbach_alpha(pd.DataFrame({"a": [1, 2, 3]}))
    with pytest.raises(DataError):
        cronbach_alpha(pd.DataFrame({"a": [1, None], "b": [2, 3]}))  # one complete row
    assert np.isnan(cronbach_alpha(pd.DataFrame({"a": [3, 3, 3], "b": [4, 4, 4]})))
    # identical items: alpha 1; a row with a missing answer is left out
    assert cronbach_alpha(pd.DataFrame({"a": [1, 2, 5, None], "b": [1, 2, 5, 7]})) == pytest.approx(1.0)


def test_cronbach_alpha_refuses_text() -> None:
    with pytest.raises(DataError, match="must be numbers"):
        cronbach_alpha(pd.DataFrame({"a": ["x", "y"], "b": [1, 2]}))
