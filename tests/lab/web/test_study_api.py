"""The study mode's endpoints without a browser: a real server on 127.0.0.1, validated requests, resume."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from websockets.typing import Origin

from telecam.cli import main
from telecam.data.sqlite import SequenceStore
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import Viewpoint
from telecam.lab.questionnaires import TLX
from telecam.lab.store import StudyStore
from telecam.lab.web.config import StudyConfig
from telecam.lab.web.routes import CLOSE_STEP_GONE, StudyExtension
from telecam.station.config import StationConfig
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor

TOKEN = "study-api-test-token-0123456789"
TLX_ANSWERS = {"mental": 2, "physical": 3, "temporal": 1, "performance": 7, "effort": 4, "frustration": 1}


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[ThreadedServer]:
    tmp = tmp_path_factory.mktemp("study")
    config = StationConfig(port=0, token=TOKEN, db=tmp / "station.db", width=64, height=36, train=False)
    study = StudyConfig("study1", trials=1, conditions=("manual", "auto"))
    station = Station(config, FixedPredictor([(Viewpoint.from_degrees(40.0, 70.0), 0.9)]), 0, fixed_model=True)
    with ThreadedServer(station, extensions=[StudyExtension(study, station)]) as srv:
        yield srv


def post(server: ThreadedServer, what: str, body: Any) -> httpx.Response:
    content = body if isinstance(body, str | bytes) else json.dumps(body)
    return httpx.post(f"{server.base}/study/api/{what}", content=content, params={"token": TOKEN}, timeout=30,
                      headers={"content-type": "application/json"})  # fmt: skip


def ws_url(server: ThreadedServer, participant: str, step: int | str) -> str:
    return server.base.replace("http://", "ws://") + f"/study/ws?token={TOKEN}&participant={participant}&step={step}"


def finish_trial(server: ThreadedServer, participant: str, step: int) -> dict[str, Any]:
    """Connect to trial ``step``, make the final action at once (a failed pick), return the ``study`` message."""
    from websockets.sync.client import connect

    with connect(ws_url(server, participant, step), origin=Origin(server.base), max_size=2**22) as conn:
        hello = json.loads(conn.recv(timeout=30))
        assert hello["study"]["step"] == step
        conn.send(json.dumps({"type": "toggle", "seq": 1}))
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            data = conn.recv(timeout=10)
            if isinstance(data, str) and json.loads(data)["type"] == "study":
                return json.loads(data)
    raise AssertionError("no study message after the final action")


def advance(server: ThreadedServer, participant: str, to_kind: str) -> dict[str, Any]:
    """Walk ``participant`` (begun) to the first step of ``to_kind``: intros and tutorials by Next, trials by a pick."""
    state = post(server, "begin", {"participant": participant}).json()
    while state["step"]["kind"] != to_kind:
        if state["step"]["kind"] == "trial":
            state = finish_trial(server, participant, state["index"])
        else:
            state = post(server, "submit", {"participant": participant, "step": state["index"]}).json()
    return state


def stored(server: ThreadedServer, participant: str) -> tuple[int, list[tuple[str, str, Any]], int]:
    with StudyStore(server.station.config.db, readonly=True) as store:
        answers = store.answers_table(completed_only=False)
        mine = answers[answers["participant"] == participant]
        trials = store.trial_table(completed_only=False)
        return (store.progress(participant), list(zip(mine["questionnaire"], mine["item"], mine["value"], strict=True)),
                int((trials["participant"] == participant).sum()))  # fmt: skip


def test_begin_starts_and_resumes_and_refuses_bad_ids(server) -> None:
    first = post(server, "begin", {"participant": "P05"})
    assert first.status_code == 200 and first.json()["index"] == 0 and first.json()["step"]["kind"] == "intro"
    assert first.json()["order"] == ["auto", "manual"]  # row 5 of the Latin square of the two conditions
    nxt = post(server, "submit", {"participant": "P05", "step": 0}).json()
    assert nxt["index"] == 1 and nxt["step"]["kind"] == "tutorial" and nxt["step"]["name"] == "Auto-Cam"
    again = post(server, "begin", {"participant": "P05"}).json()  # a reopened browser: the same step
    assert again["index"] == 1
    state = httpx.get(f"{server.base}/study/api/state", params={"participant": "P05", "token": TOKEN}, timeout=10)
    assert state.json()["index"] == 1
    for bad, words in [({"participant": "Anna"}, "use letters followed by a number"),
                       ({"participant": "../x"}, "expected a name"), ({"participant": 7}, "expected a name"),
                       ({"participant": "P1", "admin": True}, "unknown field 'admin'"), ("{not json", "not valid JSON"),
                       ("x" * 9000, "longer than 8192 bytes")]:  # fmt: skip
        r = post(server, "begin", bad)
        assert r.status_code == 400 and words in r.json()["error"], (bad, r.json())
    assert httpx.post(f"{server.base}/study/api/begin", json={"participant": "P1"}, timeout=10).status_code == 401


def test_bad_answers_are_refused_with_a_reason_and_nothing_is_stored(server) -> None:
    state = advance(server, "P06", "questionnaire")
    step = state["index"]
    assert state["page"]["questionnaire"]["key"] == "tlx" and len(state["page"]["questionnaire"]["items"]) == 6
    before = stored(server, "P06")
    cases = [
        ({**TLX_ANSWERS, "mental": 8}, "mental", "1..7, got 8"),
        ({**TLX_ANSWERS, "effort": 0}, "effort", "1..7, got 0"),
        ({k: v for k, v in TLX_ANSWERS.items() if k != "temporal"}, "temporal", "not answered"),
        ({**TLX_ANSWERS, "fluency_1": 3}, "fluency_1", "unknown item"),
        ({**TLX_ANSWERS, "physical": "lots"}, "physical", "got 'lots'"),
    ]
    for answers, field, words in cases:
        r = post(server, "submit", {"participant": "P06", "step": step, "answers": answers})
        assert r.status_code == 400 and r.json()["field"] == field and words in r.json()["error"], r.json()
    for body, words in [({"participant": "P06", "step": step, "answers": {**TLX_ANSWERS, "mental": 2.5}}, "2.5"),
                        ({"participant": "P06", "step": step, "answers": {**TLX_ANSWERS, "mental": True}}, "True"),
                        ({"participant": "P06", "step": step, "answers": [1, 2]}, "expected an object"),
                        ({"participant": "P06", "step": step}, "needs answers"),
                        ({"participant": "P06", "step": step, "ranking": ["auto", "manual"]}, "needs answers"),
                        ({"participant": "P06", "step": "3", "answers": TLX_ANSWERS}, "submit.step")]:  # fmt: skip
        r = post(server, "submit", body)
        assert r.status_code == 400 and words in r.json()["error"], r.json()
    assert stored(server, "P06") == before  # nothing from a bad submission
    ok = post(server, "submit", {"participant": "P06", "step": step, "answers": TLX_ANSWERS})
    assert ok.status_code == 200 and ok.json()["page"]["questionnaire"]["key"] == "control"
    progress, answers, trials = stored(server, "P06")
    assert progress == step + 1 and trials == 1
    assert answers == [("tlx", i.key, TLX_ANSWERS[i.key]) for i in TLX.items]


def test_a_step_that_is_not_current_is_a_conflict_and_a_trial_is_not_submitted(server) -> None:
    state = advance(server, "P07", "trial")
    step = state["index"]
    r = post(server, "submit", {"participant": "P07", "step": step})
    assert r.status_code == 400 and "ends with its final action" in r.json()["error"]
    for other in (step - 1, step + 1):
        r = post(server, "submit", {"participant": "P07", "step": other})
        assert r.status_code == 409 and r.json()["state"]["index"] == step
        assert f"not P07's current step {step}" in r.json()["error"]
    assert stored(server, "P07")[0] == step


def test_the_video_opens_only_for_the_current_tutorial_or_trial(server) -> None:
    from websockets.sync.client import connect

    state = advance(server, "P08", "tutorial")
    for step, words in [(state["index"] + 1, "not P08's current step"), (0, "not P08's current step"),
                        ("x", "step: expected an integer")]:  # fmt: skip
        with connect(ws_url(server, "P08", step), origin=Origin(server.base)) as conn:
            message = json.loads(conn.recv(timeout=30))
            assert message["type"] == "error" and words in message["message"]
        assert conn.close_code == CLOSE_STEP_GONE
    with connect(ws_url(server, "P08", state["index"]), origin=Origin(server.base), max_size=2**22) as conn:
        hello = json.loads(conn.recv(timeout=30))
        assert hello["type"] == "hello" and hello["study"]["kind"] == "tutorial"
        assert hello["mode"] == state["step"]["condition"] and hello["alternatives"] == 0
        conn.send(json.dumps({"type": "reset", "seq": 1, "mode": "manual" if hello["mode"] != "manual" else "auto"}))
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            data = conn.recv(timeout=10)
            if isinstance(data, str) and json.loads(data)["type"] == "rejected":
                assert "no switching in a study" in json.loads(data)["reason"]
                break
        else:
            raise AssertionError("the mode switch was not refused")


def test_a_finished_trial_is_stored_with_its_measures_and_completes_the_step(server) -> None:
    state = advance(server, "P09", "trial")
    done = finish_trial(server, "P09", state["index"])
    assert done["completed"] == state["index"] and done["index"] == state["index"] + 1
    assert done["measures"]["success"] is False and done["measures"]["iou"] == 0.0
    with StudyStore(server.station.config.db, readonly=True) as store:
        trials = store.trial_table()
    row = trials[trials["participant"] == "P09"].iloc[0]
    assert (row["condition"], row["task"], row["repeat"]) == (state["step"]["condition"], state["step"]["task"], 1)
    assert row["task_time"] == pytest.approx(done["measures"]["task_time"]) and not row["success"]
    with StudyStore(server.station.config.db, readonly=True) as store:
        assert store.progress("P09") == state["index"] + 1
    deadline = time.monotonic() + 10  # the attempt is a demonstration too, committed by the writer thread
    while True:
        with SequenceStore(server.station.config.db, readonly=True) as records:
            mine = [r for r in records.sequences() if r.meta.get("session") == row["meta"]["session"]]
        if mine or time.monotonic() > deadline:
            break
        time.sleep(0.1)
    assert [r.meta["trial"] for r in mine] == [row["meta"]["trial"]] and mine[0].meta["sim_task"] == row["task"]
    study = {k: mine[0].meta[k] for k in ("study", "participant", "study_step", "study_kind")}
    assert study == {"study": "study1", "participant": "P09", "study_step": state["index"], "study_kind": "trial"}


def test_a_second_connection_of_a_participant_takes_the_video_over(server) -> None:
    from websockets.exceptions import ConnectionClosed
    from websockets.sync.client import connect

    state = advance(server, "P12", "tutorial")
    url = ws_url(server, "P12", state["index"])
    with connect(url, origin=Origin(server.base), max_size=2**22) as first:
        assert json.loads(first.recv(timeout=30))["type"] == "hello"
        with connect(url, origin=Origin(server.base), max_size=2**22) as second:
            assert json.loads(second.recv(timeout=30))["study"]["participant"] == "P12"
            with pytest.raises(ConnectionClosed):
                while True:
                    first.recv(timeout=10)
            assert first.close_code == 4409  # the older one is told, and the page stops (study.js)


def test_the_experimenter_sees_every_participant_and_how_far_they_got(server) -> None:
    advance(server, "P13", "trial")
    reply = httpx.get(f"{server.base}/study/api/participants", params={"token": TOKEN}, timeout=10).json()
    assert reply["design"] == "study1"
    rows = {p["participant"]: p for p in reply["participants"]}
    with StudyStore(server.station.config.db, readonly=True) as store:
        assert list(rows) == store.participants()
        assert rows["P13"]["progress"] == store.progress("P13") and rows["P13"]["next_kind"] == "trial"
        assert rows["P13"]["order"] == list(store.plan("P13").order) and rows["P13"]["finished"] is False
    assert httpx.get(f"{server.base}/study/api/participants", timeout=10).status_code == 401


def test_the_study_page_is_served_behind_the_token_and_other_sites_cannot_submit(server) -> None:
    page = httpx.get(f"{server.base}/study", params={"token": TOKEN}, timeout=10)
    assert page.status_code == 200 and "/static/study.js" in page.text
    assert httpx.get(f"{server.base}/study", timeout=10).status_code == 401
    url, body = f"{server.base}/study/api/begin", json.dumps({"participant": "P10"})
    form = httpx.post(url, content=body, params={"token": TOKEN}, headers={"content-type": "text/plain"}, timeout=10)
    assert form.status_code == 403 and "application/json" in form.json()["error"]  # a cross-site form's kind
    evil = httpx.post(url, content=body, params={"token": TOKEN}, timeout=10,
                      headers={"content-type": "application/json", "origin": "http://evil.example"})  # fmt: skip
    assert evil.status_code == 403 and "evil.example" in evil.json()["error"]
    with StudyStore(server.station.config.db, readonly=True) as store:
        assert "P10" not in store.participants()


def test_station_config_of_a_study(tmp_path, capsys) -> None:
    station = Station(StationConfig(db=tmp_path / "s.db"), FixedPredictor([]), 0)
    with pytest.raises(ConfigError, match="fixed model"):
        StudyExtension(StudyConfig("study1"), station)
    station.store.close()
    with pytest.raises(UnknownChoiceError):
        StudyConfig("study3")
    code = main(["serve", "--participant", "P01", "--db", str(tmp_path / "s.db")])
    assert code == 2 and "participant needs a study (--study study1|study2)" in capsys.readouterr().err
    listed = StudyConfig("study2", conditions=["assist"])  # type: ignore[arg-type]
    assert listed.conditions == ("assist",)


def test_serve_refuses_a_bad_participant_before_it_starts(capsys, tmp_path) -> None:
    code = main(["serve", "--study", "study1", "--participant", "Anna", "--db", str(tmp_path / "s.db")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "participant ID 'Anna'" in err
    code = main(["serve", "--study", "study2", "--participant", "P1", "--study-conditions", "manual,orbit"])
    assert code == 2 and "unknown condition of study2 'orbit'" in capsys.readouterr().err
    code = main(["serve", "--study", "study2", "--study-trials", "9", "--db", str(tmp_path / "s.db")])  # no ID given
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and "trials must be an integer 1..4, got 9" in err
