"""Pictures of what the model thinks: every candidate's score at a request, as a figure or a Rerun
recording (matplotlib and rerun-sdk are imported inside the functions)."""

from telecam.explain.figure import MARKS, explanation_figure, plot_explanation
from telecam.explain.recording import score_colours, write_recording
from telecam.explain.scores import Explanation, equal_area, explain

__all__ = [
    "MARKS",
    "Explanation",
    "equal_area",
    "explain",
    "explanation_figure",
    "plot_explanation",
    "score_colours",
    "write_recording",
]
