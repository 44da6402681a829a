"""Beyond the paper: distinct alternative views, and shared autonomy in assist."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.camera import AutoCamera, distinct_views, make_controller, tangent_direction, view_in_direction
from telecam.errors import ConfigError
from telecam.geometry import DEFAULT_REGION, Viewpoint, angle_between
from telecam.model.api import ScoredView
from tests.camera.camera_helpers import TARGET, FixedPredictor, drive

scored_views = st.lists(
    st.tuples(st.floats(30, 80), st.floats(-50, 90), st.floats(0, 1)).map(
        lambda x: ScoredView(Viewpoint.from_degrees(x[0], x[1]), np.zeros(3), x[2])
    ),
    max_size=40,
)


@settings(max_examples=100, deadline=None)
@given(views=scored_views, separation=st.floats(0, 60), limit=st.one_of(st.none(), st.integers(1, 6)))
def test_distinct_views_are_ranked_apart_and_cover_the_rest(
    views: list[ScoredView], separation: float, limit: int | None
) -> None:
    sep = np.radians(separation)
    kept = distinct_views(views, sep, limit)
    scores = [v.score for v in kept]
    assert scores == sorted(scores, reverse=True)
    for i, a in enumerate(kept):
        for b in kept[:i]:
            assert float(angle_between(a.view.direction, b.view.direction)) >= sep
    if views:
        assert kept[0].score == max(v.score for v in views), "the best view always leads"
    if limit is None:  # every dropped view is near a better kept one (greedy suppression)
        for v in views:
            if not any(v is k for k in kept):
                assert any(
                    float(angle_between(v.view.direction, k.view.direction)) < sep and k.score >= v.score for k in kept
                )
    else:
        assert len(kept) <= limit


def test_bad_suppression_settings() -> None:
    with pytest.raises(ConfigError, match="min_separation"):
        distinct_views([], -1.0)
    with pytest.raises(ConfigError, match="limit"):
        distinct_views([], 0.1, 0)


def test_tangent_direction_matches_the_trackpad_axes() -> None:
    here = Viewpoint.from_degrees(55, 10)
    east = Viewpoint.from_degrees(55, 30).direction
    below = Viewpoint.from_degrees(70, 10).direction
    assert tangent_direction(here, east)[0] > 0.99, "greater azimuth is to the right"
    assert tangent_direction(here, below) == pytest.approx((0.0, -1.0), abs=1e-9), "greater zenith is down"
    assert tangent_direction(here, here.direction) == (0.0, 0.0)


def test_view_in_direction_picks_the_best_candidate_in_the_cone() -> None:
    here = Viewpoint.from_degrees(55, 10)
    cands = [
        ScoredView(Viewpoint.from_degrees(55, 40), np.zeros(3), 0.4),  # right
        ScoredView(Viewpoint.from_degrees(50, 45), np.zeros(3), 0.6),  # right, a bit up
        ScoredView(Viewpoint.from_degrees(75, 10), np.zeros(3), 0.9),  # down
        ScoredView(Viewpoint.from_degrees(55, 13), np.zeros(3), 1.0),  # right but too close
    ]
    kw = {"cone": np.radians(45), "min_step": np.radians(5)}
    assert view_in_direction(here, cands, [1, 0], **kw) is cands[1]
    assert view_in_direction(here, cands, [0, -1], **kw) is cands[2]
    assert view_in_direction(here, cands, [-1, 0], **kw) is None
    assert view_in_direction(here, cands, [0, 0], **kw) is None


# -- in the controllers --------------------------------------------------------------------------
def test_alternatives_are_off_by_default(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor)
    drive(cam, 2, start_view, lambda i: {"request": i == 0})
    assert isinstance(cam, AutoCamera) and len(cam.alternatives) == 1 and cam.next_alternative() is None


def test_next_alternative_steps_through_distinct_views(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor, alternatives=3, min_separation_deg=20.0)
    assert isinstance(cam, AutoCamera)
    run = drive(cam, 90, start_view, lambda i: {"request": i == 0})
    assert predictor.calls == [cam.config.candidates]
    ranked = [v.view.degrees for v in cam.alternatives]
    assert ranked == [pytest.approx((40.0, 60.0)), pytest.approx((70.0, -30.0))], "the near-duplicate is suppressed"
    goal = cam.next_alternative()
    assert goal is not None and goal.degrees == pytest.approx((70.0, -30.0)) and cam.alternative_index == 1
    run = drive(cam, 120, run.last, t0=run.contexts[-1].time + 1 / 60)
    assert run.ticks[0].event == "alternative" and run.last.degrees == pytest.approx((70.0, -30.0))
    assert cam.next_alternative() is not None and cam.alternative_index == 0, "cycles back to the best"


def test_alternative_midway_keeps_the_flight_smooth(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("auto", predictor=predictor, alternatives=3)
    assert isinstance(cam, AutoCamera)
    first = drive(cam, 20, start_view, lambda i: {"request": i == 0})
    assert cam.flying(first.contexts[-1].time + 1 / 60)
    before, before_start = cam.path, cam.path_start
    cam.next_alternative()
    assert before is not None and cam.path is not None and cam.path is not before
    _, v_old = before.state(cam.path_start - before_start)
    assert np.linalg.norm(v_old) > 0.5 and np.allclose(cam.path.state(0.0)[1], v_old), "re-planned from the velocity"
    rest = drive(cam, 150, first.last, t0=first.contexts[-1].time + 1 / 60)
    positions = np.array([t.position for t in first.ticks + rest.ticks])
    speeds = np.linalg.norm(np.diff(positions, axis=0), axis=1) * 60
    assert np.abs(np.diff(speeds))[17:22].max() < 0.2, "no jump in speed when stepping to the alternative"


def test_assist_is_paper_faithful_by_default(start_view: Viewpoint, predictor: FixedPredictor) -> None:
    cam = make_controller("assist", predictor=predictor)
    run = drive(cam, 60, start_view, lambda i: {"request": i == 0, "manual": "E" if i == 10 else None})
    assert run.ticks[10].event == "interrupted" and predictor.calls == [1]


def test_shared_autonomy_nudge_picks_the_candidate_in_that_direction(start_view: Viewpoint) -> None:
    left, right = Viewpoint.from_degrees(50, -40), Viewpoint.from_degrees(50, 50)
    predictor = FixedPredictor([(left, 0.9), (right, 0.6)])
    cam = make_controller("assist", predictor=predictor, shared_autonomy=True, alternatives=2)
    run = drive(cam, 150, start_view, lambda i: {"request": i == 0, "manual": "E" if 5 <= i < 10 else None})
    assert predictor.calls == [cam.config.candidates]
    assert isinstance(cam, AutoCamera) and cam.alternative_index == 1, "the nudge chose the second alternative"
    assert run.ticks[5].event == "retargeted" and {t.source for t in run.ticks[5:10]} == {"auto"}
    assert run.last.degrees == pytest.approx(right.degrees), "flew to the view on the right, not the best-scored"
    assert cam.log.r_auto() == 1.0


def test_shared_autonomy_without_a_candidate_stops_like_the_paper(start_view: Viewpoint) -> None:
    predictor = FixedPredictor([(Viewpoint.from_degrees(50, -40), 0.9)])
    cam = make_controller("assist", predictor=predictor, shared_autonomy=True)
    run = drive(cam, 40, start_view, lambda i: {"request": i == 0, "manual": "E" if 5 <= i < 8 else None})
    assert run.ticks[5].event == "interrupted" and run.ticks[5].source == "manual"


def test_shared_autonomy_hands_over_when_the_input_is_held(start_view: Viewpoint) -> None:
    predictor = FixedPredictor([(Viewpoint.from_degrees(50, -40), 0.9), (Viewpoint.from_degrees(50, 80), 0.5)])
    cam = make_controller("assist", predictor=predictor, shared_autonomy=True, takeover_s=0.25)
    run = drive(cam, 60, start_view, lambda i: {"request": i == 0, "manual": "E" if i >= 5 else None})
    sources = [t.source for t in run.ticks]
    takeover = 5 + int(np.ceil(0.25 * 60))
    assert sources[5:takeover] == ["auto"] * (takeover - 5), "the nudge's flight, while the hold is short"
    assert sources[takeover] == "manual" and run.ticks[takeover].event == "interrupted"
    assert all(DEFAULT_REGION.contains(v.theta, v.phi) for v in run.views)
    assert np.allclose(run.ticks[-1].look_at, TARGET)
