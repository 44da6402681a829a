"""The analysis of a study run with people (paper Sec. 4.2, 4.4), from its :class:`StudyStore`.

:func:`load_study` reads one design's tables once (a :class:`StudyData`); :func:`analyze_study`
returns, from it, one JSON-ready dict: the keys of
:func:`telecam.study.analysis.analyze` on the stored trials (``modes``: Fig. 7; ``tests``: RM-ANOVA
and Bonferroni-corrected paired t-tests of the reference condition; ``assist``: r_Auto, the G_A /
G_M split, Tables 3 and 4) and

- ``questionnaires``: per scale (the six TLX subscales, the control-experience scales) the score
  of every participant in every condition, the mean / SD / n per condition (Fig. 6, 9, 10), the
  tests: Study 1 the one-way RM-ANOVA and the paired t-tests of ``auto`` against each other
  condition, Bonferroni over those three (the paper's "multiplying the p value by 3"), except
  goal understanding, which the paper reports uncorrected: ``p_used`` names the p the stars
  follow; Study 2 the paired t-test of ``assist`` against ``manual``, overall and within G_A
  and G_M; ``alpha``: Cronbach's alpha per control scale over all participant x condition
  responses (reverse items reversed), and for ``tlx`` over its six subscales (a TLX subscale is
  one item: the internal consistency of the questionnaire as one workload scale);
- ``ranking`` (Study 1, Fig. 8): per condition how many participants ranked it 1st, 2nd, ...;
- ``demographics``: age (mean, SD, range), counts per answer of each choice;
- ``progress``: every participant, finished or not, with how far they got.

:data:`INCLUSION_RULE` says which data count.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from telecam.errors import DataError
from telecam.lab.plan import RANKED_DESIGNS
from telecam.lab.questionnaires import (
    CONTROL,
    DEMOGRAPHICS,
    SCALE_TITLES,
    TLX,
    Item,
    condition_questionnaire,
    condition_questionnaires,
)
from telecam.lab.scoring import cronbach_alpha, scale_scores, score_item
from telecam.lab.store import StudyStore
from telecam.study.analysis import analyze, reference_condition
from telecam.study.measures import condition_summary, participant_means
from telecam.study.stats import mean_sd, paired_tests, rm_anova

__all__ = [
    "ANOVA_DESIGNS",
    "GROUPED_DESIGNS",
    "INCLUSION_RULE",
    "UNCORRECTED_SCALES",
    "StudyData",
    "analyze_study",
    "load_study",
    "questionnaire_scores",
    "scored_items",
]

INCLUSION_RULE = (
    "A step counts once it is completed (its trial or answers stored and the station moved on). Every completed "
    "trial counts in the per-condition measures (Fig. 7) and every completed questionnaire in the score summaries "
    "and in Cronbach's alpha; a test (RM-ANOVA, paired t-test) needs a participant's value in every condition it "
    "compares, so it uses the participants who completed those conditions; G_A / G_M are formed from the "
    "participants with assist trials; the ranking and demographics count whoever answered them."
)
PARTICIPANT_MEASURES = ("pick_time", "place_time", "task_time")
"""Trial measures whose per-participant means the result carries (Fig. 10(b))."""
ANOVA_DESIGNS = ("study1",)
"""Designs analysed with the RM-ANOVA and the Bonferroni-corrected t-tests (Sec. 4.2); the others
with paired t-tests alone (Sec. 4.4)."""
GROUPED_DESIGNS = ("study2",)
"""Designs whose questionnaires are also analysed within G_A and G_M (Sec. 4.4; Figs. 9, 10),
the groups empty while no participant has assist trials."""
UNCORRECTED_SCALES = ("goal_understanding",)
"""Scales whose Study 1 p values the paper reports without the Bonferroni factor (Sec. 4.2)."""


def questionnaire_scores(answers: pd.DataFrame, design: str) -> pd.DataFrame:
    """One row per (participant, condition) with each scale's score as a column (the mean of its
    scored items; TLX subscales the answer), from :meth:`StudyStore.answers_table`."""
    rows: dict[tuple[str, str], dict[str, Any]] = {}
    part = answers[answers["questionnaire"].isin(["tlx", "control"])]
    for (pid, cond, key), group in part.groupby(["participant", "condition", "questionnaire"], sort=False):
        q = condition_questionnaire(design, str(cond), str(key))
        values = {str(k): int(v) for k, v in zip(group["item"], group["value"], strict=True)}
        entry = rows.setdefault((str(pid), str(cond)), {"participant": str(pid), "condition": str(cond)})
        entry.update(scale_scores(q, values))
    return pd.DataFrame(list(rows.values()), columns=None if rows else ["participant", "condition"])


def _by_participant(frame: pd.DataFrame, column: str) -> dict[str, dict[str, float]]:
    """``{participant: {condition: mean of column}}`` over the rows of ``frame`` (4 decimals;
    conditions without a value left out)."""
    table = frame.pivot_table(index="participant", columns="condition", values=column, aggfunc="mean")
    return {str(p): {str(c): round(float(v), 4) for c, v in row.dropna().items()} for p, row in table.iterrows()}


def _alpha_items(scale: str) -> tuple[str, tuple[Item, ...]]:
    """The questionnaire and the items of an alpha ``scale``: a control scale, or ``"tlx"``."""
    return ("tlx", TLX.items) if scale == "tlx" else ("control", CONTROL.items_of(scale))


def scored_items(answers: pd.DataFrame, scale: str) -> pd.DataFrame:
    """Rows (participant, condition) x the scored items of ``scale`` (reverse items reversed): a
    control scale, or ``"tlx"`` (its six subscales as the items of one workload scale); the input
    of :func:`~telecam.lab.scoring.cronbach_alpha`."""
    key, chosen = _alpha_items(scale)
    items = {i.key: i for i in chosen}
    part = answers[(answers["questionnaire"] == key) & answers["item"].isin(list(items))].copy()
    part["score"] = [score_item(items[k], int(v)) for k, v in zip(part["item"], part["value"], strict=True)]
    table = part.pivot_table(index=["participant", "condition"], columns="item", values="score", aggfunc="first")
    return table.reindex(columns=list(items))


def _alpha(answers: pd.DataFrame, scale: str) -> dict[str, Any]:
    table = scored_items(answers, scale).dropna()
    out: dict[str, Any] = {"items": len(_alpha_items(scale)[1]), "responses": len(table), "alpha": None}
    if len(table) >= 2:
        value = cronbach_alpha(table)
        out["alpha"] = round(value, 4) if np.isfinite(value) else None
    return out


def _scale(
    wide: pd.DataFrame, scale: str, conds: Sequence[str], ref: str, groups: Mapping[str, Sequence[str]], anova: bool
) -> dict[str, Any]:
    sub = wide[["participant", "condition", scale]].dropna()
    table = participant_means(sub, scale, conds)
    scores = _by_participant(sub, scale)
    summary = condition_summary(sub, conds, (scale,))
    out: dict[str, Any] = {
        "title": SCALE_TITLES.get(scale, scale),
        "scores": scores,
        "summary": {c: {"mean": s[scale], "sd": s[f"{scale}_sd"], "n": s["n"]} for c, s in summary.items()},
        "p_used": "p" if anova and scale in UNCORRECTED_SCALES else "p_bonferroni",
    }
    if anova:
        out["anova"] = rm_anova(table)
    out["pairs"] = paired_tests(table, ref, conds)
    if groups:
        out["groups"] = {}
        for name, ids in groups.items():
            part = sub[sub["participant"].isin(ids)]
            out["groups"][name] = {
                "summary": {c: {"mean": s[scale], "sd": s[f"{scale}_sd"], "n": s["n"]}
                            for c, s in condition_summary(part, conds, (scale,)).items()},
                "pairs": paired_tests(table[table.index.isin(ids)], ref, conds),
            }  # fmt: skip
    return out


def _ranking(answers: pd.DataFrame, conds: Sequence[str]) -> dict[str, Any]:
    part = answers[answers["questionnaire"] == "ranking"]
    ranks = part.pivot_table(index="participant", columns="item", values="value", aggfunc="first")
    k = len(conds)
    counts = {c: [int((ranks.get(f"rank_{c}", pd.Series(dtype=float)) == r).sum()) for r in range(1, k + 1)]
              for c in conds}  # fmt: skip
    mean = {c: round(float(ranks[f"rank_{c}"].mean()), 4) if f"rank_{c}" in ranks else None for c in conds}
    return {"n": len(ranks), "counts": counts, "first": {c: v[0] for c, v in counts.items()}, "mean_rank": mean}


def _demographics(answers: pd.DataFrame) -> dict[str, Any]:
    part = answers[answers["questionnaire"] == "demographics"]
    n = int(part["participant"].nunique())
    out: dict[str, Any] = {"n": n}
    for f in DEMOGRAPHICS:
        values = part.loc[part["item"] == f.key, "value"]
        if f.kind == "int":
            v = pd.to_numeric(values, errors="coerce").dropna()
            mean, sd = mean_sd(v, 2)
            out[f.key] = {"n": len(v), "mean": mean, "sd": sd, "min": int(v.min()) if len(v) else None,
                          "max": int(v.max()) if len(v) else None}  # fmt: skip
        elif f.kind == "choice":
            out[f.key] = {c: int((values == c).sum()) for c in f.choices} | {"not answered": n - len(values)}
        else:
            out[f.key] = {"answered": len(values)}
    return out


def _progress(data: StudyData) -> list[dict[str, Any]]:
    trials, answers = data.trials, data.answers
    out = []
    for row in data.progress.to_dict("records"):
        pid, kind, cond = row["participant"], row["next_kind"], row["next_condition"]
        out.append({
            "participant": pid, "order": row["order"], "progress": int(row["progress"]), "steps": int(row["steps"]),
            "finished": bool(row["finished"]), "next": None if kind is None else kind + (f" ({cond})" if cond else ""),
            "trials": int((trials["participant"] == pid).sum()) if len(trials) else 0,
            "answered_steps": int(answers.loc[answers["participant"] == pid, "step"].nunique()) if len(answers) else 0,
        })  # fmt: skip
    return out


@dataclass(frozen=True, eq=False)
class StudyData:
    """One design's data as stored, read once (:func:`load_study`): its ``design``, ``source``
    (the database), ``conditions`` (the design's, those in some participant's order),
    ``progress`` (its rows of :meth:`StudyStore.progress_table`), ``trials`` and ``answers`` (its
    participants' rows of :meth:`StudyStore.trial_table` and :meth:`StudyStore.answers_table`)."""

    design: str
    source: str
    conditions: tuple[str, ...]
    progress: pd.DataFrame
    trials: pd.DataFrame
    answers: pd.DataFrame

    def __post_init__(self) -> None:
        if not self.conditions:
            raise DataError(f"no conditions of {self.design} in the participants' orders", where=self.source)
        for name in ("progress", "trials", "answers"):
            frame = getattr(self, name)
            if not frame.empty and set(frame["participant"]) - set(self.progress["participant"]):
                raise DataError(f"{name} of participants outside {self.design}", where=self.source)


def load_study(store: StudyStore, design: str | None = None) -> StudyData:
    """The data of ``design`` in ``store`` (each table read once); ``design`` is needed only
    when the database holds participants of both designs. A :class:`DataError` for a database
    with no participants, or none of ``design``."""
    from telecam.study.design import make_design

    table = store.progress_table()
    if table.empty:
        raise DataError("no study in this database (no participants)", where=str(store.path))
    designs = sorted(set(table["design"]))
    if design is None:
        if len(designs) > 1:
            raise DataError(f"the database holds {', '.join(designs)}; choose one with --design", where=str(store.path))
        design = designs[0]
    elif design not in designs:
        raise DataError(f"no {design} participants; the database holds {', '.join(designs)}", where=str(store.path))
    progress = table[table["design"] == design].reset_index(drop=True)
    ids = set(progress["participant"])
    present = {c for order in progress["order"] for c in order}
    conds = tuple(c for c in make_design(design).modes if c in present)
    trials, answers = store.trial_table(), store.answers_table()
    trials, answers = trials[trials["participant"].isin(ids)], answers[answers["participant"].isin(ids)]
    return StudyData(design, str(store.path), conds, progress, trials, answers)


def analyze_study(store: StudyStore | StudyData, design: str | None = None) -> dict[str, Any]:
    """The study's results (see the module docstring), from the data :func:`load_study` reads
    from ``store`` (``design`` as there), or from that data itself (``design`` then unused)."""
    data = store if isinstance(store, StudyData) else load_study(store, design)
    design, conds, trials, answers = data.design, list(data.conditions), data.trials, data.answers
    result: dict[str, Any] = {"design": design, "source": data.source, **analyze(trials, conditions=conds)}
    progress = _progress(data)
    result["participant_means"] = {
        m: _by_participant(trials, m) for m in PARTICIPANT_MEASURES
        if m in trials.columns and pd.to_numeric(trials[m], errors="coerce").notna().any()
    }  # fmt: skip
    result["progress"] = progress
    result["finished"] = sum(p["finished"] for p in progress)
    result["rule"] = INCLUSION_RULE
    ref = reference_condition(conds)
    assist = result.get("assist") or {}
    groups = {k: assist.get(k, []) for k in ("G_A", "G_M")} if design in GROUPED_DESIGNS else {}
    wide, anova = questionnaire_scores(answers, design), design in ANOVA_DESIGNS
    scales = [s for q in condition_questionnaires(design, conds[0]) for s in q.scales]
    result["questionnaires"] = {
        "reference": ref,
        "scales": {s: _scale(wide, s, conds, ref, groups, anova) for s in scales if s in wide.columns},
        "alpha": {s: _alpha(answers, s) for s in ("tlx", *scales) if s == "tlx" or s in CONTROL.scales},
    }
    if design in RANKED_DESIGNS:
        result["ranking"] = _ranking(answers, conds)
    result["demographics"] = _demographics(answers)
    return result
