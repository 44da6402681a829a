"""The study mode's writes on a full disk: kept, retried, said, the step completed once stored,
and what is still refused at shutdown in a fallback file (``telecam.lab.web.pending``)."""

from __future__ import annotations

import contextlib
import json
import sqlite3
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import httpx
import pytest
from websockets.typing import Origin

from telecam.geometry import Viewpoint
from telecam.lab.store import StudyStore
from telecam.lab.web.config import StudyConfig
from telecam.lab.web.desk import StudyDesk
from telecam.lab.web.routes import StudyExtension
from telecam.station.bench import CHROMIUM
from telecam.station.config import StationConfig
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from tests.lab.web.test_study_api import TLX_ANSWERS, TOKEN, advance, post, ws_url
from tests.station.station_helpers import FixedPredictor


class FullDisk:
    """A store method that fails as SQLite does on a full disk while ``full`` is set."""

    def __init__(self, method: Callable[..., Any]) -> None:
        self.method, self.full, self.calls = method, True, 0

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        self.calls += 1
        if self.full:
            raise sqlite3.OperationalError("database or disk is full")
        return self.method(*args, **kwargs)


@contextlib.contextmanager
def study_server(tmp: Path) -> Iterator[tuple[ThreadedServer, StudyDesk]]:
    config = StationConfig(port=0, token=TOKEN, db=tmp / "station.db", width=64, height=36, train=False)
    study = StudyConfig("study1", trials=1, conditions=("manual", "auto"))
    station = Station(config, FixedPredictor([(Viewpoint.from_degrees(40.0, 70.0), 0.9)]), 0, fixed_model=True)
    part = StudyExtension(study, station)
    with ThreadedServer(station, extensions=[part]) as srv:
        yield srv, part.desk


def _index(srv: ThreadedServer, participant: str) -> int:
    r = httpx.get(f"{srv.base}/study/api/state", params={"participant": participant, "token": TOKEN}, timeout=30)
    return int(r.json()["index"])


def _wait(predicate: Callable[[], bool], timeout: float = 15.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.1)
    return predicate()


def test_refused_answers_are_kept_said_and_the_step_completes_once_they_are_stored(tmp_path: Path) -> None:
    with study_server(tmp_path) as (srv, desk):
        at = advance(srv, "P03", "questionnaire")["index"]
        disk = FullDisk(desk.store.add_answers)
        desk.store.add_answers = disk  # type: ignore[method-assign]
        r = post(srv, "submit", {"participant": "P03", "step": at, "answers": TLX_ANSWERS})
        assert r.status_code == 503, r.text
        body = r.json()
        assert body["kept"] and "not saved yet (database or disk is full)" in body["error"]
        assert body["state"]["index"] == at and len(desk.unsaved) == 1
        assert _wait(lambda: disk.calls >= 2)  # retried in the background, still refused: nothing moves on
        assert _index(srv, "P03") == at
        disk.full = False
        assert _wait(lambda: _index(srv, "P03") == at + 1)  # stored by the retry, and the step completed
        assert len(desk.unsaved) == 0
        again = post(srv, "submit", {"participant": "P03", "step": at, "answers": TLX_ANSWERS})
        assert again.status_code == 409 and again.json()["state"]["index"] == at + 1  # a second click: the new step
    with StudyStore(tmp_path / "station.db", readonly=True) as store:
        answers = store.answers_table(completed_only=False)
    mine = answers[(answers["participant"] == "P03") & (answers["step"] == at)]
    assert dict(zip(mine["item"], mine["value"], strict=True)) == TLX_ANSWERS
    assert not list(tmp_path.glob("*.study-unsaved-*.jsonl"))


def test_what_is_still_refused_at_shutdown_goes_to_a_fallback_file(tmp_path: Path) -> None:
    with study_server(tmp_path) as (srv, desk):
        at = advance(srv, "P04", "questionnaire")["index"]
        desk.store.add_answers = FullDisk(desk.store.add_answers)  # type: ignore[method-assign]
        assert post(srv, "submit", {"participant": "P04", "step": at, "answers": TLX_ANSWERS}).status_code == 503
    (path,) = tmp_path.glob("station.db.study-unsaved-*.jsonl")
    (line,) = [json.loads(t) for t in path.read_text().splitlines()]
    assert line == {"kind": "answers", "participant": "P04", "step": at,
                    "data": {"questionnaire": "tlx", "answers": TLX_ANSWERS}}  # fmt: skip
    # the fallback file goes back into the database with `telecam study-restore`, once (a second run finds it there)
    from telecam.cli import main

    assert main(["study-restore", str(path), "--db", str(tmp_path / "station.db")]) == 0
    assert main(["study-restore", str(path), "--db", str(tmp_path / "station.db")]) == 0
    with StudyStore(tmp_path / "station.db", readonly=True) as store:
        assert store.progress("P04") == at + 1
        answers = store.answers_table()
    mine = answers[(answers["participant"] == "P04") & (answers["step"] == at)]
    assert dict(zip(mine["item"], mine["value"], strict=True)) == TLX_ANSWERS
    assert set(mine["condition"]) == {store_condition(tmp_path, "P04", at)}


