"""What the study page is told about a participant's step: JSON-ready, as the page renders it.

:func:`state_message` describes where a participant is (the step, its place in the plan, the
condition's camera mode) and what the page shows there: the items of a questionnaire with their
anchors, the fields of the demographic survey, the conditions to rank, and for a tutorial or a
trial the task and what the keys do in that camera mode (:data:`MODE_KEYS`). The page keeps no
state of its own: it renders this.
"""

from __future__ import annotations

from typing import Any

from telecam.camera.settings import MODE_NAMES as NAMES
from telecam.lab.plan import Step, StudyPlan
from telecam.lab.questionnaires import DEMOGRAPHICS, LIKERT_MAX, LIKERT_MIN, condition_questionnaires
from telecam.lab.web.messages import (
    Choice,
    DemographicsPage,
    FieldView,
    ItemView,
    NoPage,
    Page,
    QuestionnairePage,
    QuestionnaireView,
    RankingPage,
    StepView,
    StudyState,
    TrialPage,
)
from telecam.lab.web.requests import MAX_TEXT
from telecam.study.design import masks_flights

__all__ = ["GRIPPER_KEYS", "MODE_KEYS", "TASK_TEXT", "state_message"]

GRIPPER_KEYS = (
    ("gripper trigger (hold)", "Shift"),
    ("move right / left, up / down", "Shift + D / A, W / S"),
    ("move away / closer", "Shift + R / F"),
    ("turn left / right", "Shift + Q / E"),
    ("close / open the gripper (the final action)", "Space"),
)
"""The gripper's keys, the same in every camera mode (see docs/station.md)."""
MODE_KEYS: dict[str, tuple[tuple[str, str], ...]] = {
    "manual": (("drive the camera around the target", "hold C + arrow keys"),),
    "random": (("ask for a new view: the camera flies there", "hold C alone, or V"),),
    "auto": (("ask for a new view: the camera flies there", "hold C alone, or V"),),
    "assist": (
        ("ask for a view: the camera flies there", "hold C alone, or V"),
        ("drive the camera yourself (also during a flight)", "hold C + arrow keys"),
    ),
    "dynamic": (("the camera follows the gripper; it has no keys", "-"),),
}
"""What the keys do in each camera mode, beyond the gripper's: ``(what, keys)`` rows."""
MASK_NOTE = "While the camera flies to a new view the screen stays black; it shows the view once it arrives."
TASK_TEXT = {
    "pick": "Grasp the red cube.",
    "top-place": "Pick up the red cube and place it on the target marked X (on top of the wooden cube).",
    "side-place": "Pick up the red cube and place it on the target marked X (beside the wooden cubes).",
    "top-side-place": "Pick up the red cube and place it on the target marked X (on top of and beside the cubes).",
}
"""The instruction shown for each task (the configurations of the paper's Fig. 5)."""


def _name(condition: str | None) -> str | None:
    return None if condition is None else NAMES.get(condition, condition)


def _condition_place(plan: StudyPlan, step: Step) -> dict[str, Any]:
    """The step's condition: its number in the order (1-based), and its trials."""
    if step.condition is None:
        return {}
    trials = [s for s in plan.trials if s.condition == step.condition]
    return {"condition_number": plan.order.index(step.condition) + 1, "trials_in_condition": len(trials)}


def _page(plan: StudyPlan, step: Step, mask: bool) -> Page:
    """The kind-specific part of the step's page."""
    if step.kind == "questionnaire":
        (q,) = [q for q in condition_questionnaires(plan.design, str(step.condition)) if q.key == step.questionnaire]
        items = [ItemView(key=i.key, text=i.text, low=i.low, high=i.high) for i in q.items]
        view = QuestionnaireView(key=q.key, title=q.title, instructions=q.instructions, items=items, min=LIKERT_MIN,
                                 max=LIKERT_MAX)  # fmt: skip
        return QuestionnairePage(questionnaire=view)
    if step.kind == "demographics":
        fields = [FieldView(key=f.key, text=f.text, kind=f.kind, choices=list(f.choices), lo=f.lo, hi=f.hi,
                            required=f.required, max_length=MAX_TEXT if f.kind == "text" else None)
                  for f in DEMOGRAPHICS]  # fmt: skip
        return DemographicsPage(fields=fields)
    if step.kind == "ranking":
        return RankingPage(choices=[Choice(key=c, name=NAMES.get(c, c)) for c in plan.order])
    if step.kind in ("tutorial", "trial") and step.condition is not None:
        masked = masks_flights(step.condition, mask)
        keys = [*GRIPPER_KEYS, *MODE_KEYS.get(step.condition, ())]
        if step.kind == "tutorial":
            keys.append(("start the practice again", "Enter"))
        return TrialPage(keys=[list(k) for k in keys], note=MASK_NOTE if masked else None,
                         task_text=TASK_TEXT.get(str(step.task), ""))  # fmt: skip
    return NoPage()


def state_message(plan: StudyPlan, index: int, *, mask: bool) -> StudyState:
    """The ``study`` state of ``plan``'s participant at step ``index`` (its progress): ``participant``,
    ``design``, ``order`` (and ``names`` of the conditions), ``index``, ``total`` steps,
    ``trials_per_condition``, ``finished``, the ``step`` (:meth:`Step.to_dict` plus the condition's ``name``, its
    ``condition_number`` and ``trials_in_condition``) and the kind-specific ``page``. ``mask``:
    the design masks flights (Study 1).

    >>> from telecam.lab.plan import make_plan
    >>> m = state_message(make_plan("study2", "P1"), 1, mask=False)
    >>> m.step.kind, m.step.name, m.step.condition_number, m.total
    ('tutorial', 'Assist-Cam', 1, 18)
    """
    index = min(index, plan.done_index)
    step = plan.step(index)
    described = StepView(**step.to_dict(), name=_name(step.condition), **_condition_place(plan, step))
    return StudyState(
        participant=plan.participant,
        design=plan.design,
        order=list(plan.order),
        names={c: NAMES.get(c, c) for c in plan.order},
        index=index,
        total=len(plan.steps),
        trials_per_condition=len(plan.trials) // len(plan.order),
        finished=index >= plan.done_index,
        step=described,
        page=_page(plan, step, mask),
    )
