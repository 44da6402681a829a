"""The study's messages to its page, as typed models (as :mod:`telecam.station.outbound` for the
station's): what each one carries, written once.

- :class:`StudyState`: where a participant is (``GET /study/api/state``, the answer to ``begin``
  and ``submit``, the ``state`` of a 409): their plan's progress, the :class:`StepView` and the
  kind-specific page (:class:`QuestionnairePage`, :class:`DemographicsPage`, :class:`RankingPage`,
  :class:`TrialPage`, or :class:`NoPage` for an intro, a break or the end), made by
  :func:`telecam.lab.web.pages.state_message`;
- :class:`TrialDone`: the websocket's ``study`` message after a trial's final action, the new state
  with the step ``completed`` and the trial's :class:`ShownMeasures`;
- :class:`StudyHello`: the ``study`` object added to the session's ``hello`` (the step it runs).

Each is a frozen pydantic model with unknown fields forbidden; :meth:`Outbound.dump` gives the
JSON-ready dict with the fields that were given (``type`` first where there is one).

>>> NoPage().dump()
{}
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, ConfigDict

from telecam.station.outbound import Outbound

__all__ = [
    "Choice",
    "DemographicsPage",
    "FieldView",
    "ItemView",
    "NoPage",
    "Page",
    "QuestionnairePage",
    "QuestionnaireView",
    "RankingPage",
    "ShownMeasures",
    "StepView",
    "StudyHello",
    "StudyState",
    "TrialDone",
    "TrialPage",
]


class _Part(BaseModel):
    """A part of a message: frozen, unknown fields forbidden, dumped with the fields given."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    def dump(self) -> dict[str, Any]:
        return self.model_dump(exclude_unset=True)


class ItemView(_Part):
    """One questionnaire item: its ``key``, ``text`` and the scale's anchors ``low`` and ``high``."""

    key: str
    text: str
    low: str
    high: str


class QuestionnaireView(_Part):
    """A questionnaire: ``key``, ``title``, the ``instructions`` (what the scale means), its
    ``items``, answered ``min``..``max``."""

    key: str
    title: str
    instructions: str
    items: list[ItemView]
    min: int
    max: int


class QuestionnairePage(_Part):
    """A questionnaire step's page."""

    questionnaire: QuestionnaireView


class FieldView(_Part):
    """One demographic question (:class:`telecam.lab.forms.Field`); ``max_length`` of a text answer."""

    key: str
    text: str
    kind: str
    choices: list[str]
    lo: int | None
    hi: int | None
    required: bool
    max_length: int | None


class DemographicsPage(_Part):
    """The demographic survey's page."""

    fields: list[FieldView]


class Choice(_Part):
    """A condition to rank: its ``key`` and its ``name`` (``Auto-Cam``)."""

    key: str
    name: str


class RankingPage(_Part):
    """The ranking step's page: the conditions in the participant's order."""

    choices: list[Choice]


class TrialPage(_Part):
    """A tutorial's or a trial's page: the ``keys`` (``[what, keys]`` rows), the masking ``note``
    (``None`` when flights are shown), the task's instruction ``task_text``."""

    keys: list[list[str]]
    note: str | None
    task_text: str


class NoPage(_Part):
    """The page of an intro, a break or the end: nothing beyond the step."""


Page = QuestionnairePage | DemographicsPage | RankingPage | TrialPage | NoPage
"""The kind-specific part of a step's page."""


class StepView(_Part):
    """The step (:class:`telecam.lab.plan.Step`'s fields, ``initial_view`` ``[theta_deg, phi_deg,
    r_m]``), its condition's ``name``, and where it has one, the condition's ``condition_number``
    in the order (1-based) and its ``trials_in_condition``."""

    index: int
    kind: str
    condition: str | None
    task: str | None
    repeat: int | None
    trial: int | None
    initial_view: list[float] | None
    layout_seed: int | None
    questionnaire: str | None
    minutes: float | None
    name: str | None
    condition_number: int | None = None
    trials_in_condition: int | None = None


class StudyState(Outbound):
    """Where a participant is (see :func:`telecam.lab.web.pages.state_message`)."""

    type: Literal["study"] = "study"
    participant: str
    design: str
    order: list[str]
    names: dict[str, str]
    index: int
    total: int
    trials_per_condition: int
    finished: bool
    step: StepView
    page: Page


class ShownMeasures(_Part):
    """A finished trial's measures the page may show (``None`` where not measured): seconds, IoU,
    shares."""

    success: bool | None
    iou: float | None
    task_time: float | None
    camera_time: float | None
    manipulation_time: float | None
    r_auto: float | None
    mpai: float | None


class TrialDone(StudyState):
    """After a trial's final action: the step ``completed`` and the trial's ``measures``, sent
    first, then the new state's fields."""

    completed: int
    measures: ShownMeasures

    @classmethod
    def of(cls, completed: int, measures: ShownMeasures, state: StudyState) -> TrialDone:
        """The message for ``completed`` with ``measures`` and the participant's new ``state``."""
        fields = {name: getattr(state, name) for name in state.model_fields_set}
        return cls(completed=completed, measures=measures, **fields)

    def dump(self) -> dict[str, Any]:
        state = super().dump()
        first = {"type": state.pop("type"), "completed": state.pop("completed"), "measures": state.pop("measures")}
        return {**first, **state}


class StudyHello(_Part):
    """The step a study session runs (the ``study`` object of its ``hello``)."""

    participant: str
    step: int
    kind: str
    mode: str
    task: str
