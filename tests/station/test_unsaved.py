"""No acknowledged loss, no silent loss: records the database refuses are kept, retried, said to
the page both times, and written to a fallback file at shutdown if it still refuses them."""

from __future__ import annotations

import sqlite3
import time
from pathlib import Path
from typing import Any

import pytest

from telecam.data.jsonl import read_sequences
from telecam.data.sqlite import SequenceStore
from telecam.geometry import Viewpoint
from telecam.operators import generate
from telecam.station import unsaved
from telecam.station.config import StationConfig
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor


class Outbox:
    def __init__(self) -> None:
        self.messages: list[dict[str, Any]] = []

    def post(self, message: dict[str, Any], key: str | None = None) -> None:
        self.messages.append(message)


class FullDisk:
    """A store's ``add`` that fails as SQLite does on a full disk while ``full`` is set."""

    def __init__(self, add) -> None:
        self.add, self.full = add, True

    def __call__(self, record):
        if self.full:
            raise sqlite3.OperationalError("database or disk is full")
        return self.add(record)


def _station(tmp_path: Path) -> Station:
    config = StationConfig(port=0, db=tmp_path / "s.db", width=64, height=36, train=False)
    return Station(config, FixedPredictor([(Viewpoint.from_degrees(40.0, 70.0), 0.9)]), 0)


def _drain(station: Station) -> None:
    station._writer.submit(lambda: None).result(10)


def test_refused_records_are_kept_said_and_stored_when_space_returns(tmp_path: Path) -> None:
    station = _station(tmp_path)
    disk = FullDisk(station.store.add)
    station.store.add = disk  # type: ignore[method-assign]
    out = Outbox()
    seqs = generate(4, seed=2)
    for s in seqs:
        station.record(s, out)
    _drain(station)
    assert len(station.unsaved) == 4 and station.store.count() == 0
    said = [m["message"] for m in out.messages if m["type"] == "error"]
    assert len(said) == 4 and "not saved yet (database or disk is full)" in said[0]
    assert station.stats()["unsaved"] == 4
    station._retry_unsaved()  # still full: nothing changes, nothing is lost
    _drain(station)
    assert len(station.unsaved) == 4
    disk.full = False
    station._retry_unsaved()
    assert len(station.unsaved) == 0 and station.store.count() == 4
    late = [m for m in out.messages if m["type"] == "recorded"]
    assert [m["id"] for m in late] == [s.id for s in seqs] and all(m["late"] for m in late)  # in order
    assert station.stats()["saved_late"] == 4
    station.stop()
    assert not list(tmp_path.glob("*.unsaved-*.jsonl"))


def test_the_poll_thread_retries_by_itself(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(unsaved, "RETRY_S", 0.05)
    station = _station(tmp_path)
    disk = FullDisk(station.store.add)
    station.store.add = disk  # type: ignore[method-assign]
    station.start()
    try:
        station.record(generate(1, seed=3)[0], Outbox())
        _drain(station)
        assert len(station.unsaved) == 1
        disk.full = False
        end = time.monotonic() + 10
        while len(station.unsaved) and time.monotonic() < end:
            time.sleep(0.05)
        assert len(station.unsaved) == 0 and station.store.count() == 1
    finally:
        station.stop()


def test_what_is_still_refused_at_shutdown_goes_to_a_file_beside_the_database(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    station = _station(tmp_path)
    station.store.add = FullDisk(station.store.add)  # type: ignore[method-assign]
    seqs = generate(3, seed=4)
    for s in seqs:
        station.record(s, Outbox())
    station.stop()
    files = list(tmp_path.glob("s.db.unsaved-*.jsonl"))
    assert len(files) == 1 and str(files[0]) in capsys.readouterr().err
    assert [s.id for s in read_sequences(files[0]).sequences] == [s.id for s in seqs]
    with SequenceStore(tmp_path / "s.db", readonly=True) as store:
        assert store.count() == 0
