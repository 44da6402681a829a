"""A robot's reach in the camera modes: flights end at the last view it can take, requests find
only reachable views, and a request with none says so (toy reaches; the arms' own in tests/sim)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest

from telecam.camera import make_controller
from telecam.camera.modes import REACH_STEP_DEG
from telecam.errors import ConfigError
from telecam.geometry import Viewpoint
from telecam.geometry.reach import ViewReach
from tests.camera.camera_helpers import TARGET, FixedPredictor, drive


@dataclass
class PhiBelow:
    """Views with ``phi <= limit_deg`` only, at every radius of the band; counts its tests."""

    limit_deg: float
    radii: tuple[float, ...] = (0.5, 0.6, 0.7)
    tests: int = 0

    def reachable(self, view: Viewpoint, target: np.ndarray) -> bool:
        self.tests += 1
        return view.degrees[1] <= self.limit_deg + 1e-9


def request_once(reach: ViewReach | None, at: int = 0):  # type: ignore[no-untyped-def]
    return lambda i: {"request": i == at, "reach": reach}


def test_a_toy_reach_is_a_view_reach() -> None:
    assert isinstance(PhiBelow(0.0), ViewReach)


def test_a_flight_ends_at_the_last_view_the_camera_can_reach() -> None:
    """A flight to phi = 60 deg, with nothing beyond phi = 20 deg reachable."""
    cam = make_controller("random", rng=np.random.default_rng(0))
    goal = cam.fly_to(
        Viewpoint.from_degrees(50.0, -30.0), Viewpoint.from_degrees(50.0, 60.0), 0.0, PhiBelow(20.0), TARGET
    )
    assert cam.shortened and cam.path is not None and goal == cam.path.goal
    phi = [v.degrees[1] for v in cam.path.waypoints(np.radians(0.5))]
    assert max(phi) <= 20.0 + 1e-6  # never beyond the reach, along the whole flight
    assert goal.degrees[1] > 20.0 - 1.5 * REACH_STEP_DEG  # and not far short of it


def test_a_flight_whose_first_step_is_out_of_reach_stays_put() -> None:
    cam = make_controller("random", rng=np.random.default_rng(0))
    start = Viewpoint.from_degrees(60.0, 10.0)  # on the edge of the reach; the goal lies beyond it
    goal = cam.fly_to(start, Viewpoint.from_degrees(40.0, 60.0), 0.0, PhiBelow(10.0), TARGET)
    assert cam.shortened and goal.degrees == pytest.approx([60.0, 10.0]) and cam.path is not None
    assert cam.path.duration == 0.0


def test_the_random_mode_flies_in_reach() -> None:
    cam = make_controller("random", rng=np.random.default_rng(1))
    reach = PhiBelow(0.0)
    run = drive(cam, 600, Viewpoint.from_degrees(60.0, -20.0), lambda i: {"request": i % 60 == 0, "reach": reach})
    assert max(v.degrees[1] for v in run.views) <= 1e-6 and reach.tests > 0


def test_a_flight_in_reach_is_not_shortened(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor)
    run = drive(cam, 90, start_view, request_once(PhiBelow(180.0)))
    assert not cam.shortened and run.last.degrees == pytest.approx([40.0, 60.0])


def test_the_model_is_asked_for_reachable_views_only(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    """The fixture's best view (phi 60) is out of reach; the third (phi -30) is flown to."""
    cam = make_controller("auto", predictor=predictor)
    run = drive(cam, 120, start_view, request_once(PhiBelow(0.0)))
    assert run.last.degrees == pytest.approx([70.0, -30.0])


def test_a_request_with_no_reachable_view_says_so(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor)
    run = drive(cam, 10, start_view, request_once(PhiBelow(-90.0)))
    assert run.ticks[0].event == "unreachable" and cam.path is None
    assert all(v == start_view for v in run.views)


def test_a_replanned_flight_stays_in_reach(start_view: Viewpoint) -> None:
    """A second request during a flight re-plans from its motion; the new route is tested too."""
    views = iter([Viewpoint.from_degrees(40.0, -40.0), Viewpoint.from_degrees(40.0, 60.0)])

    class Next:
        def predict(self, state, top_k=1, reach=None):  # type: ignore[no-untyped-def]
            from telecam.model.api import ScoredView

            v = next(views)
            return [ScoredView(v, v.position(state.target.position), 1.0)]

    reach = PhiBelow(5.0)
    cam = make_controller("auto", predictor=Next())
    run = drive(cam, 150, start_view, lambda i: {"request": i in (0, 20), "reach": reach})
    assert run.ticks[20].event == "planned" and cam.shortened
    assert max(v.degrees[1] for v in run.views) <= 5.0 + 1e-6


