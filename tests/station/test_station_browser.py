"""The station end to end: a real server on 127.0.0.1, Debian's Chromium (headless) via Playwright."""

from __future__ import annotations

import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest

from telecam.data.record import ControlSequence
from telecam.data.sqlite import SequenceStore
from telecam.geometry import Viewpoint, angle_between
from telecam.station.app import REJECT_REPLIES_PER_S
from telecam.station.bench import CHROMIUM
from telecam.station.config import StationConfig
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from tests.station.station_helpers import make_tiny_model, right_up

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium at /usr/bin/chromium"),
]

TOKEN = "browser-test-token-0123456789"


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[ThreadedServer]:
    tmp = tmp_path_factory.mktemp("station")
    config = StationConfig(port=0, token=TOKEN, db=tmp / "station.db", model=make_tiny_model(tmp / "model"),
                           width=320, height=180, task="pick", mode="assist", train_epochs=1, swap_every=5,
                           max_sessions=10, session_ttl_s=60.0)  # fmt: skip
    with ThreadedServer(Station.from_config(config)) as srv:
        yield srv


@pytest.fixture(scope="module")
def context(browser) -> Iterator[Any]:
    ctx = browser.new_context(viewport={"width": 1280, "height": 800})
    yield ctx
    ctx.close()


SCRIPT_ERRORS: list[str] = []
"""The script errors of every page the tests open (each test checks its own: :func:`no_script_errors`)."""


@pytest.fixture(autouse=True)
def no_script_errors() -> Iterator[None]:
    """Every test of this module fails if a page raised a script error while it ran."""
    before = len(SCRIPT_ERRORS)
    yield
    assert SCRIPT_ERRORS[before:] == []


def open_tab(context: Any, server: ThreadedServer) -> Any:
    page = context.new_page()
    page.on("pageerror", lambda e: SCRIPT_ERRORS.append(str(e)))
    page.goto(server.url)
    page.wait_for_function("window.telecam.hello && window.telecam.status && window.telecam.frames > 2", timeout=30_000)
    return page


@pytest.fixture(scope="module")
def page(context, server) -> Iterator[Any]:
    p = open_tab(context, server)
    yield p
    p.close()


def settled(page: Any) -> dict[str, Any]:
    """The status once the station has applied every input the page sent (and a fresh status came)."""
    page.wait_for_function("window.telecam.status.seq >= window.telecam.seq", timeout=10_000)
    t = page.evaluate("window.telecam.status.time")
    page.wait_for_function(f"window.telecam.status.time > {t} + 0.25", timeout=10_000)
    return page.evaluate("window.telecam.status")


def stats(server: ThreadedServer) -> dict[str, Any]:
    return httpx.get(f"{server.base}/api/stats", params={"token": TOKEN}, timeout=10).json()


def test_page_loads_shows_the_controls_and_frames_arrive(page) -> None:
    hello = page.evaluate("window.telecam.hello")
    assert (hello["width"], hello["height"], hello["task"], hello["mode"]) == (320, 180, "pick", "assist")
    n = page.evaluate("window.telecam.frames")
    page.wait_for_function(f"window.telecam.frames > {n} + 10", timeout=10_000)
    size = page.evaluate("[document.getElementById('view').width, document.getElementById('view').height]")
    assert size == [320, 180]
    lit = page.evaluate("""() => {
        const c = document.getElementById('view');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let s = 0;
        for (let i = 0; i < d.length; i += 4) s += d[i] + d[i + 1] + d[i + 2];
        return s / (d.length / 4);
    }""")
    assert lit > 20  # a rendered scene, not a black canvas
    controls = page.inner_text("#controls")
    assert "Shift" in controls and "Space" in controls and "hold C alone" in controls


def test_keyboard_moves_the_gripper_in_the_direction_asked(page) -> None:
    before = settled(page)
    right, up = right_up(Viewpoint.from_degrees(before["camera"]["theta"], before["camera"]["phi"]))
    page.keyboard.down("Shift")
    page.keyboard.down("KeyD")
    page.wait_for_timeout(600)
    page.keyboard.up("KeyD")
    mid = settled(page)
    page.keyboard.down("KeyW")
    page.wait_for_timeout(600)
    page.keyboard.up("KeyW")
    page.keyboard.up("Shift")
    after = settled(page)
    d1 = np.subtract(mid["gripper"]["position"], before["gripper"]["position"])
    d2 = np.subtract(after["gripper"]["position"], mid["gripper"]["position"])
    assert d1 @ right > 0.02 and abs(d1 @ up) < 0.3 * (d1 @ right)  # D: to the right of the image
    assert d2 @ up > 0.02 and abs(d2 @ right) < 0.3 * (d2 @ up)  # W: up in the image
    assert after["camera"] == before["camera"]  # the camera stood still meanwhile


