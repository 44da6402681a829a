"""The study pages for the docs (``telecam station-bench --screenshots DIR`` takes them after the
station's): a station in study mode on a temporary database, driven in Chromium as a participant
and an experimenter would.

- ``study-trial.png``: a Study 1 trial in the manual mode after ``V``, refused and said so on the
  video;
- ``study-control.png``: the control-experience questionnaire, with what its scale means;
- ``study-participants.png``: the experimenter's list (the study's mode names, steps from 0).
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from telecam.lab.web.config import StudyConfig
from telecam.lab.web.routes import StudyExtension
from telecam.station.bench import BenchSettings, launch_chromium
from telecam.station.config import StationConfig
from telecam.station.server import ThreadedServer
from telecam.station.service import Station

__all__ = ["STUDY_SHOTS", "take_study_screenshots"]

STUDY_SHOTS = ("study-trial.png", "study-control.png", "study-participants.png")
"""The files :func:`take_study_screenshots` writes."""
_CONDITIONS = ("manual", "auto")
_TLX_ANSWER = "4"


def take_study_screenshots(settings: BenchSettings, out: str | Path) -> list[Path]:
    """The pictures of :data:`STUDY_SHOTS` in ``out``, from Study 1 shortened to manual and auto,
    one trial each (the serving model: ``settings.model``, or the default model)."""
    from playwright.sync_api import sync_playwright

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    shots = [out / name for name in STUDY_SHOTS]
    with tempfile.TemporaryDirectory() as tmp:
        model = None if settings.model is None else Path(settings.model)
        config = StationConfig(port=0, db=Path(tmp) / "study.db", model=model, train=False,
                               width=settings.width, height=settings.height)  # fmt: skip
        station = Station.from_config(config, fixed_model=True)
        study = StudyConfig("study1", trials=1, conditions=_CONDITIONS)
        with ThreadedServer(station, extensions=[StudyExtension(study, station)]) as srv, sync_playwright() as pw:
            browser = launch_chromium(pw, settings.chromium)
            try:
                page = browser.new_page(viewport={"width": 1500, "height": 900})
                participant = next(f"P{n:02d}" for n in range(1, 9) if _first_is_manual(study, n))
                page.goto(f"{srv.base}/study?participant={participant}")
                page.wait_for_function("window.telecamStudy.state !== null", timeout=60_000)
                page.click("#next")  # the intro
                page.wait_for_function("window.telecamStudy.state.step.kind === 'tutorial'", timeout=20_000)
                page.click("#next")  # ready after the practice
                page.wait_for_function("window.telecamStudy.state.step.kind === 'trial'", timeout=20_000)
                page.click("#start-button")
                page.wait_for_function("window.telecam.status && window.telecam.frames > 5", timeout=30_000)
                page.keyboard.press("KeyV")  # no view requests in the manual mode: refused, on the video
                page.wait_for_function("!document.getElementById('notice').hidden", timeout=10_000)
                page.screenshot(path=str(shots[0]))
                page.keyboard.press("Space")  # the final action: a missed grasp ends the trial
                page.wait_for_function("window.telecamStudy.state.step.kind === 'questionnaire'", timeout=20_000)
                for box in page.locator(f'#form input[value="{_TLX_ANSWER}"]').all():
                    box.check()
                page.click("#next")
                page.wait_for_function("window.telecamStudy.state.page.questionnaire.key === 'control'", timeout=20_000)
                page.screenshot(path=str(shots[1]), clip={"x": 0, "y": 0, "width": 470, "height": 900})
                page.goto(f"{srv.base}/study")
                page.wait_for_function("window.telecamStudy.participants !== null", timeout=20_000)
                page.screenshot(path=str(shots[2]), clip={"x": 0, "y": 0, "width": 480, "height": 330})
            finally:
                browser.close()
    return shots


def _first_is_manual(study: StudyConfig, number: int) -> bool:
    """Whether participant ``number``'s order starts with the manual mode."""
    from telecam.lab.web.desk import plan_for

    return plan_for(study, f"P{number:02d}").order[0] == "manual"
