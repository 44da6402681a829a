"""The paper's two user studies: the shared design, measures, statistics and report, and the
simulated participants (:mod:`telecam.study.simulated`); the studies with people are :mod:`telecam.lab`.

See ``docs/study.md``. Shared by every study: :mod:`~telecam.study.design` (conditions,
counterbalancing, trials, how a trial is laid out), :mod:`~telecam.study.measures`,
:mod:`~telecam.study.stats`, :mod:`~telecam.study.analysis`, :mod:`~telecam.study.plots` and
:mod:`~telecam.study.report`. The analysis (:func:`analyze`, :mod:`telecam.study.stats`, the plots and
the report) takes a plain per-trial table, so a study run with people analyses the same way; it
needs neither the simulator nor torch, so the names below are imported on first use
(``from telecam.study import analyze`` loads only the analysis).
"""

from __future__ import annotations

from telecam._lazy import lazy_exports

_EXPORTS = {
    "analysis": ("analyze", "reference_condition", "visit_map"),
    "design": ("DESIGNS", "STUDY_MODES", "StudyDesign", "TrialSpec", "latin_square", "lay_out", "make_design"),
    "measures": ("FIG7_MEASURES", "TRIAL_COLUMNS", "condition_summary", "participant_means", "to_frame"),
    "report": ("write_analysis", "write_report"),
    "simulated.participant": ("SimulatedParticipant",),
    "simulated.perception": ("Belief", "Eye", "PerceptionModel"),
    "simulated.pipeline": ("PipelineConfig", "StudyRun", "run_study", "train_on_records"),
    "simulated.runner": ("TrialRun", "make_camera", "run_trial"),
    "simulated.scene": ("DECISION_DT", "Action", "Scene"),
    "stats": ("group_test", "paired_tests", "rm_anova"),
    "simulated.styles": ("ARCHETYPES", "Participant", "ParticipantStyle", "draw_participants"),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_WHERE)


__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