def test_a_view_request_moves_the_camera_to_the_predicted_view(page) -> None:
    page.keyboard.down("KeyC")
    page.keyboard.down("ArrowLeft")  # drive the camera first, so the request starts elsewhere
    page.wait_for_timeout(500)
    page.keyboard.up("ArrowLeft")
    page.keyboard.up("KeyC")
    before = settled(page)["camera"]
    page.keyboard.press("KeyV")
    page.wait_for_function("window.telecam.predictions.length > 0", timeout=10_000)
    prediction = page.evaluate("window.telecam.predictions[window.telecam.predictions.length - 1]")
    assert prediction["version"] == 0 and prediction["why"] == "request"
    settled(page)
    page.wait_for_function("!window.telecam.status.flying", timeout=10_000)
    after = settled(page)["camera"]
    goal = Viewpoint.from_degrees(prediction["theta"], prediction["phi"])
    start = Viewpoint.from_degrees(before["theta"], before["phi"])
    now = Viewpoint.from_degrees(after["theta"], after["phi"])
    assert float(angle_between(now.direction, goal.direction)) < np.radians(1.0)
    assert float(angle_between(now.direction, start.direction)) > np.radians(2.0)
    assert "model v0" in page.inner_text("#predictions")


def test_a_completed_attempt_lands_in_the_database_as_a_valid_record(page, server) -> None:
    page.keyboard.press("Space")  # close the gripper: the pick attempt, the final action
    page.wait_for_function("window.telecam.recorded.length > 0", timeout=10_000)
    trial = page.evaluate("window.telecam.trials[window.telecam.trials.length - 1]")
    recorded = page.evaluate("window.telecam.recorded[window.telecam.recorded.length - 1]")
    assert trial["action"] == "pick" and trial["done"] and recorded["id"] == trial["record"]
    with SequenceStore(server.station.config.db, readonly=True) as store:
        records = {s.id: s for s in store.sequences()}
    record = records[trial["record"]]
    assert ControlSequence.from_dict(json.loads(json.dumps(record.to_dict()))).id == record.id
    session = page.evaluate("window.telecam.hello.session")
    assert record.meta["camera_mode"] == "assist" and record.meta["session"] == session[:8]
    assert record.meta["model_version"] == 0 and record.meta["sim_task"] == "pick"
    assert len(record.trajectory) >= 2 and record.sources is not None and "auto" in record.sources
    assert "failure" in page.inner_text("#trials") or "success" in page.inner_text("#trials")


def test_online_training_swaps_the_model_after_five_records(page, server) -> None:
    assert stats(server)["model_version"] == 0
    while stats(server)["recorded_this_run"] < 5:
        n = page.evaluate("window.telecam.recorded.length")
        page.keyboard.press("Enter")  # a new trial
        page.wait_for_function("window.telecam.status.phase === 'pick'", timeout=10_000)
        page.keyboard.press("Space")
        page.wait_for_function(f"window.telecam.recorded.length > {n}", timeout=10_000)
    deadline = time.monotonic() + 90
    while stats(server)["model_version"] < 1:
        assert time.monotonic() < deadline, f"no swap: {stats(server)['trainer']}"
        time.sleep(0.5)
    s = stats(server)
    assert s["model_swaps"] == 1 and s["sequences_recorded"] >= 5
    version = s["model_version"]
    page.wait_for_function(f"window.telecam.models.some(m => m.version === {version})", timeout=10_000)
    assert f"model v{version}" in page.inner_text("#model")
    page.keyboard.press("Enter")
    page.wait_for_function("window.telecam.status.phase === 'pick'", timeout=10_000)
    page.keyboard.press("KeyV")
    page.wait_for_function(f"window.telecam.predictions.some(p => p.version === {version})", timeout=10_000)


def test_a_second_tab_gets_its_own_session(page, context, server) -> None:
    other = open_tab(context, server)
    try:
        first, second = page.evaluate("window.telecam.hello.session"), other.evaluate("window.telecam.hello.session")
        assert first != second
        mine = settled(page)["gripper"]["position"]
        theirs = settled(other)
        _, up = right_up(Viewpoint.from_degrees(theirs["camera"]["theta"], theirs["camera"]["phi"]))
        other.keyboard.down("Shift")
        other.keyboard.down("KeyS")
        other.wait_for_timeout(500)
        other.keyboard.up("KeyS")
        other.keyboard.up("Shift")
        moved = np.subtract(settled(other)["gripper"]["position"], theirs["gripper"]["position"])
        assert moved @ up < -0.02  # S: the second tab's gripper went down in its image
        assert settled(page)["gripper"]["position"] == mine  # the first tab's gripper did not move
        n1, n2 = page.evaluate("window.telecam.frames"), other.evaluate("window.telecam.frames")
        page.wait_for_function(f"window.telecam.frames > {n1} + 5", timeout=10_000)
        other.wait_for_function(f"window.telecam.frames > {n2} + 5", timeout=10_000)
        attached = [x for x in stats(server)["sessions"] if x["attached"]]
        assert {x["id"] for x in attached} >= {first[:8], second[:8]}
    finally:
        other.close()


