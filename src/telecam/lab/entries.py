"""What the station sends for one step, checked against the step before it is stored.

- :func:`trial_entry`: a trial's measures (the columns of :data:`TRIAL_MEASURES`, anything else
  of :data:`telecam.study.measures.TRIAL_COLUMNS` and a ``meta`` object as extras);
- :func:`answer_entry`: a questionnaire's, the demographic survey's or the ranking's answers as
  ``{item: value}`` (the ranking as ``rank_<condition>`` = 1..k, 1 the best).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from telecam.errors import DataError
from telecam.lab.plan import Step, StudyPlan
from telecam.lab.questionnaires import (
    as_int,
    condition_questionnaire,
    validate_answers,
    validate_demographics,
    validate_ranking,
)
from telecam.study.measures import TRIAL_COLUMNS

__all__ = ["ANSWER_KINDS", "TRIAL_EXTRAS", "TRIAL_MEASURES", "answer_entry", "trial_entry"]

TRIAL_MEASURES = (
    "success", "iou", "task_time", "camera_time", "manipulation_time", "pick_time", "place_time",
    "t_auto", "t_manual", "r_auto", "mpai",
)  # fmt: skip
"""The measures of a station trial (see :mod:`telecam.study.measures`): ``success`` true/false,
times in seconds (>= 0), ``iou``, ``r_auto``, ``mpai`` in [0, 1]; each may be null."""
TRIAL_IDENTITY = ("participant", "condition", "task", "repeat", "trial")
"""Keys a trial may repeat from its step (they must agree with it)."""
_SIMULATED_ONLY = ("order", "session", "style")
"""Columns of the simulated study's table that name its runs (the condition's position, demonstration or study
session, the simulated participant's style): the store knows the order, and a station trial is a study trial of
a person."""
TRIAL_EXTRAS = tuple(c for c in TRIAL_COLUMNS if c not in (*TRIAL_MEASURES, *TRIAL_IDENTITY, *_SIMULATED_ONLY))
"""The other columns of the simulated study's table a station trial may carry (numbers, text, bools)."""
ANSWER_KINDS = {"questionnaire": None, "demographics": "demographics", "ranking": "ranking"}
"""Step kinds that take answers, and the questionnaire key they are stored under (``None``: the step's)."""
_SHARES = ("iou", "r_auto", "mpai")


def _measure(value: object, where: str, key: str) -> float | int | None:
    if value is None:
        return None
    if key == "success":
        if isinstance(value, bool) or (isinstance(value, int) and value in (0, 1)):
            return int(value)
        raise DataError(f"must be true, false or null, got {value!r}", where=where, field=key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(float(value)):
        raise DataError(f"must be a finite number or null, got {value!r}", where=where, field=key)
    top = 1.0 if key in _SHARES else math.inf
    if not 0.0 <= float(value) <= top:
        raise DataError(f"must be in [0, {top:g}], got {value!r}", where=where, field=key)
    return float(value)


def _scalar(value: object, where: str, key: str) -> object:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, float)) and math.isfinite(float(value)):
        return value
    raise DataError(f"must be a number, text, true/false or null, got {value!r}", where=where, field=key)


