"""The supervised online trainer: a killed trainer is said, restarted with a back-off, given up
after repeated deaths, and the station stops within seconds whatever the trainer's state."""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest

from telecam.data.sqlite import SequenceStore
from telecam.lifecycle import supervisor
from telecam.lifecycle.supervisor import OnlineTrainer
from telecam.lifecycle.trainer import TrainerSettings
from telecam.model.config import ModelConfig
from telecam.operators import generate
from tests.station.station_helpers import TINY_CONFIG


class Clock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def _settings(tmp_path: Path, **kw) -> TrainerSettings:
    db = tmp_path / "s.db"
    with SequenceStore(db) as store:
        for s in generate(3, seed=1):
            store.add(s)
    model = ModelConfig(**TINY_CONFIG).to_json()  # type: ignore[arg-type]
    return TrainerSettings(db=str(db), out=str(tmp_path / "models"), model=model, train={"epochs": 1}, poll_s=0.1, **kw)


def _until(predicate, timeout: float = 60.0) -> None:
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            raise AssertionError("timed out")
        time.sleep(0.05)


@pytest.mark.slow
def test_a_killed_trainer_is_said_restarted_and_stopped(tmp_path: Path) -> None:
    clock = Clock()
    trainer = OnlineTrainer(_settings(tmp_path), clock=clock)
    trainer.start()
    try:
        _until(lambda: trainer.alive)
        assert trainer.supervise() is None  # alive: nothing to say
        first = trainer.pid
        os.kill(first, signal.SIGKILL)
        _until(lambda: not trainer.alive)
        said = trainer.supervise()
        assert said == "online trainer died (exit code -9); restarting in 2 s"
        assert trainer.status()["exitcode"] == -9 and trainer.status()["restart_in_s"] == 2.0
        clock.now += 1.0
        assert trainer.supervise() is None and not trainer.alive  # the back-off is kept
        clock.now += 1.5
        assert trainer.supervise() == "online trainer restarted (restart 1)"
        _until(lambda: trainer.alive)
        assert trainer.pid != first and trainer.status()["restarts"] == 1
    finally:
        start = time.monotonic()
        trainer.stop()
        stopped_in = time.monotonic() - start
    assert not trainer.alive and stopped_in < supervisor.STOP_TIMEOUT_S + 4.5
    assert not list((tmp_path / "models").glob(".stop-*"))  # the stop file is cleaned up
    assert trainer.supervise() is None  # a stopped trainer is not restarted


@pytest.mark.slow
def test_a_trainer_that_keeps_dying_is_given_up(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Its base data is missing: every start dies at once (exit code 1). After MAX_DEATHS it is
    given up, and said so; the back-off doubles in between."""
    monkeypatch.setattr(supervisor, "MAX_DEATHS", 3)
    clock = Clock()
    # at a normal priority: an idle-priority child could starve on a busy test machine before it dies
    settings = _settings(tmp_path, base_data=str(tmp_path / "missing.jsonl"), nice=0, idle=False)
    trainer = OnlineTrainer(settings, clock=clock)
    trainer.start()
    said = []
    try:
        for _ in range(3):
            _until(lambda: not trainer.alive)
            said.append(trainer.supervise())
            clock.now += 60.0
            said.append(trainer.supervise())
    finally:
        trainer.stop()
    assert said[0] == "online trainer died (exit code 1); restarting in 2 s"
    assert said[2] == "online trainer died (exit code 1); restarting in 4 s"
    assert said[4] is not None and said[4].startswith("online trainer died 3 times") and "given up" in said[4]
    assert trainer.gave_up and trainer.status()["gave_up"] and said[5] is None
