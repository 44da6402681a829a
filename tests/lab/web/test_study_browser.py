"""A short study with a person's browser: Debian's Chromium (headless) on a real station in study mode.

One participant goes through Study 1 shortened to two conditions with one trial each (intro,
tutorial, trial, TLX, control experience, break, ..., demographics, ranking, done), driving the
gripper and the camera with keys and ending each trial with the final action (Space); then the
database holds exactly what was entered and ``telecam report`` gives the same scale scores. A
second participant closes the browser mid-trial and mid-questionnaire and resumes.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from telecam.camera.settings import MODE_NAMES
from telecam.cli import main
from telecam.geometry import Viewpoint
from telecam.lab.questionnaires import CONTROL, TLX
from telecam.lab.store import StudyStore
from telecam.lab.web.config import StudyConfig
from telecam.lab.web.routes import StudyExtension
from telecam.station.bench import CHROMIUM
from telecam.station.config import StationConfig
from telecam.station.server import ThreadedServer
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor, hold_keys, video_notice

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="needs Debian's chromium at /usr/bin/chromium"),
]

TOKEN = "study-browser-token-0123456789"
CONDITIONS = ("manual", "auto")
TLX_ANSWERS = {"manual": [5, 4, 3, 2, 6, 1], "auto": [2, 2, 1, 3, 2, 1]}
"""Per condition, the answers to TLX's items in order."""
CONTROL_ANSWERS = {"manual": [3, 5, 2, 4, 4, 6, 2, 7, 1, 5, 6, 6], "auto": [6, 2, 6, 7, 6, 3, 5, 2, 6, 7, 6, 5]}
"""Per condition, the answers to the control-experience statements in order (reverse items among them)."""
DEMOGRAPHICS = {"age": "27", "gender": "female", "games": "weekly", "field": "physics"}
RANKING = ("auto", "manual")
ERRORS: list[str] = []
"""The script errors of every page the tests open (each test checks its own: :func:`no_script_errors`)."""


@pytest.fixture(autouse=True)
def no_script_errors() -> Iterator[None]:
    """Every test of this module fails if a page raised a script error while it ran."""
    before = len(ERRORS)
    yield
    assert ERRORS[before:] == []


@pytest.fixture(scope="module")
def server(tmp_path_factory) -> Iterator[ThreadedServer]:
    tmp = tmp_path_factory.mktemp("study-browser")
    config = StationConfig(port=0, token=TOKEN, db=tmp / "station.db", width=320, height=180, train=False,
                           session_ttl_s=60.0)  # fmt: skip
    study = StudyConfig("study1", trials=1, conditions=CONDITIONS)
    station = Station(config, FixedPredictor([(Viewpoint.from_degrees(40.0, 70.0), 0.9)]), 0, fixed_model=True)
    with ThreadedServer(station, extensions=[StudyExtension(study, station)]) as srv:
        yield srv


def open_study(browser: Any, server: ThreadedServer, participant: str) -> tuple[Any, Any]:
    """A new browser context (nothing kept from an earlier one) on the participant's study page."""
    ctx = browser.new_context(viewport={"width": 1280, "height": 800})
    page = ctx.new_page()
    page.on("pageerror", lambda e: ERRORS.append(str(e)))
    page.goto(f"{server.base}/study?participant={participant}&token={TOKEN}")
    page.wait_for_function("window.telecamStudy.state !== null", timeout=15_000)
    return ctx, page


def at_step(page: Any, index: int, kind: str) -> dict[str, Any]:
    """Wait until the page shows step ``index``; check that it is a ``kind`` step, and that nothing
    on the page reads ``null`` (every step of every test is checked)."""
    page.wait_for_function(f"window.telecamStudy.state && window.telecamStudy.state.index === {index}", timeout=20_000)
    state = page.evaluate("window.telecamStudy.state")
    assert state["step"]["kind"] == kind and page.get_attribute("#page", "data-kind") == kind
    assert not re.search(r"\bnull\b", page.inner_text("body")), page.inner_text("body")
    progress = "finished" if state["finished"] else f"step {index} · {index} of {state['total']} done"  # from 0
    assert page.inner_text("#progress") == progress
    return state


def start_trial(page: Any, index: int) -> None:
    assert page.is_visible("#start-button")
    page.click("#start-button")
    page.wait_for_function(f"window.telecam.hello && window.telecam.hello.study.step === {index} && "
                           "window.telecam.status && window.telecam.frames > 2", timeout=20_000)  # fmt: skip


