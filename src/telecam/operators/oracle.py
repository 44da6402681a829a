"""The ceiling: what an oracle that knows the operator's rule would predict, and its error.

The oracle knows the phase (which the history shows), the family of good views and the
operator's choice probabilities (all stored in ``meta`` by :func:`telecam.operators.generate`),
and predicts the centre of the most likely mode. It never looks at the trajectory. What
it still gets wrong is irreducible: the operator's random choice among modes and the
noise around the centre they chose.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState
from telecam.errors import DataError
from telecam.geometry.distance import angle_between
from telecam.geometry.spherical import deg, rad, spherical_to_directions, unit

__all__ = [
    "ceiling",
    "current_view_errors",
    "error_summary",
    "mean_view",
    "mode_directions",
    "operator_modes",
    "oracle_view",
    "view_errors",
]


def operator_modes(seq: ControlSequence) -> NDArray[np.float64]:
    """The operator's feasible modes ``(M, 3)``, rows ``[theta_deg, phi_deg, probability]``, from
    ``seq.meta["modes"]``; a :class:`~telecam.errors.DataError` where a record has none."""
    modes = seq.meta.get("modes") if isinstance(seq.meta, dict) else None
    try:
        arr = np.asarray(modes, dtype=np.float64)
    except (TypeError, ValueError):
        arr = np.zeros((0, 3))
    if arr.ndim != 2 or arr.shape[0] < 1 or arr.shape[1] != 3 or not np.all(np.isfinite(arr)):
        raise DataError(
            "no operator modes [[theta_deg, phi_deg, probability], ...]; only records from telecam.operators have them",
            where=seq.id,
            field="meta.modes",
        )
    return arr


def mode_directions(modes: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Modes ``(M, 3)`` rows ``[theta_deg, phi_deg, probability]`` as unit directions ``(M, 3)`` and
    choice probabilities ``(M,)`` that sum to 1.

    >>> d, p = mode_directions(np.array([[90.0, 0.0, 3.0], [0.0, 0.0, 1.0]]))
    >>> d.round(6).tolist(), p.tolist()
    ([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]], [0.75, 0.25])
    """
    return spherical_to_directions(rad(modes[:, 0]), rad(modes[:, 1])), modes[:, 2] / modes[:, 2].sum()


def oracle_view(seq: ControlSequence) -> NDArray[np.float64]:
    """Unit direction ``(3,)`` (world-aligned, from the target) of the most likely mode's centre.

    >>> from telecam.operators.simulate import generate
    >>> seq = generate(1, seed=0)[0]
    >>> bool(np.isclose(np.linalg.norm(oracle_view(seq)), 1.0))
    True
    """
    dirs, p = mode_directions(operator_modes(seq))
    return dirs[int(np.argmax(p))]


def mean_view(seq: ControlSequence) -> NDArray[np.float64]:
    """Unit direction ``(3,)`` of the probability-weighted mean of the mode centres: what a
    regression that knows the rule would predict (the best single view under squared error,
    which falls between the modes when the choice is uncertain).

    >>> from telecam.operators.simulate import generate
    >>> seq = generate(1, seed=0)[0]
    >>> bool(np.isclose(np.linalg.norm(mean_view(seq)), 1.0))
    True
    """
    dirs, p = mode_directions(operator_modes(seq))
    return unit(p @ dirs)


def view_errors(
    seqs: Iterable[ControlSequence], predict: Callable[[ControlSequence], NDArray[np.float64]]
) -> NDArray[np.float64]:
    """Angles (degrees, shape ``(n,)``) between ``predict(seq)`` (a direction ``(3,)``) and
    ``tau_K`` (last trajectory row minus the target), over the successful sequences."""
    errors = [float(deg(angle_between(unit(predict(s)), unit(s.final_offset)))) for s in seqs if s.success]
    return np.asarray(errors, dtype=np.float64)


def error_summary(errors: Sequence[float] | NDArray[np.float64]) -> dict[str, Any]:
    """The model's evaluation summary (:func:`telecam.training.evaluate.summarize`: ``within_*`` in
    percent, ``sd_deg`` the sample SD) of errors in degrees, so a ceiling sits beside the model.

    >>> error_summary([5.0, 15.0])["within_10"]
    50.0
    """
    from telecam.training.evaluate import summarize

    e = np.asarray(errors, dtype=np.float64)
    if e.size == 0:
        raise DataError("no successful sequences to evaluate")
    return summarize(e)


def ceiling(seqs: Iterable[ControlSequence]) -> dict[str, Any]:
    """The oracle's error summary over the successful sequences (see :func:`error_summary`)."""
    return error_summary(view_errors(seqs, oracle_view))


def current_view_errors(seqs: Iterable[ControlSequence]) -> NDArray[np.float64]:
    """The naive baseline: errors (degrees) of predicting that the camera stays at ``v_cur``."""
    return view_errors(seqs, lambda s: ManipulationState.of(s).view_offset)