def trial_entry(participant: str, step: Step, measures: Mapping[str, object]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``(measures, extra)`` of trial ``step``: every one of :data:`TRIAL_MEASURES` (missing ones
    ``None``; ``success`` as 0/1) and the extras; a :class:`DataError` names the offending key."""
    where = f"participant {participant} step {step.index}"
    if not isinstance(measures, Mapping):
        raise DataError(f"measures must be a mapping, got {type(measures).__name__}", where=where)
    if step.kind != "trial":
        raise DataError(f"step {step.index} is a {step.kind} step, not a trial", where=where)
    known = {"participant": participant, "condition": step.condition, "task": step.task, "repeat": step.repeat,
             "trial": step.repeat}  # fmt: skip
    row: dict[str, Any] = dict.fromkeys(TRIAL_MEASURES)
    extra: dict[str, Any] = {}
    for key, value in measures.items():
        if key in known:
            if value != known[key]:
                raise DataError(f"is {value!r} but step {step.index} has {known[key]!r}", where=where, field=key)
        elif key in TRIAL_MEASURES:
            row[key] = _measure(value, where, key)
        elif key in TRIAL_EXTRAS:
            extra[key] = _scalar(value, where, key)
        elif key == "meta":
            try:
                extra["meta"] = json.loads(json.dumps(value, allow_nan=False))
            except (TypeError, ValueError) as e:
                raise DataError(f"must be a JSON object ({e})", where=where, field=key) from None
        else:
            raise DataError(f"unknown measure {key!r}; the measures are: {', '.join(TRIAL_MEASURES)} (and "
                            f"{', '.join(TRIAL_EXTRAS)}, meta)", where=where, field=str(key))  # fmt: skip
    return row, extra


def answer_entry(
    plan: StudyPlan, step: Step, questionnaire: str, condition: str | None, answers: Mapping[str, object]
) -> dict[str, object]:
    """The validated ``{item: value}`` of ``answers`` to ``step`` (a questionnaire, demographics
    or ranking step) of ``plan``; ``questionnaire`` must be the step's key, ``condition`` the
    step's condition or ``None``."""
    where = f"participant {plan.participant} step {step.index}"
    if step.kind not in ANSWER_KINDS:
        raise DataError(f"step {step.index} is a {step.kind} step, which takes no answers", where=where)
    expected = step.questionnaire if step.kind == "questionnaire" else ANSWER_KINDS[step.kind]
    if questionnaire != expected:
        raise DataError(f"step {step.index} asks {expected!r}, not {questionnaire!r}", where=where,
                        field="questionnaire")  # fmt: skip
    if condition is not None and condition != step.condition:
        raise DataError(f"step {step.index} is about {step.condition!r}, not {condition!r}", where=where,
                        field="condition")  # fmt: skip
    if step.kind == "demographics":
        return validate_demographics(answers)
    if step.kind == "ranking":
        return ranking_items(plan.order, answers)
    q = condition_questionnaire(plan.design, str(step.condition), str(step.questionnaire))
    return dict(validate_answers(q, answers))


def ranking_items(conditions: tuple[str, ...], answers: Mapping[str, object]) -> dict[str, object]:
    """``{"rank_<condition>": rank}`` (1 = best) from ``{"ranking": [best, ..., worst]}`` or from
    ``{"rank_<condition>": rank}`` itself.

    >>> ranking_items(("manual", "auto"), {"ranking": ["auto", "manual"]})
    {'rank_auto': 1, 'rank_manual': 2}
    >>> ranking_items(("manual", "auto"), {"rank_manual": "2", "rank_auto": 1})
    {'rank_auto': 1, 'rank_manual': 2}
    """
    if not isinstance(answers, Mapping):
        raise DataError(f"answers must be a mapping, got {type(answers).__name__}", where="ranking")
    if set(answers) == {"ranking"}:
        ranking = validate_ranking(conditions, answers["ranking"])  # type: ignore[arg-type]
    else:
        keys = {f"rank_{c}": c for c in conditions}
        for k in answers:
            if k not in keys:
                raise DataError(f"unknown item {k!r}; give ranking, or all of {', '.join(keys)}", where="ranking",
                                field=str(k))  # fmt: skip
        ranks: dict[str, int] = {}
        for k in keys:
            v = as_int(answers.get(k))
            if v is None:
                raise DataError(f"must be a rank 1..{len(keys)}, got {answers.get(k)!r}", where="ranking", field=k)
            ranks[k] = v
        if sorted(ranks.values()) != list(range(1, len(keys) + 1)):
            raise DataError(f"ranks must be 1..{len(keys)}, each once, got {ranks}", where="ranking")
        ranking = validate_ranking(conditions, [keys[k] for k in sorted(ranks, key=ranks.__getitem__)])
    return {f"rank_{c}": i for i, c in enumerate(ranking, start=1)}