def store_condition(tmp: Path, participant: str, step: int) -> str | None:
    with StudyStore(tmp / "station.db", readonly=True) as store:
        return store.plan(participant).step(step).condition


def test_a_bad_fallback_line_or_a_write_out_of_turn_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from telecam.cli import main

    with study_server(tmp_path) as (srv, _):
        at = advance(srv, "P05", "questionnaire")["index"]
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"kind": "answers", "participant": "P05", "step": 3, "data": {}}\n{"kind": "draft"}\n')
    db = str(tmp_path / "station.db")
    assert main(["study-restore", str(bad), "--db", db]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{bad}:2: a study write has exactly kind, participant, step and data" in err
    late = tmp_path / "late.jsonl"
    late.write_text(json.dumps({"kind": "complete", "participant": "P05", "step": at + 3, "data": {}}) + "\n")
    assert main(["study-restore", str(late), "--db", db]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"step of P05 at step {at + 3}: cannot complete step {at + 3}" in err


def test_a_refused_trial_is_said_in_the_video_and_its_study_message_comes_once_stored(tmp_path: Path) -> None:
    from websockets.sync.client import connect

    with study_server(tmp_path) as (srv, desk):
        at = advance(srv, "P05", "trial")["index"]
        disk = FullDisk(desk.store.add_trial)
        desk.store.add_trial = disk  # type: ignore[method-assign]
        with connect(ws_url(srv, "P05", at), origin=Origin(srv.base), max_size=2**22) as conn:
            assert json.loads(conn.recv(timeout=30))["study"]["step"] == at
            conn.send(json.dumps({"type": "toggle", "seq": 1}))
            told: list[str] = []
            done: dict[str, Any] | None = None
            deadline = time.monotonic() + 30
            while done is None and time.monotonic() < deadline:
                data = conn.recv(timeout=10)
                if isinstance(data, bytes):
                    continue
                m = json.loads(data)
                if m["type"] == "error":
                    told.append(m["message"])
                    disk.full = False  # space returns once the page was told
                elif m["type"] == "study":
                    done = m
        assert any("not saved yet (database or disk is full)" in t for t in told)
        assert done is not None and done["completed"] == at and done["index"] == at + 1
        assert _index(srv, "P05") == at + 1


@pytest.mark.browser
@pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium at /usr/bin/chromium")
def test_the_page_says_not_saved_yet_and_moves_on_once_the_answers_are_stored(browser: Any, tmp_path: Path) -> None:
    from telecam.lab.questionnaires import TLX

    with study_server(tmp_path) as (srv, desk):
        at = advance(srv, "P06", "questionnaire")["index"]
        disk = FullDisk(desk.store.add_answers)
        desk.store.add_answers = disk  # type: ignore[method-assign]
        ctx = browser.new_context(viewport={"width": 1280, "height": 800})
        try:
            page = ctx.new_page()
            errors: list[str] = []
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(f"{srv.base}/study?participant=P06&token={TOKEN}")
            page.wait_for_function(f"window.telecamStudy.state && window.telecamStudy.state.index === {at}",
                                   timeout=20_000)  # fmt: skip
            for item in TLX.items:
                page.check(f'input[name="{item.key}"][value="{TLX_ANSWERS[item.key]}"]')
            page.click("#next")
            page.wait_for_function("window.telecamStudy.errors.some(e => e.includes('not saved yet'))", timeout=20_000)
            assert "database or disk is full" in page.inner_text("#error")
            assert page.evaluate("window.telecamStudy.state.index") == at  # still at the questionnaire
            disk.full = False  # space returns: the station stores the kept answers, the page moves on by itself
            page.wait_for_function(f"window.telecamStudy.state.index === {at + 1}", timeout=30_000)
            assert errors == []
        finally:
            ctx.close()
