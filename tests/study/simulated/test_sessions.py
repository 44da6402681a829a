"""Sessions: counterbalanced orders, demonstrations as records, reproducible for a seed."""

from __future__ import annotations

import time

import numpy as np
import pytest

from telecam.errors import ConfigError
from telecam.study.design import make_design
from telecam.study.simulated.perception import PerceptionModel
from telecam.study.simulated.pipeline import PipelineConfig, run_study
from telecam.study.simulated.sessions import Job, run_jobs
from telecam.study.simulated.styles import draw_participants

DESIGN = make_design("study1", participants=2, trials=1, modes=("manual", "random"), tasks=("top-place",), seed=3)
PEOPLE = draw_participants(2, np.random.default_rng(1))


def study_jobs() -> list[Job]:
    return [Job("study", p, i, DESIGN) for i, p in enumerate(PEOPLE)]


def test_study_sessions_follow_the_latin_square_and_repeat_exactly() -> None:
    a = run_jobs(study_jobs())
    b = run_jobs(study_jobs())
    rows = [r for s in a for r in s.rows]
    assert rows == [r for s in b for r in s.rows]
    assert [r["condition"] for r in rows] == ["manual", "random", "random", "manual"]
    assert [r["order"] for r in rows] == [1, 2, 1, 2]
    assert {r["participant"] for r in rows} == {"P01", "P02"} and all(r["session"] == "study" for r in rows)


def test_demonstrations_become_records_of_their_participant() -> None:
    (result,) = run_jobs([Job("demo", PEOPLE[0], 0, DESIGN, demo_trials=2)])
    assert len(result.rows) == 2 and all(r["condition"] == "manual" and r["session"] == "demo" for r in result.rows)
    assert result.records and all(r.meta["participant"] == "P01" for r in result.records)
    assert all(r.meta["sim_task"] == "top-place" and r.meta["seed"] is not None for r in result.records)
    # random layouts: each demonstration trial has its own
    assert len({r["layout_seed"] for r in result.rows}) == 2


def test_the_study_runs_on_the_rig_it_is_given_and_says_which() -> None:
    """``telecam study --rig ur``: every trial on the two-arm workplace; the result names the rig."""
    from telecam.study.simulated.sessions import _Worker

    design = make_design("study1", participants=1, trials=1, modes=("random",), tasks=("top-place",))
    run = run_study(PipelineConfig(design, rig="ur"))
    assert run.result["rig"] == "ur" and len(run.rows) == 1
    assert _Worker(None).workplace("top-place", "ur").rig.rig == "ur"
    with pytest.raises(ConfigError, match="unknown rig 'arms'; choose one of: floating, ur"):
        PipelineConfig(design, rig="arms")


@pytest.mark.slow
def test_the_worker_count_does_not_change_the_results() -> None:
    one = run_jobs(study_jobs(), workers=1)
    two = run_jobs(study_jobs(), workers=2)
    assert [s.rows for s in one] == [s.rows for s in two]


def test_the_pipeline_hands_its_perception_model_to_the_participants_and_reports_it() -> None:
    design = make_design("study1", participants=1, trials=1, modes=("manual",), tasks=("top-place",))
    blurred = PerceptionModel(image_floor_m=0.02)
    base, other = run_study(PipelineConfig(design)), run_study(PipelineConfig(design, perception=blurred))
    assert base.result["perception"]["image_floor_m"] == PerceptionModel().image_floor_m
    assert other.result["perception"]["image_floor_m"] == 0.02 and other.result["perception"]["renders"] is False
    assert other.rows != base.rows  # the same participant, trial and seed, seen through another model
    with pytest.raises(ConfigError, match="perception must be a PerceptionModel"):
        PipelineConfig(design, perception="sharp")  # type: ignore[arg-type]


@pytest.mark.slow
def test_a_killed_worker_ends_the_run_saying_which_participant_and_condition(
    tmp_path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """SIGKILL one worker while it runs a trial: ``run_jobs`` does not hang and names what it ran."""
    import json
    import os
    import signal
    import tempfile
    import threading

    from telecam.study.simulated.sessions import WorkerDied

    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))  # where run_jobs keeps the workers' notes
    design = make_design("study1", participants=3, trials=2, modes=("manual", "random"), tasks=("top-place",), seed=3)
    people = draw_participants(3, np.random.default_rng(1))
    jobs = [Job("study", p, i, design) for i, p in enumerate(people)]
    outcome: list[BaseException] = []

    def run() -> None:
        try:
            run_jobs(jobs, workers=2)
        except BaseException as e:
            outcome.append(e)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    notes: list = []
    deadline = time.monotonic() + 240
    while not notes and time.monotonic() < deadline and thread.is_alive():
        notes = list(tmp_path.glob("telecam-workers-*/*.json"))
        time.sleep(0.05)
    assert notes, "no worker began a trial"
    victim = int(notes[0].stem)
    at = json.loads(notes[0].read_text())
    os.kill(victim, signal.SIGKILL)
    thread.join(120)
    assert not thread.is_alive(), "run_jobs hung after a worker was killed"
    (error,) = outcome
    assert isinstance(error, WorkerDied)
    message = str(error)
    assert f"pid {victim} (killed by SIGKILL)" in message
    assert f"participant {at['participant']}, condition {at['condition']}" in message
    assert "the run stopped" in message and "of 3 sessions done" in message
