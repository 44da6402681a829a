"""The questionnaires of the paper's studies (Sec. 4.1, Table 2) and the validation of their answers.

- :data:`TLX`: NASA-TLX, six subscales, one item each, on the paper's seven-point scale ("All
  questions in these subjective questionnaires were evaluated with a seven-point Likert
  scale"). Direction: **a higher number is more load** on every subscale; *performance* is
  anchored "Perfect" (1) to "Failure" (7) as on NASA's form, so it too reads "higher = worse".
  The raw (unweighted) TLX: no pairwise weighting, as the paper reports each subscale.
- :data:`CONTROL`: the perceived control experience (Table 2): goal understanding (3 items),
  fluency (2), robot contribution (4), ease of use (3); "Strongly disagree" (1) to "Strongly
  agree" (7). The statements marked "–" in Table 2 are ``reverse=True`` and scored ``8 - answer``,
  so that for every scale **a higher score is a better control experience**.
- :data:`DEMOGRAPHICS`: the demographic survey after the last condition; only the age is required.
- The preference ranking (Study 1): a permutation of the conditions, best first.

Answers are integers 1..7 (:data:`LIKERT_MIN`, :data:`LIKERT_MAX`); their scores (a scale's is
the mean of its scored items) and reliability are :mod:`telecam.lab.scoring`'s.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np

from telecam.errors import DataError, UnknownChoiceError
from telecam.lab.forms import LIKERT_MAX, LIKERT_MIN, TEXT_MAX_CHARS, Field, Item, Questionnaire

__all__ = [
    "CONTROL",
    "DEMOGRAPHICS",
    "LIKERT_MAX",
    "LIKERT_MIN",
    "SCALE_TITLES",
    "SHORT_CONTROL_DESIGNS",
    "TLX",
    "Field",
    "Item",
    "Questionnaire",
    "as_int",
    "condition_questionnaire",
    "condition_questionnaires",
    "likert_answer",
    "questionnaire",
    "validate_answers",
    "validate_demographics",
    "validate_ranking",
]

_TLX_LOW, _TLX_HIGH = "Very low", "Very high"
TLX = Questionnaire(
    "tlx",
    "NASA Task Load Index",
    (
        Item("mental", "Mental demand: how mentally demanding was the task?", "mental", low=_TLX_LOW, high=_TLX_HIGH),
        Item("physical", "Physical demand: how physically demanding was the task?", "physical",
             low=_TLX_LOW, high=_TLX_HIGH),
        Item("temporal", "Temporal demand: how hurried or rushed was the pace of the task?", "temporal",
             low=_TLX_LOW, high=_TLX_HIGH),
        Item("performance", "Performance: how successful were you in accomplishing what you were asked to do?",
             "performance", low="Perfect", high="Failure"),
        Item("effort", "Effort: how hard did you have to work to accomplish your level of performance?", "effort",
             low=_TLX_LOW, high=_TLX_HIGH),
        Item("frustration", "Frustration: how insecure, discouraged, irritated, stressed and annoyed were you?",
             "frustration", low=_TLX_LOW, high=_TLX_HIGH),
    ),
    instructions="For each question: 1 = very low, 7 = very high (for performance: 1 = perfect, 7 = failure).",
    scored="higher = more load",
)  # fmt: skip
"""NASA-TLX on seven points; every subscale reads "higher = more load" (Fig. 9's direction)."""


def _agree(key: str, text: str, scale: str, reverse: bool = False) -> Item:
    return Item(key, text, scale, reverse, low="Strongly disagree", high="Strongly agree")


CONTROL = Questionnaire(
    "control",
    "Perceived control experience",
    (
        _agree("goal_1", "The robot perceives accurately what my goals are.", "goal_understanding"),
        _agree("goal_2", "The robot does not understand what I am trying to accomplish.", "goal_understanding", True),
        _agree("goal_3", "The robot and I are working toward mutually agreed upon goals.", "goal_understanding"),
        _agree("fluency_1", "The robot contributed to the fluency of the interaction.", "fluency"),
        _agree("fluency_2", "The robot and I worked fluently together as a team.", "fluency"),
        _agree("contribution_1", "I had to carry the weight to make the human-robot team better.",
               "robot_contribution", True),
        _agree("contribution_2", "The robot contributed equally to the team performance.", "robot_contribution"),
        _agree("contribution_3", "I was the most important team member on the team.", "robot_contribution", True),
        _agree("contribution_4", "The robot was the most important team member on the team.", "robot_contribution"),
        _agree("ease_1", "The control method made it easy to accomplish the task.", "ease_of_use"),
        _agree("ease_2", "I felt confident controlling the robot.", "ease_of_use"),
        _agree("ease_3", "I could accurately control the robot.", "ease_of_use"),
    ),
    instructions="For each statement: 1 = strongly disagree, 7 = strongly agree. Some statements are worded "
    "positively and some negatively; answer each one as it is written.",
    scored="scored: higher = better, negative statements reversed",
)  # fmt: skip
"""Table 2 of the paper; "robot" is the whole telemanipulation system (the paper's footnote 2)."""

SCALE_TITLES = {
    "mental": "Mental demand", "physical": "Physical demand", "temporal": "Temporal demand",
    "performance": "Performance", "effort": "Effort", "frustration": "Frustration",
    "goal_understanding": "Goal understanding", "fluency": "Fluency", "robot_contribution": "Robot contribution",
    "ease_of_use": "Ease of use",
}  # fmt: skip
"""The name of each scale in figures and tables."""

DEMOGRAPHICS = (
    Field("age", "Age (years)", "int", lo=18, hi=99, required=True),
    Field("gender", "Gender", "choice", ("female", "male", "diverse", "prefer not to say")),
    Field("handedness", "Handedness", "choice", ("right", "left", "both")),
    Field("robots", "Experience with robots", "choice", ("none", "a few times", "regularly", "studied robotics")),
    Field("games", "How often do you play video games?", "choice",
          ("never", "a few times a year", "monthly", "weekly", "daily")),
    Field("similar_study", "Have you taken part in a similar study before?", "choice", ("no", "yes")),
    Field("field", "Field of study or work", "text"),
)  # fmt: skip
"""The demographic survey (the paper reports age, gender, robotics background, earlier studies)."""

SHORT_CONTROL_DESIGNS = ("study2",)
"""Designs whose control questionnaire leaves the goal-understanding items out (Study 2: "for a
fair comparison", Sec. 4.3)."""

_QUESTIONNAIRES = {q.key: q for q in (TLX, CONTROL)}
_CONTROL_WITHOUT_GOAL = replace(CONTROL, items=tuple(i for i in CONTROL.items if i.scale != "goal_understanding"))


def questionnaire(key: str) -> Questionnaire:
    """The questionnaire ``key`` (``"tlx"`` or ``"control"``), with all its items.

    >>> questionnaire("control").scales
    ('goal_understanding', 'fluency', 'robot_contribution', 'ease_of_use')
    """
    if key not in _QUESTIONNAIRES:
        raise UnknownChoiceError("questionnaire", key, _QUESTIONNAIRES)
    return _QUESTIONNAIRES[key]


def condition_questionnaires(design: str, condition: str) -> tuple[Questionnaire, ...]:
    """What a participant answers after ``condition`` in ``design``: TLX and CONTROL; in
    :data:`SHORT_CONTROL_DESIGNS` CONTROL without the goal-understanding items.

    >>> [(q.key, len(q.items)) for q in condition_questionnaires("study2", "assist")]
    [('tlx', 6), ('control', 9)]
    """
    from telecam.study.design import DESIGNS, STUDY_MODES

    if design not in DESIGNS:
        raise UnknownChoiceError("study design", design, DESIGNS)
    if condition not in STUDY_MODES:
        raise UnknownChoiceError("condition", condition, STUDY_MODES)
    return (TLX, _CONTROL_WITHOUT_GOAL) if design in SHORT_CONTROL_DESIGNS else (TLX, CONTROL)


def condition_questionnaire(design: str, condition: str, key: str) -> Questionnaire:
    """The questionnaire ``key`` (``"tlx"``, ``"control"``) as answered after ``condition`` in
    ``design`` (:func:`condition_questionnaires`); an :class:`UnknownChoiceError` for another key.

    >>> len(condition_questionnaire("study2", "manual", "control").items)
    9
    """
    chosen = {q.key: q for q in condition_questionnaires(design, condition)}
    if key not in chosen:
        raise UnknownChoiceError(f"questionnaire of {design}", key, chosen)
    return chosen[key]


def as_int(value: object) -> int | None:
    """``value`` as an int (ints, integral floats and digit strings as a form sends them), else None.

    >>> as_int(" 3 "), as_int(2.0), as_int(True), as_int("2.5")
    (3, 2, None, None)
    """
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, str) and re.fullmatch(r"\s*-?\d+\s*", value):
        return int(value)
    return None


