"""A session under the pick rule, no server: a pick recorded once held, a drop told and ending the trial."""

from __future__ import annotations

from typing import Any

from telecam.sim import scripted as S
from telecam.sim.constants import CUBE_SIZE
from telecam.station.protocol import Control, GripperInput, Toggle
from telecam.station.rules import FreePlay
from telecam.station.session import DROPPED
from tests.station.station_helpers import Harness

SLIP_OPENING = CUBE_SIZE + 0.006


class Spy(FreePlay):
    """Free play that notes the drops it is told of."""

    drops = 0

    def dropped(self, session: Any) -> None:
        self.drops += 1


def lift_after_closing(h: Harness, seconds: float = 1.0) -> None:
    """Close the fingers around the cube (Toggle) and lift with the gripper trigger ("up" in the image)."""
    S.reach(h.session.workplace)
    h.session.submit(Toggle(1))
    h.run(1 / 30)
    assert h.session.workplace.phase == "lift" and h.records == [] and h.of_type("trial") == []
    h.session.submit(Control(2, GripperInput(True, (0.0, 1.0, 0.0))))
    h.run(seconds)
    h.session.submit(Control(3))
    h.run(0.1)


def test_a_pick_is_recorded_when_held_and_a_drop_after_ends_the_trial_unrecorded() -> None:
    with Harness(task="top-place", mode="manual", train=False) as h:
        spy = Spy(h.config)
        h.session.rules = spy
        lift_after_closing(h)
        (record,) = h.records
        assert record.success and record.task == "pick" and record.meta["grasp"] == "held"
        assert record.meta["decided_time"] > record.meta["action_time"]
        (outcome,) = h.of_type("trial")
        assert outcome["action"] == "pick" and outcome["success"] and not outcome["done"]
        assert h.session.workplace.phase == "place"
        h.session.workplace.rig.command_opening(SLIP_OPENING)
        h.run(0.2)
        assert [m["text"] for m in h.of_type("notice")] == [DROPPED]
        drop = h.of_type("trial")[-1]
        assert drop["action"] == "drop" and not drop["success"] and drop["done"] and not drop["trial_success"]
        assert drop["record"] is None and len(h.records) == 1  # no placement was tried: nothing more recorded
        assert spy.drops == 1 and h.session.workplace.trial.dropped


def test_a_slip_while_lifting_records_the_pick_as_a_failure() -> None:
    with Harness(task="top-place", mode="manual", train=False) as h:
        S.reach(h.session.workplace)
        h.session.submit(Toggle(1))
        h.run(1 / 30)
        h.session.submit(Control(2, GripperInput(True, (0.0, 1.0, 0.0))))
        h.run(0.1)
        h.session.workplace.rig.command_opening(SLIP_OPENING)
        h.run(0.2)
        (record,) = h.records
        assert not record.success and record.meta["grasp"] == "dropped"
        assert [m["text"] for m in h.of_type("notice")] == [DROPPED]
        (outcome,) = h.of_type("trial")
        assert outcome["action"] == "pick" and not outcome["success"] and outcome["done"]
        assert outcome["record"] == record.id
