"""The designs of the paper's two studies: conditions, counterbalancing, trials, initial states.

- **Study 1** (Sec. 4.1): four camera modes, within participants, in a counterbalanced order
  (a balanced Latin square); in every condition the three place tasks, each twice in
  succession, from the task's fixed initial state; each trial starts from its own initial
  viewpoint, drawn once per participant and the same in all four conditions; ``auto`` and
  ``random`` mask the frames of a moving camera (the black screen).
- **Study 2** (Sec. 4.3): ``manual`` against ``assist``, counterbalanced; the ``top-place``
  task four times, the cubes placed at random (the same four layouts in both conditions of a
  participant), the arm and the camera from the same initial state; nothing masked.

Everything is drawn from ``np.random.default_rng([seed, ...])`` keyed by the participant's
index, so a participant's trials do not depend on how many others there are.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Literal

import numpy as np

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import Viewpoint
from telecam.sim.tasks import TASKS

if TYPE_CHECKING:
    from telecam.sim.workplace import Workplace

__all__ = [
    "DESIGNS", "MASKED_MODES", "STUDY_MODES", "StudyDesign", "TrialSpec", "latin_square", "lay_out", "make_design",
    "masks_flights",
]  # fmt: skip

DesignName = Literal["study1", "study2"]
DESIGNS = ("study1", "study2")
STUDY_MODES = ("manual", "random", "dynamic", "auto", "assist")
"""The camera modes a study can compare (those of :mod:`telecam.camera`)."""
MASKED_MODES = ("random", "auto")
"""The modes whose camera flights a masking design (Study 1) blacks out (the paper's black screen)."""


def masks_flights(mode: str, mask: bool) -> bool:
    """Whether ``mode``'s camera flights are blacked out in a design that masks (``mask``: Study 1).

    >>> masks_flights("auto", True), masks_flights("manual", True), masks_flights("auto", False)
    (True, False, False)
    """
    return mask and mode in MASKED_MODES


_VIEW_KEY = 1
_LAYOUT_KEY = 2


def latin_square(k: int) -> list[list[int]]:
    """A balanced Latin square of ``k`` conditions (Williams design): every condition comes in
    every position equally often and, for even ``k``, follows every other exactly once. For odd
    ``k`` it has ``2k`` rows (the square and its mirror).

    >>> latin_square(4)
    [[0, 1, 3, 2], [1, 2, 0, 3], [2, 3, 1, 0], [3, 0, 2, 1]]
    >>> latin_square(2)
    [[0, 1], [1, 0]]
    """
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise ConfigError(f"latin square: need an integer number of conditions >= 1, got {k!r}")
    first, lo, hi = [0], 1, k - 1
    while len(first) < k:
        first.append(lo)
        lo += 1
        if len(first) < k:
            first.append(hi)
            hi -= 1
    rows = [[(c + i) % k for c in first] for i in range(k)]
    if k % 2 == 1 and k > 1:
        rows += [row[::-1] for row in rows]
    return rows


@dataclass(frozen=True)
class TrialSpec:
    """One trial of a condition: ``task``, its ``repeat`` (1-based), the initial ``view``
    (``None``: the task's) and the ``layout_seed`` of a random cube layout (``None``: fixed)."""

    task: str
    repeat: int
    view: Viewpoint | None = None
    layout_seed: int | None = None

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise UnknownChoiceError("task", self.task, TASKS)
        if isinstance(self.repeat, bool) or not isinstance(self.repeat, int) or self.repeat < 1:
            raise ConfigError(f"trial spec: repeat must be an integer >= 1, got {self.repeat!r}")
        if self.view is not None and not isinstance(self.view, Viewpoint):
            raise ConfigError(f"trial spec: view must be a Viewpoint, got {type(self.view).__name__}")
        seed = self.layout_seed
        if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
            raise ConfigError(f"trial spec: layout_seed must be an integer >= 0, got {seed!r}")


def lay_out(wp: Workplace, spec: TrialSpec) -> None:
    """Reset ``wp`` for a new trial of ``spec``: its cube layout (``layout_seed``; ``None``: the
    task's fixed one) and initial view (``None``: the task's). The simulated study and the
    studies with people lay their trials out with this."""
    wp.reset(spec.layout_seed, randomize=spec.layout_seed is not None, view=spec.view)


@dataclass(frozen=True)
class StudyDesign:
    """A within-participants design: ``modes`` (the conditions), ``tasks`` done ``trials`` times
    each per condition, ``participants``, ``seed``; ``randomize`` the cube layouts (Study 2),
    ``mask`` the moving camera in ``auto`` and ``random`` (Study 1), ``random_views`` start each
    trial from its own drawn view (Study 1)."""

    name: str
    modes: tuple[str, ...]
    tasks: tuple[str, ...]
    trials: int
    participants: int
    seed: int = 0
    randomize: bool = False
    mask: bool = True
    random_views: bool = True
    region: FeasibleRegion = DEFAULT_REGION

    def __post_init__(self) -> None:
        if not self.modes or len(set(self.modes)) != len(self.modes):
            raise ConfigError(f"study design: modes must be distinct and not empty, got {list(self.modes)}")
        for m in self.modes:
            if m not in STUDY_MODES:
                raise UnknownChoiceError("camera mode", m, STUDY_MODES)
        for t in self.tasks:
            if t not in TASKS:
                raise UnknownChoiceError("task", t, TASKS)
        if not self.tasks:
            raise ConfigError("study design: needs at least one task")
        for name in ("trials", "participants", "seed"):
            v = getattr(self, name)
            low = 0 if name == "seed" else 1
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ConfigError(f"study design: {name} must be an integer >= {low}, got {v!r}")

    @property
    def trials_per_participant(self) -> int:
        return len(self.modes) * len(self.tasks) * self.trials

    def order(self, participant: int) -> tuple[str, ...]:
        """The order of the conditions for participant ``participant`` (0-based): row
        ``participant mod rows`` of :func:`latin_square`."""
        rows = latin_square(len(self.modes))
        return tuple(self.modes[i] for i in rows[participant % len(rows)])

    def trial_specs(self, participant: int) -> tuple[TrialSpec, ...]:
        """The trials of one condition for ``participant`` (the same list in every condition)."""
        views = np.random.default_rng([self.seed, participant, _VIEW_KEY])
        layouts = np.random.default_rng([self.seed, participant, _LAYOUT_KEY])
        out = []
        for task in self.tasks:
            for repeat in range(1, self.trials + 1):
                view = None
                if self.random_views:
                    theta, phi = self.region.sample(views)
                    view = Viewpoint(float(theta), float(phi), self.region.radius)
                seed = int(layouts.integers(2**31)) if self.randomize else None
                out.append(TrialSpec(task, repeat, view, seed))
        return tuple(out)


_DEFAULTS: dict[str, StudyDesign] = {
    "study1": StudyDesign(
        "study1", ("manual", "random", "dynamic", "auto"), ("top-place", "side-place", "top-side-place"), 2, 24
    ),
    "study2": StudyDesign(
        "study2", ("manual", "assist"), ("top-place",), 4, 18, randomize=True, mask=False, random_views=False
    ),
}


def make_design(
    name: str,
    *,
    participants: int | None = None,
    trials: int | None = None,
    modes: tuple[str, ...] | None = None,
    tasks: tuple[str, ...] | None = None,
    seed: int = 0,
) -> StudyDesign:
    """The paper's design ``name`` (``study1`` or ``study2``), with any of its numbers changed.

    >>> d = make_design("study1")
    >>> d.participants, d.trials_per_participant, d.order(1)
    (24, 24, ('random', 'dynamic', 'manual', 'auto'))
    """
    if name not in _DEFAULTS:
        raise UnknownChoiceError("study design", name, DESIGNS)
    base = _DEFAULTS[name]
    changes: dict[str, object] = {"seed": seed}
    if participants is not None:
        changes["participants"] = participants
    if trials is not None:
        changes["trials"] = trials
    if modes is not None:
        changes["modes"] = tuple(modes)
    if tasks is not None:
        changes["tasks"] = tuple(tasks)
    return replace(base, **changes)  # type: ignore[arg-type]
