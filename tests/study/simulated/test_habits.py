from __future__ import annotations

import numpy as np
import pytest

from telecam.camera.modes import manual_step
from telecam.geometry.region import DEFAULT_REGION
from telecam.geometry.spherical import Viewpoint
from telecam.operators.scenario import APPROACH, DESCEND, LATERAL, ROTATE
from telecam.study.simulated.habits import preferred_view, trackpad_towards, view_family
from telecam.study.simulated.styles import ARCHETYPES


@pytest.mark.parametrize(
    ("u", "yaw", "code"),
    [((0.0, 0.0, 1.0), False, DESCEND), ((1.0, 0.0, 0.0), False, LATERAL), ((1.0, 0.0, -1.0), False, APPROACH),
     ((1.0, 0.0, 0.0), True, ROTATE)],
)  # fmt: skip
def test_view_family(u: tuple[float, float, float], yaw: bool, code: int) -> None:
    assert view_family(np.array(u) / np.linalg.norm(u), yaw)[0] == code


def test_preferred_view_shows_the_error_across_the_image() -> None:
    style = ARCHETYPES["expert"].operator_style()
    u = np.array([0.0, 1.0, 0.0])  # a horizontal error along y: views perpendicular to y, i.e. phi near 0
    rng = np.random.default_rng(0)
    for _ in range(20):
        goal, modes = preferred_view(rng, style, u, False, Viewpoint.from_degrees(50.0, 60.0), 0.0, DEFAULT_REGION)
        assert DEFAULT_REGION.contains(goal.theta, goal.phi)
        assert abs(goal.direction @ u) < 0.35
        assert len(modes) >= 1


def test_trackpad_flight_reaches_its_goal_through_the_manual_mode() -> None:
    view, goal = Viewpoint.from_degrees(70.0, -40.0), Viewpoint.from_degrees(40.0, 70.0)
    speed, dt = np.radians(45.0), 0.1
    steps = 0
    while (pad := trackpad_towards(view, goal, speed, dt, 0.9)) is not None and steps < 200:
        assert np.linalg.norm(pad) <= 0.9 + 1e-9
        view = manual_step(view, pad, speed, dt, DEFAULT_REGION)
        steps += 1
    assert pad is None and steps < 60  # about 3 s for a 100-degree flight at 40 deg/s, homing in
    assert np.degrees(np.arccos(np.clip(view.direction @ goal.direction, -1, 1))) < 2.5


def test_uncertain_direction_weighs_by_the_tolerances() -> None:
    from telecam.study.simulated.habits import uncertain_direction
    from telecam.study.simulated.perception import Belief

    b = Belief(np.zeros(3), 0.01, 0.0, 0.001)
    b.cov = np.array([[1.0, 0.0, 0.9], [0.0, 0.2, 0.0], [0.9, 0.0, 1.0]]) * 1e-4  # x and z doubted together
    loose_z = np.array([0.005, 0.005, 1.0])  # the vertical hardly matters: the worry is along x
    ratio, u, yaw = uncertain_direction(b, loose_z, 1.0)
    assert not yaw and abs(u[0]) > 0.99 and ratio == pytest.approx(2.0, rel=0.01)
    # u maximises u' cov u / u' T^2 u
    t2 = np.diag(loose_z**2)
    rng = np.random.default_rng(0)
    for v in rng.normal(size=(200, 3)):
        assert v @ b.cov @ v / (v @ t2 @ v) <= u @ b.cov @ u / (u @ t2 @ u) + 1e-12