def test_the_occlusion_penalty_puts_a_clear_view_first(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    """The fixture's best view (phi 60) would see a tenth of the target; with the penalty the auto
    mode flies to its clear third view, and asks the model for the views it measures."""
    from telecam.camera import ModeConfig
    from telecam.camera.auto import AutoCamera
    from telecam.camera.settings import OCCLUSION_VIEWS

    def visibility(view: Viewpoint) -> float:
        return 0.1 if abs(view.degrees[1] - 60.0) < 5.0 else 1.0

    def flown(penalty: float) -> Viewpoint:
        cam = AutoCamera(predictor, config=ModeConfig(occlusion_penalty=penalty))
        return drive(cam, 120, start_view, lambda i: {"request": i == 0, "visibility": visibility}).last

    assert flown(0.0).degrees == pytest.approx([40.0, 60.0])
    assert flown(0.5).degrees == pytest.approx([70.0, -30.0]) and predictor.calls[-1] == OCCLUSION_VIEWS
    with pytest.raises(ConfigError, match="occlusion_penalty"):
        ModeConfig(occlusion_penalty=1.5)


def test_a_replanned_flight_that_never_tests_clean_stops_where_it_is() -> None:
    """A re-plan from motion bends its route; when every shortened one still leaves the reach (here
    the camera flies towards phi = 60 deg, beyond the reach's phi <= 20 deg), the camera stops where
    it is instead of flying an untested route."""
    from telecam.camera.modes import MAX_SHORTENINGS

    @dataclass
    class Band:
        radii: tuple[float, ...] = (0.6,)
        tests: int = 0

        def reachable(self, view: Viewpoint, target: np.ndarray) -> bool:
            self.tests += 1
            theta, phi = view.degrees
            return theta >= 45.0 and phi <= 20.0

    cam = make_controller("random", rng=np.random.default_rng(0))
    start = Viewpoint.from_degrees(50.0, -40.0)
    cam.fly_to(start, Viewpoint.from_degrees(50.0, 60.0), 0.0)  # flying, no reach yet
    reach = Band()
    goal = cam.fly_to(start, Viewpoint.from_degrees(75.0, 60.0), 0.2, reach, TARGET)
    assert cam.path is not None and cam.shortened and goal == cam.path.goal
    step = np.radians(REACH_STEP_DEG)
    assert cam.path.duration == 0.0 or all(reach.reachable(v, TARGET) for v in cam.path.waypoints(step))
    assert reach.tests <= (MAX_SHORTENINGS + 1) * 25


def _many_views(n: int = 64) -> FixedPredictor:
    """``n`` views in a spiral over the region, scores falling with the rank."""
    return FixedPredictor(
        [(Viewpoint.from_degrees(35.0 + 40.0 * (i % 8) / 8, -40.0 + 125.0 * i / n), 1.0 - i / n) for i in range(n)]
    )


def test_alternatives_are_tested_against_the_reach_only_when_chosen(start_view: Viewpoint) -> None:
    """Alternatives ask for 64 candidates; only the distinct ones chosen are tested (a few, not 64),
    and every alternative offered is reachable."""
    from telecam.camera.auto import AutoCamera
    from telecam.camera.settings import ModeConfig

    reach = PhiBelow(30.0)
    cam = AutoCamera(_many_views(), config=ModeConfig(alternatives=3))
    run = drive(cam, 5, start_view, request_once(reach))
    assert run.ticks[0].event == "planned" and len(cam.alternatives) == 3
    assert all(v.view.degrees[1] <= 30.0 + 1e-9 for v in cam.alternatives)
    assert reach.tests < 64 // 4


def test_an_unreachable_request_forgets_the_last_ones_alternatives(start_view: Viewpoint) -> None:
    from telecam.camera.auto import AutoCamera
    from telecam.camera.settings import ModeConfig

    cam = AutoCamera(_many_views(), config=ModeConfig(alternatives=3))
    run = drive(cam, 120, start_view, request_once(PhiBelow(180.0)))
    assert len(cam.alternatives) == 3
    run = drive(cam, 5, run.last, request_once(PhiBelow(-90.0)), t0=2.0)
    assert run.ticks[0].event == "unreachable" and cam.alternatives == [] and cam.next_alternative() is None


def test_a_predictor_of_the_papers_interface_still_serves(start_view: Viewpoint) -> None:
    """A predictor without the ``reach`` keyword: asked without it on the ideal camera, and for many
    candidates (alternatives) with a reach, which the mode then tests itself."""
    from telecam.camera.auto import AutoCamera
    from telecam.camera.settings import ModeConfig
    from telecam.model.api import ScoredView

    class Paper:
        def predict(self, state, top_k=1):  # type: ignore[no-untyped-def]
            v = Viewpoint.from_degrees(40.0, 60.0)
            w = Viewpoint.from_degrees(60.0, -30.0)
            return [
                ScoredView(v, v.position(state.target.position), 0.9),
                ScoredView(w, w.position(state.target.position), 0.5),
            ][:top_k]

    assert drive(AutoCamera(Paper()), 120, start_view, request_once(None)).last.degrees == pytest.approx([40.0, 60.0])
    cam = AutoCamera(Paper(), config=ModeConfig(alternatives=2))
    assert drive(cam, 120, start_view, request_once(PhiBelow(0.0))).last.degrees == pytest.approx([60.0, -30.0])