def test_a_reloaded_tab_gets_its_session_back(page) -> None:
    before = settled(page)
    session = page.evaluate("window.telecam.hello.session")
    page.reload()
    page.wait_for_function("window.telecam.hello && window.telecam.status", timeout=30_000)
    hello = page.evaluate("window.telecam.hello")
    assert hello["resumed"] and hello["session"] == session
    assert settled(page)["trial"] == before["trial"]


def test_a_second_connection_takes_the_session_over(page, server) -> None:
    from websockets.sync.client import connect

    session = page.evaluate("window.telecam.hello.session")
    ws = server.base.replace("http://", "ws://") + f"/ws?token={TOKEN}&session={session}"
    with connect(ws, origin=server.base) as conn:
        hello = json.loads(conn.recv(timeout=30))
        assert hello["resumed"] and hello["session"] == session
        page.wait_for_function("!window.telecam.connected", timeout=10_000)
        assert "taken over" in page.inner_text("#connection")
    page.reload()  # the tab takes its session back
    page.wait_for_function("window.telecam.hello && window.telecam.hello.resumed", timeout=30_000)
    assert page.evaluate("window.telecam.hello.session") == session


def test_requests_without_the_token_are_refused(browser, server) -> None:
    from websockets.exceptions import InvalidStatus
    from websockets.sync.client import connect

    assert httpx.get(f"{server.base}/api/stats", timeout=10).status_code == 401
    wrong = httpx.get(f"{server.base}/api/health", headers={"Authorization": "Bearer wrong"}, timeout=10)
    assert wrong.status_code == 401
    ok = httpx.get(f"{server.base}/api/stats", headers={"Authorization": f"Bearer {TOKEN}"}, timeout=10)
    assert ok.status_code == 200
    assert {"frames_sent", "fps", "sequences_recorded", "model_version"} <= set(ok.json())
    ctx = browser.new_context()
    try:
        response = ctx.new_page().goto(f"{server.base}/")
        assert response is not None and response.status == 401
    finally:
        ctx.close()
    ws = server.base.replace("http://", "ws://") + "/ws"
    with pytest.raises(InvalidStatus):
        connect(ws, origin=server.base).close()
    with pytest.raises(InvalidStatus):
        connect(f"{ws}?token={TOKEN}", origin="http://evil.example").close()
    with connect(f"{ws}?token={TOKEN}", origin=server.base) as conn:
        assert json.loads(conn.recv(timeout=30))["type"] == "hello"


def test_junk_over_the_websocket_is_dropped_and_the_session_goes_on(server) -> None:
    from websockets.sync.client import connect

    from telecam.station.protocol import unpack_frame

    junk = ["not json", '{"type": "control", "seq": 1, "gripper": {"move": [NaN, 0, 0]}}', b"\x00\x01binary",
            '{"type": "toggle", "seq": -5}', '{"type": "teleport", "seq": 1}', "[" * 3000]  # fmt: skip
    ws = server.base.replace("http://", "ws://") + f"/ws?token={TOKEN}"
    with connect(ws, origin=server.base, max_size=2**22) as conn:
        sid = json.loads(conn.recv(timeout=30))["session"]
        rejected, frames = [], 0
        for item in junk:
            conn.send(item)
        deadline = time.monotonic() + 20
        while (len(rejected) < REJECT_REPLIES_PER_S or frames < 10) and time.monotonic() < deadline:
            data = conn.recv(timeout=10)
            if isinstance(data, bytes):
                frames += 1
                conn.send(json.dumps({"type": "ack", "frame": unpack_frame(data)[0].frame}))
            elif json.loads(data)["type"] == "rejected":
                rejected.append(json.loads(data)["reason"])
        assert frames >= 10  # the video goes on
        assert len(rejected) == REJECT_REPLIES_PER_S  # replies are rate-limited; the log and the count get all
        assert any("not valid JSON" in r for r in rejected) and any("NaN" in r for r in rejected)
        (mine,) = [x for x in stats(server)["sessions"] if x["id"] == sid[:8]]
        assert mine["rejected"] == len(junk) and mine["attached"]


def test_a_script_error_on_the_page_is_caught(page) -> None:
    """The check of :func:`no_script_errors` can fail: an error thrown in the page is seen."""
    before = len(SCRIPT_ERRORS)
    page.evaluate("setTimeout(() => { throw new Error('telecam test: thrown on purpose') }, 0)")
    page.wait_for_timeout(200)
    assert any("thrown on purpose" in e for e in SCRIPT_ERRORS[before:])
    del SCRIPT_ERRORS[before:]  # expected here: not this test's failure
