"""The live panel of the model's mind: the scores sent with a prediction, and drawn after a request
(a real server on 127.0.0.1, Debian's Chromium via Playwright)."""

from __future__ import annotations

import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from telecam.data.state import ManipulationState
from telecam.explain import equal_area
from telecam.geometry import Viewpoint
from telecam.model.predictor import ViewpointPredictor
from telecam.operators import generate
from telecam.station.bench import CHROMIUM
from telecam.station.config import StationConfig
from telecam.station.panel import PanelFeed, score_map
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor, make_tiny_model

TOKEN = "panel-test-token-0123456789"


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    return make_tiny_model(tmp_path_factory.mktemp("panel") / "model")


def test_the_map_holds_every_candidates_score_and_its_best_is_the_predicted_view(model) -> None:
    predictor = ViewpointPredictor.load(model, precision="fp32", search="full")
    state = ManipulationState.of(generate(1, seed=4)[0])
    views = [v.view for v in predictor.predict(state, top_k=3)]
    current = Viewpoint.from_degrees(60.0, 10.0)
    m = score_map(predictor, state, current, views, 1)
    assert m is not None and len(m.x) == len(m.y) == len(m.score) == len(predictor.candidates)
    assert m.score == pytest.approx(predictor.scores(state).tolist(), abs=5e-4)  # explain's full scan
    best = int(np.argmax(predictor.scores(state)))
    assert [m.x[best], m.y[best]] == pytest.approx(m.views[0], abs=1e-3)  # the model's first view is its argmax
    assert m.current == pytest.approx(equal_area(np.array([current.theta]), np.array([current.phi]))[0], abs=1e-4)
    assert m.index == 1 and m.ms > 0 and m.dump()["type"] == "scores"
    assert score_map(FixedPredictor([]), state, current, views, 0) is None  # no full scan: no map


def test_the_feed_posts_each_requests_map_from_its_own_thread_and_again_after_n(model) -> None:
    predictor = ViewpointPredictor.load(model, precision="fp32")
    state = ManipulationState.of(generate(1, seed=4)[0])
    views = [v.view for v in predictor.predict(state, top_k=3)]
    posted: list[dict[str, Any]] = []
    feed = PanelFeed(lambda m, key: posted.append(m))
    feed.request((predictor, state), views[1], views)
    for _ in range(200):
        if posted:
            break
        time.sleep(0.05)
    assert [m["request"] for m in posted] == [1] and posted[0]["index"] == 0
    feed.moved(2)
    assert posted[-1]["index"] == 2 and posted[-1]["score"] == posted[0]["score"]  # the same map, not scored again
    feed.request(None, views[0], views)  # a request the model did not serve: no map, the old one forgotten
    feed.moved(1)
    assert len(posted) == 2


@pytest.fixture(scope="module")
def server(tmp_path_factory, model) -> Iterator[ThreadedServer]:
    tmp = tmp_path_factory.mktemp("panel-station")
    config = StationConfig(port=0, token=TOKEN, db=tmp / "station.db", model=model, width=320, height=180,
                           task="pick", mode="assist", train=False)  # fmt: skip
    with ThreadedServer(Station.from_config(config)) as srv:
        yield srv


@pytest.mark.browser
@pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium at /usr/bin/chromium")
def test_the_panel_draws_after_a_request(browser, server, model) -> None:
    errors: list[str] = []
    page: Any = browser.new_page(viewport={"width": 1280, "height": 900})
    page.on("pageerror", lambda e: errors.append(str(e)))
    try:
        page.goto(server.url)
        page.wait_for_function("window.telecam.hello && window.telecam.frames > 2", timeout=30_000)
        assert page.evaluate("window.telecamPanel.draws") == 0
        page.keyboard.press("KeyV")
        page.wait_for_function("window.telecamPanel.draws > 0", timeout=10_000)
        m = page.evaluate("window.telecam.predictions[window.telecam.predictions.length - 1]")
        drawn = page.evaluate("window.telecamPanel.last")
        assert m["why"] == "request" and drawn["type"] == "scores" and drawn["request"] == 1
        assert drawn["index"] == m["index"] == 0
        assert len(drawn["score"]) == len(ViewpointPredictor.load(model).candidates)
        chosen = drawn["views"][0]
        goal = Viewpoint.from_degrees(m["theta"], m["phi"])
        assert chosen == pytest.approx(equal_area(np.array([goal.theta]), np.array([goal.phi]))[0], abs=1e-3)
        colours = page.evaluate("""() => {
            const c = document.getElementById('panel-map');
            const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
            const seen = new Set();
            for (let i = 0; i < d.length; i += 4) seen.add(`${d[i] >> 4},${d[i + 1] >> 4},${d[i + 2] >> 4}`);
            return seen.size;
        }""")
        assert colours > 20  # a heat map, not a blank card
        assert "candidates" in page.inner_text("#panel-note")
        assert page.evaluate("window.telecam.errors.length") == 0
    finally:
        page.close()
    assert errors == []
