"""A session under a study step's rules, no server: the step's trial set up, no switching, the measures at the end."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import Viewpoint, angle_between
from telecam.lab.web.trial import StudyTrial, TrialSetup
from telecam.station.protocol import CameraInput, Control, GripperInput, Request, Reset, Toggle
from telecam.station.session import Session
from telecam.study.design import TrialSpec
from tests.station.station_helpers import FakeClock, FixedPredictor, Harness

VIEWS = [(Viewpoint.from_degrees(40.0, 70.0), 0.9), (Viewpoint.from_degrees(75.0, -30.0), 0.6)]


def make_setup(participant: str = "P01", step: int = 2, kind: str = "trial", mode: str = "manual",
               task: str = "top-place", repeat: int = 1, view: Any = None, layout_seed: Any = None,
               mask: bool = False) -> TrialSetup:  # fmt: skip
    """A setup from the flat fields of a step (its trial's spec made of ``task`` .. ``layout_seed``)."""
    return TrialSetup(participant, step, kind, mode, TrialSpec(task, repeat, view, layout_seed), mask)


def setup(kind: str = "trial", mode: str = "manual", task: str = "top-place", **kw: Any) -> TrialSetup:
    return make_setup(kind=kind, mode=mode, task=task, **kw)


class StudyHarness(Harness):
    """A session under :class:`StudyTrial` rules stepped by hand (on a fake clock), its finished trials
    and messages collected."""

    def __init__(self, first: TrialSetup) -> None:
        self.first = first
        self.trials: list[tuple[TrialSetup, dict[str, Any]]] = []
        self.seq = 0
        super().__init__(predictor=FixedPredictor(VIEWS), clock=FakeClock(), train=False)

    def make_session(self, clock: Callable[[], float]) -> Session:
        return Session("S" * 22, self.config, self.serving, rules=self.rules_of(self.first), clock=clock,
                       record=self.records.append, post=self.post)  # fmt: skip

    def rules_of(self, setup: TrialSetup) -> StudyTrial:
        return StudyTrial(setup, lambda s, row: self.trials.append((s, row)), "study1")

    def assign(self, setup: TrialSetup) -> None:
        self.session.assign(self.rules_of(setup))

    def __enter__(self) -> StudyHarness:
        self.session.open()
        return self

    @property
    def setup(self) -> TrialSetup:
        rules = self.session.rules
        assert isinstance(rules, StudyTrial)
        return rules.setup

    def send(self, make: Any, *args: Any) -> None:
        self.seq += 1
        self.session.submit(make(self.seq, *args))

    def rejected(self) -> list[str]:
        return [m["reason"] for m in self.of_type("rejected")]


def hold_gripper(seq: int, move: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> Control:
    return Control(seq, GripperInput(True, move))


def hold_camera(seq: int, direction: tuple[float, float] = (1.0, 0.0)) -> Control:
    return Control(seq, camera=CameraInput(True, direction))


def test_the_trial_starts_from_the_steps_view_and_layout() -> None:
    view = Viewpoint.from_degrees(62.0, 35.0)
    with StudyHarness(setup("trial", view=view, layout_seed=1234)) as h:
        wp = h.session.workplace
        assert (wp.task, h.session.mode, wp.seed) == ("top-place", "manual", 1234)
        assert float(angle_between(wp.camera_view.direction, view.direction)) < 1e-6
        other = StudyHarness(setup("trial", view=view, layout_seed=99))
        with other:  # another layout seed: the red cube lies elsewhere
            assert np.linalg.norm(other.session.workplace.target().position - wp.target().position) > 1e-3


def test_an_assigned_step_restarts_with_its_own_task_and_mode() -> None:
    with StudyHarness(setup("tutorial", mode="manual", task="top-place", step=1)) as h:
        h.run(0.3)
        assert h.session.workplace.time > 0.25
        h.assign(setup("trial", mode="auto", task="side-place", step=2, view=Viewpoint.from_degrees(50, 10)))
        h.run(1 / 30)
        s = h.session
        assert (s.task, s.mode, h.setup.step, s.workplace.task) == ("side-place", "auto", 2, "side-place")
        assert s.workplace.time < 0.05 and s.trial == 2  # a fresh trial
        h.run(0.2)
        assert s.workplace.time > 0.15
        h.assign(h.setup)  # the same step again (a reconnection): the trial restarts
        h.run(1 / 30)
        assert s.workplace.time < 0.05 and s.trial == 3


def test_a_trial_cannot_be_restarted_and_no_mode_can_be_switched() -> None:
    with StudyHarness(setup("trial")) as h:
        h.run(0.2)
        h.send(Reset)
        h.send(lambda seq: Reset(seq, mode="auto"))
        h.run(1 / 30)
        assert h.session.trial == 1 and h.session.workplace.time > 0.15
        assert any("cannot be restarted" in r for r in h.rejected())
    with StudyHarness(setup("tutorial", step=1)) as h:
        h.run(0.2)
        h.send(lambda seq: Reset(seq, task="side-place"))
        h.run(1 / 30)
        assert h.session.task == "top-place" and h.session.trial == 1
        assert any("no switching in a study" in r for r in h.rejected())
        h.send(Reset)  # a practice trial may start again
        h.run(1 / 30)
        assert h.session.trial == 2 and h.session.workplace.time < 0.05


def test_the_final_action_that_ends_a_trial_reports_its_measures_once() -> None:
    with StudyHarness(setup("trial", mode="manual", repeat=2)) as h:
        h.send(hold_camera)  # the camera first (manual), then the gripper, then the camera again
        h.run(0.5)
        h.send(lambda seq: Control(seq))
        h.send(hold_gripper)
        h.run(0.3)
        h.send(lambda seq: Control(seq))
        h.run(0.2)  # the gripper has come to rest before the camera moves again
        h.send(hold_camera, (-1.0, 0.0))
        h.run(0.4)
        h.send(lambda seq: Control(seq))
        h.run(0.1)
        h.send(Toggle)  # a pick far from the cube: it fails, which ends a place task's trial
        h.run(1 / 30)
        h.send(Toggle)  # refused: the trial is over; nothing more is reported
        h.run(1 / 30)
        assert len(h.trials) == 1
        s, row = h.trials[0]
        trial = h.session.workplace.trial
        assert (s.step, row["condition"], row["task"], row["trial"]) == (2, "manual", "top-place", 2)
        assert row["success"] is False and row["iou"] == 0.0 and row["pick_success"] is False
        assert row["task_time"] == pytest.approx(trial.task_time, abs=1e-3)
        assert row["camera_time"] == pytest.approx(0.9, abs=0.1) and row["pick_time"] == pytest.approx(
            trial.task_time, abs=1e-3)  # fmt: skip
        assert row["t_auto"] == 0.0 and row["r_auto"] == 0.0 and row["mpai"] == 1.0
        assert row["movements"] == 2  # the gripper's motion in between splits the camera's into two
        assert row["meta"] == {"session": "S" * 8, "trial": 1}  # names the attempts' records
        (record,) = h.records  # the attempt is a demonstration as usual, traced to the participant and step
        want = {"session": "S" * 8, "trial": 1, "participant": "P01", "study": "study1", "study_step": 2,
                "study_kind": "trial"}  # fmt: skip
        assert {k: record.meta[k] for k in want} == want


def test_study1_masks_the_auto_flight_and_offers_no_alternatives() -> None:
    with StudyHarness(setup("trial", mode="auto", mask=True)) as h:
        h.run(0.1)
        h.send(Request)
        h.run(0.1)
        assert h.session.flying and h.session.render() is None  # black while it flies
        h.run(3.0)
        assert not h.session.flying and h.session.render() is not None
        assert not h.session.link.offers_alternatives
        h.send(Toggle)
        h.run(1 / 30)
        ((_, row),) = h.trials
        assert row["t_auto"] > 0.3 and row["r_auto"] == 1.0 and row["t_manual"] == 0.0


@pytest.mark.parametrize(("change", "error"), [
    ({"kind": "questionnaire"}, UnknownChoiceError), ({"mode": "orbit"}, UnknownChoiceError),
    ({"task": "juggle"}, UnknownChoiceError), ({"step": -1}, ConfigError), ({"repeat": 0}, ConfigError),
    ({"layout_seed": -3}, ConfigError), ({"view": (50.0, 10.0)}, ConfigError),
])  # fmt: skip
def test_a_trial_setup_validates_itself(change, error) -> None:
    fields = {"participant": "P01", "step": 2, "kind": "trial", "mode": "manual", "task": "top-place", **change}
    with pytest.raises(error):
        make_setup(**fields)
