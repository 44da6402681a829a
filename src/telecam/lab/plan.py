"""One participant's protocol (paper Sec. 4.1, 4.3) as a list of steps the station walks through.

``make_plan(design, participant)`` lays out, in order:

1. ``intro``;
2. for each condition, in the participant's counterbalanced order (row ``number`` of the balanced
   Latin square of :func:`telecam.study.design.latin_square`, ``number`` the ID's trailing
   integer): a ``tutorial`` of its camera mode, its ``trial`` steps, one ``questionnaire`` step
   per :func:`~telecam.lab.questionnaires.condition_questionnaires` entry, and a ``break``
   (none after the last condition);
3. ``demographics``, ``ranking`` (Study 1 only: the paper ranked the four modes), ``done``.

The trials of a condition are those of :meth:`telecam.study.design.StudyDesign.trial_specs`, the
same in every condition of a participant: Study 1 the three place tasks each twice in succession,
each from its own initial viewpoint (drawn once per participant); Study 2 ``top-place`` four
times, each with its own random cube layout (``layout_seed`` for
:func:`telecam.sim.tasks.random_spec`) and the task's initial view.

Tutorials: the paper taught Study 1's three ways of controlling the camera on fixed tasks
(Manu-Cam on top-place, Dyna-Cam on side-place, Auto-Cam on top-side-place, about 5 minutes each;
Rand-Cam works like Auto-Cam for the user) and gave 8 and 4 minutes to Manu-Cam and Assist-Cam
in Study 2. Each condition here has its own tutorial step with that task (a condition without
one: the design's first task) and ``minutes``.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

from telecam.errors import ConfigError, DataError, UnknownChoiceError
from telecam.lab.questionnaires import condition_questionnaires

__all__ = ["STEP_KINDS", "Step", "StudyPlan", "make_plan", "parse_participant"]

STEP_KINDS = ("intro", "tutorial", "trial", "questionnaire", "break", "demographics", "ranking", "done")
"""What a step asks of the participant."""
RANKED_DESIGNS = ("study1",)
"""Designs whose participants rank the conditions at the end (Fig. 8)."""
TUTORIAL_TASKS = {
    "study1": {"manual": "top-place", "dynamic": "side-place", "auto": "top-side-place", "random": "top-side-place"},
    "study2": {"manual": "top-place", "assist": "top-place"},
}
"""The task each condition's tutorial is practised on (the paper's Sec. 4.1 and 4.3)."""
TUTORIAL_MINUTES = {"study1": {"*": 5.0}, "study2": {"manual": 8.0, "assist": 4.0}}
"""Suggested length of each tutorial, minutes (the paper's)."""
_ID = re.compile(r"^[A-Za-z]*(\d{1,6})$")


def parse_participant(participant: str) -> int:
    """The number of a participant ID: its trailing integer (``"P07"`` -> 7, ``"7"`` -> 7).

    >>> parse_participant("P07"), parse_participant("12")
    (7, 12)
    """
    m = _ID.match(participant) if isinstance(participant, str) else None
    if m is None:
        raise ConfigError(
            f"participant ID {participant!r}: use letters followed by a number, or a number (e.g. P07 or 7)"
        )
    return int(m.group(1))


@dataclass(frozen=True)
class Step:
    """One step of a plan: its ``index`` in the plan and ``kind`` (one of :data:`STEP_KINDS`).

    ``condition``: the camera mode (tutorial, trial, questionnaire, break: the condition just
    finished); ``task``, ``repeat`` (1-based), ``trial`` (1-based within the condition): of a
    trial (a tutorial has its practice ``task``); ``initial_view``: ``(theta_deg, phi_deg, r_m)``
    the camera starts from (``None``: the task's); ``layout_seed``: the random cube layout
    (``None``: the task's fixed layout); ``questionnaire``: its key (``"tlx"``, ``"control"``);
    ``minutes``: the suggested length of a tutorial.
    """

    index: int
    kind: str
    condition: str | None = None
    task: str | None = None
    repeat: int | None = None
    trial: int | None = None
    initial_view: tuple[float, float, float] | None = None
    layout_seed: int | None = None
    questionnaire: str | None = None
    minutes: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in STEP_KINDS:
            raise UnknownChoiceError("step kind", self.kind, STEP_KINDS)
        if isinstance(self.index, bool) or not isinstance(self.index, int) or self.index < 0:
            raise ConfigError(f"step: index must be an integer >= 0, got {self.index!r}")
        needs = {"tutorial": ("condition",), "trial": ("condition", "task", "repeat", "trial"),
                 "questionnaire": ("condition", "questionnaire"), "break": ("condition",)}  # fmt: skip
        for name in needs.get(self.kind, ()):
            if getattr(self, name) is None:
                raise ConfigError(f"step {self.index} ({self.kind}): needs a {name}")
        if self.initial_view is not None and len(self.initial_view) != 3:
            raise ConfigError(f"step {self.index}: initial_view must be (theta_deg, phi_deg, r_m), got "
                              f"{self.initial_view!r}")  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        """The step as a JSON-ready dict (``initial_view`` a list)."""
        out = asdict(self)
        if self.initial_view is not None:
            out["initial_view"] = list(self.initial_view)
        return out

    @classmethod
    def from_dict(cls, obj: Mapping[str, Any]) -> Step:
        """The step of :meth:`to_dict`."""
        data = dict(obj)
        if data.get("initial_view") is not None:
            data["initial_view"] = tuple(float(v) for v in data["initial_view"])
        return cls(**data)


@dataclass(frozen=True)
class StudyPlan:
    """A participant's protocol: ``design``, ``participant`` (the ID), its ``number``, the
    condition ``order``, the ``steps`` and the ``seed`` of the initial views and layouts."""

    design: str
    participant: str
    number: int
    order: tuple[str, ...]
    steps: tuple[Step, ...]
    seed: int = 0

    def __post_init__(self) -> None:
        if parse_participant(self.participant) != self.number:
            raise ConfigError(f"study plan: number {self.number} does not match participant {self.participant!r}")
        if [s.index for s in self.steps] != list(range(len(self.steps))):
            raise ConfigError(f"study plan {self.participant}: step indices must be 0, 1, ... in order")
        if not self.steps or self.steps[-1].kind != "done":
            raise ConfigError(f"study plan {self.participant}: the last step must be 'done'")
        if len(set(self.order)) != len(self.order) or not self.order:
            raise ConfigError(f"study plan {self.participant}: order must list distinct conditions, got {self.order}")

    def step(self, index: int) -> Step:
        """Step ``index``; a :class:`DataError` outside the plan."""
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(self.steps):
            raise DataError(f"no step {index!r}; the plan has steps 0..{len(self.steps) - 1}",
                            where=f"participant {self.participant}")  # fmt: skip
        return self.steps[index]

    @property
    def trials(self) -> tuple[Step, ...]:
        """The trial steps, in order."""
        return tuple(s for s in self.steps if s.kind == "trial")

    @property
    def done_index(self) -> int:
        """The index of the final ``done`` step: a participant whose progress reached it finished."""
        return self.steps[-1].index

    def to_dict(self) -> dict[str, Any]:
        """The plan as a JSON-ready dict."""
        return {"design": self.design, "participant": self.participant, "number": self.number,
                "order": list(self.order), "seed": self.seed, "steps": [s.to_dict() for s in self.steps]}  # fmt: skip

    @classmethod
    def from_dict(cls, obj: Mapping[str, Any]) -> StudyPlan:
        """The plan of :meth:`to_dict`."""
        try:
            return cls(str(obj["design"]), str(obj["participant"]), int(obj["number"]), tuple(obj["order"]),
                       tuple(Step.from_dict(s) for s in obj["steps"]), int(obj.get("seed", 0)))  # fmt: skip
        except (KeyError, TypeError, ValueError) as e:
            raise DataError(f"not a study plan ({type(e).__name__}: {e})") from None


def _tutorial(design: str, condition: str, index: int, default_task: str) -> Step:
    """The tutorial of ``condition``: on its :data:`TUTORIAL_TASKS` task (``default_task`` where none is given)."""
    minutes = TUTORIAL_MINUTES.get(design, {})
    return Step(index, "tutorial", condition, task=TUTORIAL_TASKS.get(design, {}).get(condition, default_task),
                minutes=minutes.get(condition, minutes.get("*")))  # fmt: skip


def make_plan(
    design: str,
    participant: str,
    *,
    seed: int = 0,
    trials: int | None = None,
    conditions: Sequence[str] | None = None,
) -> StudyPlan:
    """The protocol of ``participant`` in ``design`` (``study1`` or ``study2``); see the module
    docstring. ``conditions``: a subset of the design's (counterbalanced among themselves);
    ``trials``: keep only the first ``trials`` trials of each condition (for short runs).

    >>> p = make_plan("study2", "P1")
    >>> p.order, [s.kind for s in p.steps][:3], len(p.trials), p.steps[-1].kind
    (('assist', 'manual'), ['intro', 'tutorial', 'trial'], 8, 'done')
    """
    from telecam.study.design import make_design

    number = parse_participant(participant)
    base = make_design(design, seed=seed)
    modes = base.modes
    if conditions is not None:
        for c in conditions:
            if c not in base.modes:
                raise UnknownChoiceError(f"condition of {design}", c, base.modes)
        modes = tuple(conditions)
    d = make_design(design, seed=seed, modes=modes)
    specs = d.trial_specs(number)
    if trials is not None:
        if isinstance(trials, bool) or not isinstance(trials, int) or not 1 <= trials <= len(specs):
            raise ConfigError(f"make_plan: trials must be an integer 1..{len(specs)}, got {trials!r}")
        specs = specs[:trials]
    order = d.order(number)
    steps: list[Step] = [Step(0, "intro")]
    for k, cond in enumerate(order):
        steps.append(_tutorial(design, cond, len(steps), d.tasks[0]))
        for t, spec in enumerate(specs, start=1):
            view = None if spec.view is None else (*spec.view.degrees, float(spec.view.r))
            steps.append(Step(len(steps), "trial", cond, spec.task, spec.repeat, t, view, spec.layout_seed))
        for q in condition_questionnaires(design, cond):
            steps.append(Step(len(steps), "questionnaire", cond, questionnaire=q.key))
        if k < len(order) - 1:
            steps.append(Step(len(steps), "break", cond))
    steps.append(Step(len(steps), "demographics"))
    if design in RANKED_DESIGNS:
        steps.append(Step(len(steps), "ranking"))
    steps.append(Step(len(steps), "done"))
    return StudyPlan(design, participant, number, order, tuple(steps), seed)
