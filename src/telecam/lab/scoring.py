"""The questionnaires' scores: reverse items, scale scores, and a scale's reliability.

An answer ``v`` (1..7) to a reverse item scores ``8 - v``; a scale's score is the mean of its
scored items (for NASA-TLX each subscale's one answer); Cronbach's alpha measures how well a
scale's items agree over the respondents.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING

import numpy as np

from telecam.errors import DataError
from telecam.lab.forms import LIKERT_MAX, LIKERT_MIN, Item, Questionnaire
from telecam.lab.questionnaires import likert_answer, validate_answers

if TYPE_CHECKING:  # pandas only for the type of cronbach_alpha's argument
    import pandas as pd

__all__ = ["cronbach_alpha", "scale_scores", "score_item"]


def score_item(item: Item, value: int) -> int:
    """The score of answer ``value`` (1..7) to ``item``: ``8 - value`` for a reverse item.

    >>> from telecam.lab.questionnaires import CONTROL
    >>> score_item(CONTROL.items[1], 2), score_item(CONTROL.items[0], 2)
    (6, 2)
    """
    v = likert_answer(value, f"item {item.key}", item.key)
    return LIKERT_MAX + LIKERT_MIN - v if item.reverse else v


def scale_scores(q: Questionnaire, answers: Mapping[str, int]) -> dict[str, float]:
    """Per scale of ``q`` the mean of its scored items (reverse items reversed); for TLX one per
    subscale, the answer itself. ``answers`` must answer every item (:func:`validate_answers`).

    >>> from telecam.lab.questionnaires import CONTROL
    >>> scale_scores(CONTROL, {i.key: 7 for i in CONTROL.items})["robot_contribution"]
    4.0
    """
    valid = validate_answers(q, answers)
    return {s: float(np.mean([score_item(i, valid[i.key]) for i in q.items_of(s)])) for s in q.scales}


def cronbach_alpha(items: pd.DataFrame) -> float:
    """Cronbach's alpha of ``items`` (rows respondents, columns the scored items of one scale):
    ``k / (k - 1) * (1 - sum_i var_i / var_total)``, variances with ``ddof=1``, ``var_total`` the
    variance of the respondents' sums. Rows with a missing value are left out; NaN when the sums
    do not vary. A :class:`DataError` for fewer than 2 items or 2 complete rows.

    >>> import pandas as pd
    >>> round(cronbach_alpha(pd.DataFrame({"a": [1, 2, 3, 4], "b": [2, 2, 4, 4], "c": [1, 3, 3, 5]})), 4)
    0.9333
    """
    try:
        data = items.astype(float).dropna()
    except (TypeError, ValueError) as e:
        raise DataError(f"answers must be numbers ({e})", where="cronbach_alpha") from None
    n, k = data.shape
    if k < 2 or n < 2:
        raise DataError(f"needs at least 2 items and 2 complete respondents, got {k} items and {n} rows",
                        where="cronbach_alpha")  # fmt: skip
    values = data.to_numpy(dtype=np.float64)
    total = float(values.sum(axis=1).var(ddof=1))
    if total == 0.0:
        return float("nan")
    return float(k / (k - 1) * (1.0 - values.var(axis=0, ddof=1).sum() / total))
