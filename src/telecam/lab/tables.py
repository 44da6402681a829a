"""The study's tables read back as DataFrames (the read side of :class:`~telecam.lab.store.StudyStore`).

- :func:`trial_table`: one row per stored trial, ready for :func:`telecam.study.analysis.analyze`;
- :func:`answers_table`: the answers, long (one row per answered item);
- :func:`progress_table`: one row per participant: how far they got.

``completed_only``: only the rows of completed steps (:func:`~telecam.lab.schema.completed_clause`).
"""

from __future__ import annotations

import json
import sqlite3
from typing import TYPE_CHECKING

from telecam.lab.entries import TRIAL_MEASURES
from telecam.lab.plan import StudyPlan
from telecam.lab.schema import completed_clause

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["ANSWER_COLUMNS", "PROGRESS_COLUMNS", "answers_table", "progress_table", "trial_table"]

ANSWER_COLUMNS = ("participant", "step", "questionnaire", "condition", "item", "value", "answered_at")
"""The columns of :func:`answers_table`."""
PROGRESS_COLUMNS = ("participant", "design", "number", "order", "progress", "steps", "finished", "next_kind",
                    "next_condition", "started_at")  # fmt: skip
"""The columns of :func:`progress_table`."""
_TRIAL_HEAD = ("participant", "step", "condition", "order", "task", "repeat", "trial", *TRIAL_MEASURES)


def trial_table(conn: sqlite3.Connection, completed_only: bool = True) -> pd.DataFrame:
    """One row per stored trial: participant, step, condition, order (the condition's 1-based
    position in the participant's order), task, repeat, trial (= repeat, as in the simulated
    study's table), the measures (``success`` a bool or None), the ``extra`` columns (sorted),
    recorded_at; in the order the participants began, then by step."""
    import pandas as pd

    cols = ("participant", "step", "condition", "task", "repeat", *TRIAL_MEASURES, "extra", "recorded_at")
    rows = conn.execute(
        f"SELECT t.{', t.'.join(cols)}, p.condition_order FROM study_trials t "
        "JOIN study_participants p USING (participant)" + completed_clause("t", completed_only)
        + " ORDER BY p.rowid, t.step"
    ).fetchall()  # fmt: skip
    records = []
    for r in rows:
        rec = dict(zip(cols, r[:-1], strict=True))
        rec["order"] = json.loads(r[-1]).index(rec["condition"]) + 1
        rec["trial"] = rec["repeat"]
        rec["success"] = None if rec["success"] is None else bool(rec["success"])
        rec.update(json.loads(rec.pop("extra")))
        records.append(rec)
    extras = sorted({k for r in records for k in r} - {*_TRIAL_HEAD, "recorded_at"})
    frame = pd.DataFrame(records, columns=[*_TRIAL_HEAD, *extras, "recorded_at"])
    return frame.astype({"success": "object"})


def answers_table(conn: sqlite3.Connection, completed_only: bool = True) -> pd.DataFrame:
    """The answers, long (:data:`ANSWER_COLUMNS`), in the order they were given."""
    import pandas as pd

    rows = conn.execute(
        f"SELECT a.{', a.'.join(ANSWER_COLUMNS)} FROM study_answers a JOIN study_participants p USING (participant)"
        + completed_clause("a", completed_only) + " ORDER BY p.rowid, a.step, a.rowid"
    ).fetchall()  # fmt: skip
    return pd.DataFrame(rows, columns=list(ANSWER_COLUMNS))


def progress_table(conn: sqlite3.Connection) -> pd.DataFrame:
    """One row per participant, in the order they began (:data:`PROGRESS_COLUMNS`): ``order``
    the conditions in the participant's order, ``progress`` the next step's index, ``steps`` the
    plan's length, ``finished`` (progress reached the ``done`` step), ``next_kind`` and
    ``next_condition`` (the next step's kind and condition; ``None`` when finished, the condition
    also for a step without one), ``started_at`` (Unix seconds)."""
    import pandas as pd

    rows = conn.execute(
        "SELECT p.participant, p.design, p.number, p.plan, p.started_at, "
        "(SELECT count(*) FROM study_progress g WHERE g.participant = p.participant) "
        "FROM study_participants p ORDER BY p.rowid"
    ).fetchall()
    out = []
    for participant, design, number, plan_json, started, progress in rows:
        plan = StudyPlan.from_dict(json.loads(plan_json))
        done = progress >= plan.done_index
        following = None if done else plan.steps[progress]
        kind, condition = (None, None) if following is None else (following.kind, following.condition)
        values = (participant, design, number, list(plan.order), progress, len(plan.steps), done, kind, condition,
                  started)  # fmt: skip
        out.append(dict(zip(PROGRESS_COLUMNS, values, strict=True)))
    frame = pd.DataFrame(out, columns=list(PROGRESS_COLUMNS))
    for col in ("next_kind", "next_condition"):  # None, not NaN
        frame[col] = pd.Series([r[col] for r in out], index=frame.index, dtype=object)
    return frame
