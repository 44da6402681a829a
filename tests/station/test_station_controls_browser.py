"""The operator's controls and feedback in Chromium (issue 19): what C asks for, refusals on the
video, the prediction list, the gravity-aligned motion frame and its arrows at the gripper."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from telecam.geometry import Viewpoint
from telecam.station.bench import CHROMIUM
from telecam.station.config import StationConfig
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor, hold_keys, video_notice

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium at /usr/bin/chromium"),
]

VIEWS = [
    (Viewpoint.from_degrees(40.0, 70.0), 0.02),
    (Viewpoint.from_degrees(75.0, -30.0), 0.01),
    (Viewpoint.from_degrees(55.0, 10.0), 0.005),
]  # all three in the region and the camera arm's reach
"""Three distinct views with small raw scores (the issue's 'score 0.00'): their shares 4 : 2 : 1."""
SENT = """
window.__sent = [];
const send = WebSocket.prototype.send;
WebSocket.prototype.send = function (data) {
  if (typeof data === "string") window.__sent.push(JSON.parse(data).type);
  return send.call(this, data);
};
"""
"""Counts what the page sends (an init script, before app.js runs)."""


def serve(tmp: Path, **config: Any) -> ThreadedServer:
    settings = {"port": 0, "db": tmp / "station.db", "width": 320, "height": 180, "task": "top-place",
                "mode": "assist", "train": False, "max_sessions": 8, **config}  # fmt: skip
    station = Station(StationConfig(**settings), FixedPredictor(VIEWS), 0, fixed_model=True)
    return ThreadedServer(station)


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[ThreadedServer]:
    with serve(tmp_path_factory.mktemp("controls")) as srv:
        yield srv


@pytest.fixture(scope="module")
def gravity(tmp_path_factory) -> Iterator[ThreadedServer]:
    with serve(tmp_path_factory.mktemp("gravity"), motion_frame="gravity") as srv:
        yield srv


@pytest.fixture
def page(browser, server) -> Iterator[Any]:
    """A fresh tab (its own session) on ``server``; the test fails if the page raised a script error."""
    errors: list[str] = []
    ctx = browser.new_context(viewport={"width": 1280, "height": 800})
    yield open_page(ctx, server, errors)
    ctx.close()
    assert errors == []


def open_page(ctx: Any, server: ThreadedServer, errors: list[str]) -> Any:
    p = ctx.new_page()
    p.on("pageerror", lambda e: errors.append(str(e)))
    p.add_init_script(SENT)
    p.goto(server.url)
    p.wait_for_function("window.telecam.hello && window.telecam.status && window.telecam.frames > 2", timeout=30_000)
    return p


def settled(page: Any) -> dict[str, Any]:
    page.wait_for_function("window.telecam.status.seq >= window.telecam.seq", timeout=10_000)
    t = page.evaluate("window.telecam.status.time")
    page.wait_for_function(f"window.telecam.status.time > {t} + 0.25", timeout=10_000)
    return page.evaluate("window.telecam.status")


def sent(page: Any, kind: str) -> int:
    return int(page.evaluate(f"window.__sent.filter((t) => t === {kind!r}).length"))


def notice(page: Any, words: str) -> str:
    """The video's notice once it shows ``words`` (on the video, not only in the log below the fold)."""
    text = video_notice(page, words)
    assert page.locator("#video #notice").is_visible()
    return text


def test_c_with_an_arrow_drives_the_camera_and_asks_nothing(page) -> None:
    before = settled(page)["camera"]
    page.keyboard.down("KeyC")
    page.wait_for_timeout(60)  # the arrow 60 ms after C, as in the issue
    page.keyboard.down("ArrowLeft")
    page.wait_for_timeout(600)
    page.keyboard.up("ArrowLeft")
    page.keyboard.up("KeyC")
    after = settled(page)["camera"]
    assert after["phi"] < before["phi"] - 5.0  # driven by hand, to the left (-phi)
    assert sent(page, "request") == 0 and page.evaluate("window.telecam.predictions.length") == 0
    assert page.locator("#predictions li").count() == 0
    hold_keys(page, "KeyC", ms=120)  # a short press alone asks for nothing either
    settled(page)
    assert sent(page, "request") == 0
    hold_keys(page, "KeyC", ms=600)  # held alone past the threshold: one request
    page.wait_for_function("window.telecam.predictions.length === 1", timeout=10_000)
    settled(page)
    assert sent(page, "request") == 1 and page.evaluate("window.telecam.predictions.length") == 1


def test_refusals_show_on_the_video(page) -> None:
    page.select_option("#mode", "manual")  # a new trial in the manual mode: no view requests, no alternatives
    page.wait_for_function("window.telecam.status.mode === 'manual'", timeout=10_000)
    page.keyboard.press("KeyV")
    assert "manual" in notice(page, "refused: view request")
    page.keyboard.press("KeyN")
    notice(page, "refused: next view")
    page.wait_for_function("document.getElementById('notice').hidden", timeout=10_000)  # briefly: it goes away
    page.evaluate("window.telecam.showVideoNotice('error: trial not stored', 'bad')")
    assert page.get_attribute("#notice", "class") == "bad"


def test_the_prediction_list_shows_rank_and_confidence_and_n_is_offered(page) -> None:
    page.keyboard.press("KeyV")
    page.wait_for_function("window.telecam.predictions.length === 1", timeout=10_000)
    first = page.evaluate("window.telecam.predictions[0]")
    assert (first["rank"], first["alternatives"], first["score"]) == (1, 3, 0.02)
    row = page.locator("#predictions li").first
    assert "#1 of 3" in row.inner_text() and "57%" in row.inner_text()  # 0.02 : 0.01 : 0.005 in odds
    assert "the model's score 0.0200" in str(row.get_attribute("title"))
    notice(page, "N: next view, 2 more")
    page.keyboard.press("KeyN")
    notice(page, "view 2 of 3 · N: next view, 1 more")
    page.keyboard.press("KeyN")
    notice(page, "N: back to the first view")
    for n in range(4, 13):  # past 9 rows the list's numbers still fit in its box
        page.keyboard.press("KeyN")
        page.wait_for_function(f"document.querySelectorAll('#predictions li').length === {n}", timeout=10_000)
    pad = page.evaluate("parseFloat(getComputedStyle(document.getElementById('predictions')).paddingLeft)")
    assert pad >= 30


def test_the_gravity_frame_moves_straight_down_and_the_arrows_show_it(browser, gravity) -> None:
    ctx, errors = browser.new_context(viewport={"width": 1280, "height": 800}), []
    try:
        page = open_page(ctx, gravity, errors)
        assert page.evaluate("window.telecam.hello.motion_frame") == "gravity"
        assert "straight up and down" in page.inner_text("#controls")
        before = settled(page)
        page.keyboard.down("Shift")
        page.keyboard.down("KeyS")
        page.wait_for_function("window.telecam.arrows.length === 1", timeout=10_000)
        key, x0, y0, x1, y1 = page.evaluate("window.telecam.arrows[0]")
        assert key == "S" and y1 > y0 + 10 and abs(x1 - x0) < 0.3 * (y1 - y0)  # down in the image
        page.wait_for_timeout(500)
        page.keyboard.up("KeyS")
        page.keyboard.up("Shift")
        page.wait_for_function("window.telecam.arrows.length === 0", timeout=10_000)  # only while a key is held
        after = settled(page)
        d = np.subtract(after["gripper"]["position"], before["gripper"]["position"])
        assert d[2] < -0.02 and np.hypot(d[0], d[1]) < 0.05 * abs(d[2])  # along world -z only
        assert before["camera"]["theta"] < 80.0  # the camera looks down at a slant: the view's 'down' would not be
    finally:
        ctx.close()
    assert errors == []