def drive(page: Any, condition: str) -> None:
    """Some camera work in the condition's way, some gripper motion, then the final action."""
    if condition == "manual":
        hold_keys(page, "KeyC", "ArrowLeft", ms=400)
    else:
        page.keyboard.press("KeyV")  # ask for a view: the camera flies there (a black screen in Study 1)
        page.wait_for_function("window.telecam.predictions.length > 0", timeout=10_000)
        page.wait_for_function("window.telecam.status.time > 0 && !window.telecam.status.flying", timeout=10_000)
    hold_keys(page, "Shift", "KeyD", ms=300)
    page.wait_for_function("window.telecam.status.seq >= window.telecam.seq", timeout=10_000)
    page.keyboard.press("Space")


def answer(page: Any, items: tuple[Any, ...], values: list[int]) -> None:
    for i, (item, v) in enumerate(zip(items, values, strict=True)):
        assert page.is_disabled("#next") == (i < len(items))  # every item is required
        page.check(f'input[name="{item.key}"][value="{v}"]')
    assert page.is_enabled("#next")
    page.click("#next")


def test_a_short_study_stores_what_was_entered_and_the_report_agrees(browser, server, tmp_path, capsys) -> None:
    ctx, page = open_study(browser, server, "P03")
    state = at_step(page, 0, "intro")
    order = state["order"]
    intro = page.inner_text("#page")
    assert sorted(order) == sorted(CONDITIONS) and "2 camera modes" in intro and "1 pick-and-place trial." in intro
    page.click("#next")
    index = 1
    for k, cond in enumerate(order):
        tutorial = at_step(page, index, "tutorial")
        assert tutorial["step"]["condition"] == cond and tutorial["step"]["condition_number"] == k + 1
        page.wait_for_function("window.telecam.hello && window.telecam.frames > 2", timeout=20_000)
        assert page.evaluate("window.telecam.hello.mode") == cond and "Space" in page.inner_text("#page")
        page.click("#next")
        at_step(page, index + 1, "trial")
        start_trial(page, index + 1)
        drive(page, cond)
        tlx = at_step(page, index + 2, "questionnaire")
        assert tlx["page"]["questionnaire"]["key"] == "tlx" and page.is_hidden("#video")
        answer(page, TLX.items, TLX_ANSWERS[cond])
        at_step(page, index + 3, "questionnaire")
        assert "Strongly agree" in page.inner_text("#page")
        answer(page, CONTROL.items, CONTROL_ANSWERS[cond])
        index += 4
        if k == 0:
            at_step(page, index, "break")
            page.click("#next")
            index += 1
    at_step(page, index, "demographics")
    for key, value in DEMOGRAPHICS.items():
        if page.get_attribute(f'[name="{key}"]', "type") is None:  # a select
            page.select_option(f'select[name="{key}"]', value)
        else:
            page.fill(f'input[name="{key}"]', value)
    page.click("#next")
    at_step(page, index + 1, "ranking")
    for i, cond in enumerate(RANKING, start=1):
        page.select_option(f'select[name="rank{i}"]', cond)
    page.click("#next")
    at_step(page, index + 2, "done")
    assert "Thank you" in page.inner_text("#page")
    outcomes = page.evaluate("window.telecamStudy.outcomes")
    ctx.close()

    with StudyStore(server.station.config.db, readonly=True) as store:
        answers = store.answers_table()
        trials = store.trial_table()
    answers, trials = answers[answers["participant"] == "P03"], trials[trials["participant"] == "P03"]
    columns = (answers["questionnaire"], answers["condition"], answers["item"], answers["value"])
    got = {(q, c if isinstance(c, str) else None, i): v for q, c, i, v in zip(*columns, strict=True)}
    want: dict[tuple[str, str | None, str], Any] = {}
    for cond in CONDITIONS:
        want |= {("tlx", cond, item.key): v for item, v in zip(TLX.items, TLX_ANSWERS[cond], strict=True)}
        want |= {("control", cond, item.key): v for item, v in zip(CONTROL.items, CONTROL_ANSWERS[cond], strict=True)}
    want |= {("demographics", None, k): int(v) if k == "age" else v for k, v in DEMOGRAPHICS.items()}
    want |= {("ranking", None, f"rank_{c}"): i for i, c in enumerate(RANKING, start=1)}
    assert got == want

    assert sorted(trials["condition"]) == sorted(CONDITIONS) and list(trials["repeat"]) == [1, 1]
    by = {row["condition"]: row for _, row in trials.iterrows()}
    assert by["auto"]["t_auto"] > 0 and by["auto"]["r_auto"] == 1.0  # the flight asked for with V
    assert by["manual"]["t_manual"] > 0.2 and by["manual"]["r_auto"] == 0.0  # C + arrow key
    shown = [o for o in outcomes if o["done"]]
    assert [o["task_time"] for o in shown] == pytest.approx([by[c]["task_time"] for c in order], abs=2e-3)
    assert [o["trial_success"] for o in shown] == [bool(by[c]["success"]) for c in order]

    capsys.readouterr()
    assert main(["report", "--db", str(server.station.config.db), "--out", str(tmp_path / "report"), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    scales = result["questionnaires"]["scales"]
    for cond in CONDITIONS:
        for q, values in ((TLX, TLX_ANSWERS[cond]), (CONTROL, CONTROL_ANSWERS[cond])):
            scored = {i.key: (8 - v if i.reverse else v) for i, v in zip(q.items, values, strict=True)}
            for scale in q.scales:
                mean = float(np.mean([scored[i.key] for i in q.items_of(scale)]))
                assert scales[scale]["scores"]["P03"][cond] == pytest.approx(mean, abs=5e-5), (scale, cond)  # 4 digits
    assert (tmp_path / "report" / "report.html").exists()


def test_a_closed_browser_resumes_at_the_same_step_and_loses_nothing(browser, server) -> None:
    ctx, page = open_study(browser, server, "P04")
    at_step(page, 0, "intro")
    page.click("#next")
    at_step(page, 1, "tutorial")
    page.click("#next")
    at_step(page, 2, "trial")
    start_trial(page, 2)
    hold_keys(page, "Shift", "KeyW", ms=400)
    page.wait_for_function("window.telecam.status.time > 0.3", timeout=10_000)
    first_trial = page.evaluate("window.telecam.status.trial")
    ctx.close()  # the browser closes mid-trial

    with StudyStore(server.station.config.db, readonly=True) as store:
        assert store.progress("P04") == 2 and "P04" not in set(store.trial_table(completed_only=False)["participant"])
    ctx, page = open_study(browser, server, "P04")
    state = at_step(page, 2, "trial")  # the same step; the trial starts again
    assert state["step"]["trial"] == 1 and page.is_visible("#start-button")
    start_trial(page, 2)
    status = page.evaluate("window.telecam.status")
    assert status["trial"] == first_trial + 1 and status["time"] < 1.0
    page.keyboard.press("Space")
    at_step(page, 3, "questionnaire")
    answer(page, TLX.items, TLX_ANSWERS["manual"])
    at_step(page, 4, "questionnaire")
    page.check(f'input[name="{CONTROL.items[0].key}"][value="4"]')  # half an answer, then the browser closes
    ctx.close()

    ctx, page = open_study(browser, server, "P04")
    at_step(page, 4, "questionnaire")
    assert page.is_disabled("#next")  # nothing of the unsent form was kept
    ctx.close()
    with StudyStore(server.station.config.db, readonly=True) as store:
        assert store.progress("P04") == 4
        answers = store.answers_table()
        trials = store.trial_table()
    mine = answers[answers["participant"] == "P04"]
    assert list(mine["questionnaire"]) == ["tlx"] * 6 and list(mine["value"]) == TLX_ANSWERS["manual"]
    assert int((trials["participant"] == "P04").sum()) == 1  # the restarted trial, stored once


def test_a_second_tab_of_a_participant_takes_over_and_the_first_says_so(browser, server) -> None:
    first, one = open_study(browser, server, "P12")
    at_step(one, 0, "intro")
    one.click("#next")
    at_step(one, 1, "tutorial")  # a tutorial's video starts by itself
    one.wait_for_function("window.telecam.connected && window.telecam.frames > 2", timeout=20_000)
    second, two = open_study(browser, server, "P12")
    at_step(two, 1, "tutorial")
    two.wait_for_function("window.telecam.connected && window.telecam.frames > 2", timeout=20_000)
    one.wait_for_function("document.getElementById('page').dataset.kind === 'taken-over'", timeout=10_000)
    assert "another tab or window" in one.inner_text("#page") and one.is_hidden("#video")
    one.click("#next")  # "Continue here": this tab takes the video back, the other one stops
    two.wait_for_function("document.getElementById('page').dataset.kind === 'taken-over'", timeout=10_000)
    at_step(one, 1, "tutorial")
    first.close()
    second.close()


def test_without_an_id_the_page_asks_the_experimenter_for_one(browser, server) -> None:
    ctx = browser.new_context()
    page = ctx.new_page()
    page.on("pageerror", lambda e: ERRORS.append(str(e)))
    page.goto(f"{server.base}/study?token={TOKEN}")
    page.wait_for_function("window.telecamStudy.participants !== null", timeout=10_000)
    with StudyStore(server.station.config.db, readonly=True) as store:
        progress = store.progress_table()
    listed = page.locator("#participants tbody tr")
    assert listed.count() == len(progress)  # the experimenter's overview: everyone so far, and where they are
    for i, row in enumerate(progress.itertuples()):
        cells = listed.nth(i).locator("td").all_inner_texts()
        done = f"step {row.progress} · {row.progress} of {row.steps} done: {row.next_kind}"  # from 0, as the CSVs
        assert cells == [row.participant, " > ".join(MODE_NAMES[c] for c in row.order), done if not row.finished
                         else "finished"]  # fmt: skip
    assert (
        listed.nth(0).locator("a").get_attribute("href")
        == f"/study?participant={progress.participant[0]}&token={TOKEN}"
    )
    link = listed.nth(0).locator("a")
    assert link.evaluate("(a) => getComputedStyle(a).color") == "rgb(90, 169, 255)"  # the accent: light on dark
    for typed, shown in (("Anna", "use letters followed by a number"), ("P11", "Welcome")):
        page.goto(f"{server.base}/study?token={TOKEN}")
        page.fill("#participant", typed)
        page.click("#go")
        page.wait_for_function(f"location.search.includes('participant={typed}')", timeout=10_000)
        page.wait_for_function(f"document.getElementById('page').innerText.includes({shown!r})", timeout=10_000)
    assert page.evaluate("window.telecamStudy.state.participant") == "P11"
    ctx.close()


def test_a_script_error_on_the_study_page_is_caught(browser, server) -> None:
    """The check of :func:`no_script_errors` can fail: an error thrown in the study page is seen."""
    ctx, page = open_study(browser, server, "P05")
    before = len(ERRORS)
    page.evaluate("setTimeout(() => { throw new Error('telecam test: thrown on purpose') }, 0)")
    page.wait_for_timeout(200)
    assert any("thrown on purpose" in e for e in ERRORS[before:])
    del ERRORS[before:]  # expected here: not this test's failure
    ctx.close()


def test_the_pages_say_what_enter_does_show_refusals_and_what_the_scale_means(browser, server) -> None:
    ctx, page = open_study(browser, server, "P21")
    at_step(page, 0, "intro")
    page.click("#next")
    at_step(page, 1, "tutorial")
    # the first status too: the predicates below read it (frames can come before it)
    page.wait_for_function("window.telecam.connected && window.telecam.frames > 2 && window.telecam.status",
                           timeout=20_000)  # fmt: skip
    page.keyboard.press("Space")  # a missed grasp ends the practice trial: Enter starts it again
    page.wait_for_function("window.telecam.trials.some((t) => t.done)", timeout=10_000)
    assert "trial over, Enter for a new one" in page.text_content("#banner")
    page.keyboard.press("Enter")
    page.wait_for_function("window.telecam.status && window.telecam.status.phase === 'pick'", timeout=10_000)
    page.click("#next")
    trial = at_step(page, 2, "trial")
    start_trial(page, 2)
    mode = trial["step"]["condition"]
    page.keyboard.press("KeyN")  # no alternatives in a study
    video_notice(page, "refused: next view")
    page.keyboard.press("Enter")  # a study trial is not restarted
    video_notice(page, "refused: new trial: a study trial ends with its final action")
    if mode == "manual":
        page.keyboard.press("KeyV")
        video_notice(page, "refused: view request: the 'manual' camera mode has no view requests")
    ended = page.evaluate("window.telecam.trials.length")  # the practice's outcome is among them
    page.keyboard.press("Space")
    page.wait_for_function(f"window.telecam.trials.length > {ended}", timeout=10_000)
    banner = page.text_content("#banner")
    assert "trial over" in banner and "Enter" not in banner
    at_step(page, 3, "questionnaire")
    assert "1 = very low, 7 = very high" in page.inner_text("#page")
    answer(page, TLX.items, TLX_ANSWERS["manual"])
    at_step(page, 4, "questionnaire")
    text = page.inner_text("#page")
    assert "Perceived control experience" in text and "higher = better" not in text
    assert "1 = strongly disagree, 7 = strongly agree" in text and "negatively" in text
    ctx.close()
