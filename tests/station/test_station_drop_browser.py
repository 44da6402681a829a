"""A pick whose cube slips out while lifting, end to end: recorded as a failure, "cube dropped" on the video.

A real server on 127.0.0.1 and Debian's Chromium (headless) via Playwright. The trial is laid out
with the open fingers already around the red cube (the scripted operator's reach, so the grasp
itself is not left to a key-driven approach); the page closes the gripper (Space) and lifts it
(Shift + W); during the lift the fingers are opened a little, and the cube slips out.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from telecam.data.sqlite import SequenceStore
from telecam.sim import Workplace
from telecam.sim import scripted as S
from telecam.sim.constants import CUBE_SIZE
from telecam.station.bench import CHROMIUM
from telecam.station.config import StationConfig
from telecam.station.rules import FreePlay
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from telecam.station.session import DROPPED, Session
from tests.station.station_helpers import make_tiny_model

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium at /usr/bin/chromium"),
]

TOKEN = "browser-test-token-0123456789"


class AtTheCube(FreePlay):
    """Free play whose trials start with the open fingers around the red cube."""

    def lay_out(self, wp: Workplace, rng: np.random.Generator) -> None:
        super().lay_out(wp, rng)
        S.reach(wp)


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[ThreadedServer]:
    tmp = tmp_path_factory.mktemp("station")
    config = StationConfig(port=0, token=TOKEN, db=tmp / "station.db", model=make_tiny_model(tmp / "model"),
                           width=320, height=180, task="top-place", mode="manual", train=False)  # fmt: skip
    with ThreadedServer(Station.from_config(config)) as srv:
        yield srv


def session_of(server: ThreadedServer, page: Any) -> Session:
    sid = page.evaluate("window.telecam.hello.session")
    (handle,) = [h for h in server.station.registry.handles() if h.id == sid]
    return handle.session


def test_a_cube_that_slips_out_while_lifting_is_a_failure_shown_on_the_video(browser, server) -> None:
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(server.url)
        page.wait_for_function("window.telecam.hello && window.telecam.status", timeout=30_000)
        session = session_of(server, page)
        session.assign(AtTheCube(server.station.config))
        page.wait_for_function("window.telecam.status.trial >= 2 && window.telecam.status.phase === 'pick'",
                               timeout=20_000)  # fmt: skip
        page.focus("#view")
        page.keyboard.press("Space")  # close the fingers on the cube: the pick is not decided yet
        page.wait_for_function("window.telecam.status.phase === 'lift'", timeout=10_000)
        assert page.evaluate("window.telecam.trials.length") == 0  # touching the cube is no success
        z0 = page.evaluate("window.telecam.status.gripper.position[2]")
        page.keyboard.down("Shift")
        page.keyboard.down("KeyW")  # lift
        page.wait_for_function(f"window.telecam.status.gripper.position[2] > {z0} + 0.005", timeout=10_000)
        session.workplace.rig.command_opening(CUBE_SIZE + 0.006)  # a little too wide: the cube slips out
        page.wait_for_function(
            f"(() => {{ const n = document.getElementById('notice');"
            f" return n && !n.hidden && n.textContent === '{DROPPED}'; }})()",
            timeout=10_000,
        )
        page.keyboard.up("KeyW")
        page.keyboard.up("Shift")
        page.wait_for_function("window.telecam.recorded.length > 0", timeout=10_000)
        trial = page.evaluate("window.telecam.trials[window.telecam.trials.length - 1]")
        assert trial["action"] == "pick" and not trial["success"] and trial["done"] and not trial["trial_success"]
        assert "failure" in page.inner_text("#trials") and "cube dropped" in page.inner_text("#log")
        with SequenceStore(server.station.config.db, readonly=True) as store:
            (record,) = [s for s in store.sequences() if s.id == trial["record"]]
        assert record.success is False and record.task == "pick" and record.meta["grasp"] == "dropped"
        assert record.meta["decided_time"] > record.meta["action_time"]
        assert errors == []
    finally:
        page.close()
