"""A study trial whose held cube drops: the trial's row is handed over once, a failure with ``dropped``."""

from __future__ import annotations

from tests.lab.web.test_study_trial import StudyHarness, setup
from tests.station.test_station_grasp import SLIP_OPENING, lift_after_closing


def test_a_drop_after_the_hold_ends_the_study_trial_as_a_failure() -> None:
    with StudyHarness(setup("trial", "manual", "top-place")) as h:
        lift_after_closing(h)
        assert h.trials == [] and h.session.workplace.phase == "place"
        h.session.workplace.rig.command_opening(SLIP_OPENING)
        h.run(0.2)
        (row,) = [r for _, r in h.trials]
        assert row["success"] is False and row["pick_success"] is True and row["dropped"] is True
        assert row["iou"] == 0.0 and row["pick_time"] is not None and row["place_time"] is None
