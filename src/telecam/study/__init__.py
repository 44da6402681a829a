"""The simulated user study: participants in the loop, the paper's two studies, their statistics.

See ``docs/study.md``. The analysis (:func:`analyze`, :mod:`telecam.study.stats`, the plots and
the report) takes a plain per-trial table, so a study run with people analyses the same way; it
needs neither the simulator nor torch, so the names below are imported on first use
(``from telecam.study import analyze`` loads only the analysis).
"""

from __future__ import annotations

from telecam._lazy import lazy_exports

_EXPORTS = {
    "analysis": ("analyze", "reference_condition", "visit_map"),
    "design": ("DESIGNS", "StudyDesign", "TrialSpec", "latin_square", "make_design"),
    "measures": ("FIG7_MEASURES", "TRIAL_COLUMNS", "condition_summary", "participant_means", "to_frame"),
    "participant": ("SimulatedParticipant",),
    "perception": ("Belief", "Eye", "PerceptionModel"),
    "pipeline": ("PipelineConfig", "StudyRun", "run_study", "train_on_records", "write_analysis"),
    "runner": ("TrialRun", "make_camera", "run_trial"),
    "scene": ("DECISION_DT", "STUDY_MODES", "Action", "Scene"),
    "stats": ("group_test", "paired_tests", "rm_anova"),
    "styles": ("ARCHETYPES", "Participant", "ParticipantStyle", "draw_participants"),
}
_WHERE = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted(_WHERE)


__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