def likert_answer(value: object, where: str, key: str) -> int:
    """``value`` as an answer 1..7 (an integer or its digits); a :class:`DataError` naming ``where`` and ``key``."""
    v = as_int(value)
    if v is None or not LIKERT_MIN <= v <= LIKERT_MAX:
        raise DataError(f"answer must be an integer {LIKERT_MIN}..{LIKERT_MAX}, got {value!r}", where=where, field=key)
    return v


def validate_answers(q: Questionnaire, answers: Mapping[str, object]) -> dict[str, int]:
    """Every item of ``q`` answered with an integer 1..7, nothing else: ``{item key: answer}``
    in item order; a :class:`DataError` names the offending key.

    >>> validate_answers(TLX, dict(mental=2, physical="3", temporal=1, performance=7, effort=4, frustration=1))
    {'mental': 2, 'physical': 3, 'temporal': 1, 'performance': 7, 'effort': 4, 'frustration': 1}
    """
    where = f"questionnaire {q.key}"
    if not isinstance(answers, Mapping):
        raise DataError(f"answers must be a mapping of item to answer, got {type(answers).__name__}", where=where)
    keys = [i.key for i in q.items]
    for k in answers:
        if k not in keys:
            raise DataError(f"unknown item {k!r}; the items are: {', '.join(keys)}", where=where, field=str(k))
    out = {}
    for item in q.items:
        if item.key not in answers or answers[item.key] is None:
            raise DataError(f"not answered (answers {LIKERT_MIN}..{LIKERT_MAX})", where=where, field=item.key)
        out[item.key] = likert_answer(answers[item.key], where, item.key)
    return out


