"""``telecam station-bench --screenshots DIR``: the station's page for the docs, driven as an operator would.

The station runs as in the benchmark (:func:`telecam.station.bench.served`); Chromium drives the
gripper over the red cube by keyboard, asks for a view (assist mode), picks, and saves the page.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from telecam.station.bench import BenchSettings, launch_chromium, served

__all__ = ["KEYS", "take_screenshots"]


KEYS = (("KeyD", "KeyA"), ("KeyW", "KeyS"), ("KeyF", "KeyR"))
"""The gripper keys ``(+, -)`` along the viewing frame's right, up and back axes."""


def _drive_to(page: Any, goal: NDArray[np.float64], speed: float, rounds: int = 4) -> None:
    """Move the gripper's TCP to ``goal`` (world, metres) with the keyboard, as an operator would:
    one viewing-frame axis at a time, for as long as the distance along it takes at ``speed`` m/s."""
    from telecam.geometry.spherical import Viewpoint
    from telecam.sim.viewing import view_axes

    for _ in range(rounds):
        page.wait_for_timeout(400)
        status = page.evaluate("window.telecam.status")
        frame = view_axes(Viewpoint.from_degrees(status["camera"]["theta"], status["camera"]["phi"]))
        error = frame.T @ (goal - np.asarray(status["gripper"]["position"]))
        if float(np.abs(error).max()) < 0.003:
            return
        page.keyboard.down("Shift")
        for axis in np.argsort(-np.abs(error)):
            if abs(error[axis]) >= 0.002:
                key = KEYS[axis][0 if error[axis] > 0 else 1]
                page.keyboard.down(key)
                page.wait_for_timeout(1e3 * abs(float(error[axis])) / speed)
                page.keyboard.up(key)
        page.keyboard.up("Shift")


def take_screenshots(settings: BenchSettings, out: str | Path) -> list[Path]:
    """Screenshots of the page for the docs: the gripper driven over the red cube by keyboard, a
    view request (assist mode) and the live panel's picture of it, the arrow at the gripper while
    ``Shift`` + ``S`` is held (the video only), then the pick (the final action), the lift and the
    pick's outcome."""
    from playwright.sync_api import sync_playwright

    from telecam.sim.constants import CUBE_HALF, TABLE_TOP_Z
    from telecam.sim.tasks import task_spec
    from telecam.station.config import StationConfig

    red = task_spec("top-place").red
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    shots = []
    with served(settings, mode="assist", task="top-place") as (base, token), sync_playwright() as pw:
        browser = launch_chromium(pw, settings.chromium)
        try:
            page = browser.new_page(viewport={"width": 1700, "height": 980})
            page.goto(f"{base}/?token={token}")
            page.wait_for_function(
                "window.telecam && window.telecam.status && window.telecam.frames > 5", timeout=60_000
            )
            speed = StationConfig.gripper_speed
            _drive_to(page, np.array([red.x, red.y, TABLE_TOP_Z + CUBE_HALF + 0.06]), speed)
            page.wait_for_function("window.telecam.status.gripper.stationary", timeout=10_000)  # else refused
            page.keyboard.press("KeyV")  # ask the model for a view
            page.wait_for_function("window.telecam.predictions.length > 0", timeout=10_000)
            page.wait_for_timeout(2500)
            shots.append(out / "station-view-request.png")
            page.screenshot(path=str(shots[-1]))
            page.wait_for_function("window.telecamPanel.draws > 0", timeout=10_000)
            shots.append(out / "station-panel.png")  # the live panel of the model's mind, at that request
            page.locator("#panel").screenshot(path=str(shots[-1]))
            page.keyboard.down("Shift")  # the arrow at the gripper shows where the held key moves it
            page.keyboard.down("KeyS")
            page.wait_for_timeout(400)
            shots.append(out / "station-arrows.png")
            page.screenshot(path=str(shots[-1]), clip={"x": 0, "y": 0, "width": 1320, "height": 800})
            page.keyboard.up("KeyS")
            page.keyboard.up("Shift")
            _drive_to(page, np.array([red.x, red.y, TABLE_TOP_Z + CUBE_HALF]), speed)
            page.keyboard.press("Space")  # the final action: the pick, decided once the cube is held off the table
            page.wait_for_function("window.telecam.status.phase === 'lift'", timeout=10_000)
            _drive_to(page, np.array([red.x, red.y, TABLE_TOP_Z + CUBE_HALF + 0.05]), speed)
            page.wait_for_function("window.telecam.recorded.length > 0", timeout=10_000)
            page.wait_for_timeout(1500)
            shots.append(out / "station-outcome.png")
            page.screenshot(path=str(shots[-1]))
        finally:
            browser.close()
    return shots
