"""Studies with people: the paper's Study 1 and Study 2 run in the browser station, then analysed.

See ``docs/lab.md``. The parts, one concept each:

- :mod:`telecam.lab.forms` (items, questionnaires, survey fields) and
  :mod:`telecam.lab.questionnaires`: NASA-TLX and the perceived-control statements of the paper's
  Table 2 (seven-point items), the demographic survey, the preference ranking, and the
  validation of the answers; :mod:`telecam.lab.scoring`: reverse scoring, scale scores,
  Cronbach's alpha;
- :mod:`telecam.lab.plan`: one participant's protocol as a list of steps (tutorials, trials,
  questionnaires, breaks, demographics, ranking) in the counterbalanced order of
  :mod:`telecam.study.design`;
- :mod:`telecam.lab.store` (with :mod:`~telecam.lab.entries`, what a step accepts,
  :mod:`~telecam.lab.schema`, the SQL, and :mod:`~telecam.lab.tables`, the tables read back as
  DataFrames): the study's tables in the station's SQLite database (progress, trials, answers),
  one transaction per call, so a closed browser loses nothing;
- :mod:`telecam.lab.analysis` and :mod:`telecam.lab.report`: ``telecam report``: the analysis of
  the simulated study (:func:`telecam.study.analysis.analyze`, :mod:`telecam.study.stats`) on the
  stored trials, plus the questionnaires, the ranking and the demographics, as JSON, PNG and one
  HTML page.

The names below are imported on first use (the plan pulls in the study design, the store and the
report pandas and matplotlib).
"""

from __future__ import annotations

from telecam._lazy import lazy_exports

_EXPORTS = {
    "plan": ("STEP_KINDS", "Step", "StudyPlan", "make_plan", "parse_participant"),
    "questionnaires": (
        "CONTROL",
        "DEMOGRAPHICS",
        "LIKERT_MAX",
        "LIKERT_MIN",
        "SCALE_TITLES",
        "TLX",
        "Field",
        "Item",
        "Questionnaire",
        "condition_questionnaires",
        "questionnaire",
        "validate_answers",
        "validate_demographics",
        "validate_ranking",
    ),
    "scoring": ("cronbach_alpha", "scale_scores", "score_item"),
    "analysis": ("INCLUSION_RULE", "analyze_study"),
    "report": ("write_study_report",),
    "store": ("StudyStore",),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_WHERE)


__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