def validate_demographics(answers: Mapping[str, object]) -> dict[str, object]:
    """The answered fields of :data:`DEMOGRAPHICS` (``None`` or ``""``: not answered), each
    checked: ints in range, choices among the choices, text at most 200 characters.

    >>> validate_demographics({"age": "27", "gender": "female", "handedness": "", "field": " physics "})
    {'age': 27, 'gender': 'female', 'field': 'physics'}
    """
    where = "demographics"
    if not isinstance(answers, Mapping):
        raise DataError(f"answers must be a mapping of field to answer, got {type(answers).__name__}", where=where)
    fields = {f.key: f for f in DEMOGRAPHICS}
    for k in answers:
        if k not in fields:
            raise DataError(f"unknown field {k!r}; the fields are: {', '.join(fields)}", where=where, field=str(k))
    out: dict[str, object] = {}
    for f in DEMOGRAPHICS:
        value = answers.get(f.key)
        if value is None or (isinstance(value, str) and not value.strip()):
            if f.required:
                raise DataError("required, not answered", where=where, field=f.key)
            continue
        if f.kind == "int":
            v = as_int(value)
            lo, hi = f.lo if f.lo is not None else -(2**31), f.hi if f.hi is not None else 2**31
            if v is None or not lo <= v <= hi:
                raise DataError(f"must be an integer {f.lo}..{f.hi}, got {value!r}", where=where, field=f.key)
            out[f.key] = v
        elif f.kind == "choice":
            if value not in f.choices:
                raise DataError(f"got {value!r}; choose one of: {', '.join(f.choices)}", where=where, field=f.key)
            out[f.key] = value
        else:
            if not isinstance(value, str) or len(value.strip()) > TEXT_MAX_CHARS:
                raise DataError(f"must be text of at most {TEXT_MAX_CHARS} characters, got {value!r:.60}",
                                where=where, field=f.key)  # fmt: skip
            out[f.key] = value.strip()
    return out


def validate_ranking(conditions: Sequence[str], ranking: Sequence[str]) -> list[str]:
    """``ranking`` (best first) as a list: it must hold every one of ``conditions`` exactly once.

    >>> validate_ranking(["manual", "auto"], ("auto", "manual"))
    ['auto', 'manual']
    """
    where, want = "ranking", sorted(conditions)
    if isinstance(ranking, (str, bytes)) or not isinstance(ranking, Sequence):
        raise DataError(f"must be a list of the conditions best first, got {ranking!r}", where=where)
    for c in ranking:
        if c not in conditions:
            raise DataError(f"unknown condition {c!r}; choose among: {', '.join(want)}", where=where, field=str(c))
    if sorted(ranking) != want:
        raise DataError(f"must rank each of {', '.join(want)} exactly once, got {list(ranking)}", where=where)
    return list(ranking)
