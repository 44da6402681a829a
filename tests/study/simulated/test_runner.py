"""Trials through the real simulator (each takes well under a second of wall-clock)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from telecam.data import ControlSequence, dumps
from telecam.data.record import ControlSequence as Record
from telecam.errors import ConfigError
from telecam.geometry.spherical import Viewpoint
from telecam.sim.workplace import Workplace
from telecam.study.design import TrialSpec
from telecam.study.measures import TRIAL_COLUMNS
from telecam.study.simulated.participant import SimulatedParticipant
from telecam.study.simulated.runner import make_camera, run_trial
from telecam.study.simulated.styles import ARCHETYPES, Participant

SPEC = TrialSpec("top-place", 1, Viewpoint.from_degrees(55.0, 10.0))


@pytest.fixture(scope="module")
def workplace() -> Workplace:
    return Workplace("top-place", width=64, height=64)


def trial(
    wp: Workplace, mode: str, seed: int = 0, predictor: object = None, collect: bool = False, style: str = "expert"
):
    person = SimulatedParticipant(Participant("P01", ARCHETYPES[style]))
    camera = make_camera(mode, predictor, np.random.default_rng(seed), mask=True)  # type: ignore[arg-type]
    run = run_trial(
        wp, person, mode, camera, SPEC, np.random.default_rng(seed), collect=collect, meta={"participant": "P01"}
    )
    return run, camera


def test_a_manual_trial_finishes_and_its_flights_become_records(workplace: Workplace) -> None:
    run, _ = trial(workplace, "manual", collect=True)
    row = run.row
    assert set(row) <= set(TRIAL_COLUMNS) and {"success", "iou", "task_time", "camera_time"} <= set(row)
    assert not row["timed_out"] and row["pick_success"] is True
    assert 0.0 <= row["iou"] <= 1.0 and row["success"] == (row["iou"] > 0.3)
    assert row["task_time"] == pytest.approx(row["camera_time"] + row["manipulation_time"], abs=1e-3)
    assert row["pick_time"] + row["place_time"] <= row["task_time"] + 1e-6
    assert row["flights"] >= 1 and row["camera_time"] > 0 and row["t_auto"] == 0.0
    # the manual camera time of the log is what the simulator counted as camera time
    assert row["t_manual"] == pytest.approx(row["camera_time"], abs=0.05)
    assert [r.meta["camera_mode"] for r in run.records] == ["manual", "manual"]
    assert all(isinstance(r, Record) for r in run.records)
    for rec in run.records:  # valid telecam-sequence v1, and the trajectory ends at the view of the final action
        again = ControlSequence.from_dict(__import__("json").loads(dumps(rec)))
        assert again.id == rec.id and set(again.sources or ()) <= {"manual"}
    place = run.records[1]
    final = Viewpoint.from_offset(place.final_offset).degrees
    assert final == pytest.approx((row["place_theta"], row["place_phi"]), abs=0.02)


def test_the_same_seed_gives_the_same_trial(workplace: Workplace) -> None:
    a, _ = trial(workplace, "random", seed=5)
    b, _ = trial(workplace, "random", seed=5)
    c, _ = trial(workplace, "random", seed=6)
    assert a.row == b.row
    assert a.row != c.row


def test_dynamic_has_no_camera_time_and_auto_asks_the_model(workplace: Workplace, fixed_predictor) -> None:
    dyn, _ = trial(workplace, "dynamic")
    assert dyn.row["camera_time"] == 0.0 and dyn.row["requests"] == 0
    auto, camera = trial(workplace, "auto", predictor=fixed_predictor)
    assert fixed_predictor.calls == auto.row["requests"] >= 1
    assert auto.row["t_manual"] == 0.0 and auto.row["t_auto"] > 0.0
    # Study 1 masks the automatic flights: the log has masked ticks, and the place view is the model's
    assert any(e.masked for e in camera.log)
    if auto.row["requests"] and auto.row["success"]:
        assert (auto.row["place_theta"], auto.row["place_phi"]) == pytest.approx((60.0, 20.0), abs=0.5)


def test_assist_reports_who_drove_the_camera(workplace: Workplace, fixed_predictor) -> None:
    overrides = 0
    for seed in range(4):
        run, camera = trial(workplace, "assist", seed=seed, predictor=fixed_predictor, style="skeptic")
        summary = camera.log.summary()
        assert run.row["r_auto"] == pytest.approx(summary.r_auto, abs=1e-4)
        assert run.row["movements"] == len(summary.movements)
        assert run.row["t_auto"] + run.row["t_manual"] == pytest.approx(run.row["camera_time"], abs=0.05)
        if run.row["overrides"]:
            assert run.row["t_manual"] > 0.0 and run.row["r_auto"] < 1.0
        overrides += run.row["overrides"]
    assert overrides >= 1  # a sceptic takes over from the assistive camera


def test_a_participant_who_distrusts_assist_never_asks_it(workplace: Workplace, fixed_predictor) -> None:
    person = SimulatedParticipant(Participant("P02", dataclasses.replace(ARCHETYPES["skeptic"], trust=0.05)))
    camera = make_camera("assist", fixed_predictor, np.random.default_rng(0), mask=False)
    run = run_trial(workplace, person, "assist", camera, SPEC, np.random.default_rng(0))
    assert fixed_predictor.calls == 0 and run.row["requests"] == 0
    assert run.row["t_auto"] == 0.0 and run.row["flights"] >= 1


def test_auto_without_a_model_is_refused() -> None:
    with pytest.raises(ConfigError, match="needs a viewpoint model"):
        make_camera("auto", None, np.random.default_rng(0), mask=True)
