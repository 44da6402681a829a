"""The path planner: property tests over any pair of feasible views, re-planning, settings."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.camera import PROFILES, CameraPath, PathPlanner, PlannerConfig, ProfileName
from telecam.camera.bench import MOVE_60, manual_move_time
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import DEFAULT_REGION, FeasibleRegion, Viewpoint, angle_between, spherical_to_directions

FD_DT = 1.0 / 500.0
PLANNERS = {name: PathPlanner(PlannerConfig(profile=name)) for name in PROFILES}

thetas = st.floats(DEFAULT_REGION.theta_min, DEFAULT_REGION.theta_max)
phis = st.floats(DEFAULT_REGION.phi_min, DEFAULT_REGION.phi_max)
radii = st.floats(0.5, 0.7)
ON_SPHERE = st.just(0.6)


@st.composite
def views(draw: st.DrawFn, radius: st.SearchStrategy[float] = ON_SPHERE) -> Viewpoint:
    return Viewpoint.from_degrees(draw(thetas), draw(phis), draw(radius))


def sampled(path: CameraPath) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions, velocities and unit directions at FD_DT steps, the arrival included."""
    t = np.append(np.arange(0.0, path.duration, FD_DT), path.duration)
    pos, vel = path.state(t)
    return pos, vel, spherical_to_directions(pos[:, 0], pos[:, 1])


def assert_valid(path: CameraPath, planner: PathPlanner, goal: Viewpoint) -> None:
    """Never outside the region or the radius band, never NaN, within the speed limit, arrives."""
    pos, vel, d = sampled(path)
    region, cfg = planner.region, planner.config
    assert np.all(np.isfinite(pos)) and np.all(np.isfinite(vel))
    assert np.all(region.contains(pos[:, 0], pos[:, 1], tol=1e-12))
    band = (region.radius - region.radius_tolerance - 1e-12, region.radius + region.radius_tolerance + 1e-12)
    assert np.all((pos[:, 2] >= band[0]) & (pos[:, 2] <= band[1]))
    t = np.append(np.arange(0.0, path.duration, FD_DT), path.duration)
    if len(t) > 1:
        fd_speed = angle_between(d[1:], d[:-1]) / np.diff(t)
        assert fd_speed.max() <= cfg.max_speed * (1 + 1e-9), f"speed {np.degrees(fd_speed.max()):.3f} deg/s"
    end = path.sample(path.duration + 1.0)
    assert float(angle_between(end.direction, goal.direction)) < 1e-9
    assert end.r == pytest.approx(cfg.radius, abs=1e-12)


@pytest.mark.parametrize("profile", PROFILES)
@settings(max_examples=80, deadline=None)
@given(start=views(radii), goal=views())
def test_any_flight_between_feasible_views_is_valid(profile: ProfileName, start: Viewpoint, goal: Viewpoint) -> None:
    planner = PLANNERS[profile]
    path = planner.plan(start, goal)
    assert_valid(path, planner, goal)
    (_, v0), (_, v1) = path.state(0.0), path.state(path.duration)
    assert np.allclose(v0, 0.0) and np.allclose(v1, 0.0), "starts and ends at rest"
    assert path.start.degrees == pytest.approx(start.degrees, abs=1e-9)


@pytest.mark.parametrize("profile", PROFILES)
@settings(max_examples=60, deadline=None)
@given(
    a=views(radii),
    b=views(),
    goals=st.lists(views(), min_size=1, max_size=3),
    when=st.lists(st.floats(0, 1), min_size=3, max_size=3),
)
def test_replanning_midway_keeps_position_and_velocity(
    profile: ProfileName, a: Viewpoint, b: Viewpoint, goals: list[Viewpoint], when: list[float]
) -> None:
    planner = PLANNERS[profile]
    path = planner.plan(a, b)
    for goal, frac in zip(goals, when, strict=False):
        t = frac * path.duration
        new = planner.replan(path, t, goal)
        (p_old, v_old), (p_new, v_new) = path.state(t), new.state(0.0)
        assert np.allclose(p_new, p_old, atol=1e-12)
        assert np.allclose(v_new, v_old, atol=1e-9), "no velocity jump at the switch"
        assert_valid(new, planner, goal)
        path = new


def test_replan_velocity_is_continuous_by_finite_differences() -> None:
    """The camera's world velocity just before and just after a switch agree."""
    planner = PathPlanner()
    path = planner.plan(Viewpoint.from_degrees(70, -40), Viewpoint.from_degrees(40, 80))
    t, h = 0.5 * path.duration, 1e-5
    new = planner.replan(path, t, Viewpoint.from_degrees(75, -45))  # turn back

    def position(p: CameraPath, s: float) -> np.ndarray:
        return p.sample(s).position(np.zeros(3))

    before = (position(path, t) - position(path, t - h)) / h
    after = (position(new, h) - position(new, 0.0)) / h
    assert np.linalg.norm(before) > 0.3, "the camera was moving fast"
    assert np.linalg.norm(after - before) < 1e-3 * np.linalg.norm(before)


def test_replan_after_arrival_is_a_flight_from_rest() -> None:
    planner = PathPlanner()
    a, b, c = (Viewpoint.from_degrees(*x) for x in ((50, 0), (60, 30), (40, -20)))
    path = planner.plan(a, b)
    new = planner.replan(path, path.duration + 5.0, c)
    assert new.duration == pytest.approx(planner.plan(b, c).duration)
    assert np.allclose(new.state(0.0)[1], 0.0)


def test_great_circle_when_feasible() -> None:
    planner = PathPlanner()
    a, b = Viewpoint.from_degrees(70, -30), Viewpoint.from_degrees(45, 50)
    _, _, d = sampled(planner.plan(a, b))
    length = float(np.sum(angle_between(d[1:], d[:-1])))
    assert length == pytest.approx(float(angle_between(a.direction, b.direction)), rel=1e-6)


def test_path_that_would_cross_the_zenith_limit_stays_inside() -> None:
    """The great circle between two views at 35 deg zenith, 140 deg apart, rises above 30 deg."""
    a, b = Viewpoint.from_degrees(35, -50), Viewpoint.from_degrees(35, 90)
    w = float(angle_between(a.direction, b.direction))
    mid = (a.direction + b.direction) / (2 * np.cos(w / 2))
    assert np.degrees(np.arccos(mid[2])) < 30.0, "the great circle leaves the region"
    path = PathPlanner().plan(a, b)
    pos, _, _ = sampled(path)
    assert np.degrees(pos[:, 0].min()) >= 30.0 - 1e-9
    assert_valid(path, PathPlanner(), b)


def test_goal_and_start_are_clamped_into_the_region() -> None:
    planner = PathPlanner()
    path = planner.plan(Viewpoint.from_degrees(10, 120, 0.9), Viewpoint.from_degrees(85, -70, 0.6))
    assert path.start.degrees == pytest.approx((30.0, 90.0)) and path.start.r == pytest.approx(0.7)
    assert path.goal.degrees == pytest.approx((80.0, -50.0))
    assert_valid(path, planner, Viewpoint.from_degrees(80, -50))


def test_radius_only_move_is_smooth_and_within_radial_speed() -> None:
    planner = PathPlanner()
    path = planner.plan(Viewpoint.from_degrees(50, 10, 0.7), Viewpoint.from_degrees(50, 10, 0.6))
    t = np.linspace(0, path.duration, 2001)
    r = path.state(t)[0][:, 2]
    assert path.duration > 0 and r[0] == pytest.approx(0.7) and r[-1] == pytest.approx(0.6)
    assert np.abs(np.diff(r) / np.diff(t)).max() <= planner.config.max_radial_speed * (1 + 1e-9)


def test_default_60_degree_move_is_no_slower_than_flying_it_by_hand() -> None:
    """The justification of the defaults (docs/camera.md), measured with the manual mode."""
    assert float(angle_between(MOVE_60[0].direction, MOVE_60[1].direction)) == pytest.approx(np.radians(60), abs=1e-6)
    auto = PathPlanner().plan(*MOVE_60).duration
    assert auto <= manual_move_time(*MOVE_60, speed_deg_s=60.0) <= manual_move_time(*MOVE_60, speed_deg_s=45.0)
    assert PathPlanner().move_time(*MOVE_60) == pytest.approx(auto)
    slower = PathPlanner(PlannerConfig(profile="minimum-jerk")).plan(*MOVE_60).duration
    assert slower > auto, "the default profile is the faster one"


def test_a_faster_limit_gives_a_shorter_flight() -> None:
    slow = PathPlanner(PlannerConfig(max_speed_deg_s=30.0)).plan(*MOVE_60)
    fast = PathPlanner(PlannerConfig(max_speed_deg_s=150.0, max_accel_deg_s2=900.0)).plan(*MOVE_60)
    assert fast.duration < slow.duration
    assert np.degrees(slow.speed(np.linspace(0, slow.duration, 1001)).max()) <= 30.0


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        ("max_speed_deg_s", -5.0, ConfigError),
        ("max_accel_deg_s2", float("inf"), ConfigError),
        ("max_radial_speed", 0.0, ConfigError),
        ("radius", 0.9, ConfigError),
        ("profile", "linear", UnknownChoiceError),
        ("region", "box", ConfigError),
    ],
)
def test_bad_planner_settings_are_config_errors(field: str, value: object, error: type[Exception]) -> None:
    with pytest.raises(error, match=field.split("_")[0] if field != "profile" else "linear"):
        PlannerConfig(**{field: value})  # type: ignore[arg-type]


def test_custom_region_is_respected() -> None:
    region = FeasibleRegion(theta_min=40, theta_max=60, phi_min=0, phi_max=45)
    planner = PathPlanner(PlannerConfig(region=region))
    path = planner.plan(Viewpoint.from_degrees(50, 20), Viewpoint.from_degrees(70, 90))
    assert path.goal.degrees == pytest.approx((60.0, 45.0))
    assert_valid(path, planner, Viewpoint.from_degrees(60, 45))


def test_camera_path_validates_its_knots() -> None:
    with pytest.raises(ConfigError, match="increase"):
        CameraPath(np.array([0.0, 0.0]), np.zeros((2, 3)), np.zeros((2, 3)))
    with pytest.raises(ConfigError, match="finite"):
        CameraPath(np.array([0.0, 1.0]), np.full((2, 3), np.nan), np.zeros((2, 3)))
    with pytest.raises(ConfigError, match="sample times"):
        PathPlanner().plan(*MOVE_60).state(float("nan"))
    hold = CameraPath.hold([1.0, 0.5, 0.6])
    assert hold.duration == 0.0 and hold.sample(3.0).theta == 1.0 and not hold.is_moving(0.0)


def _hermite(path: CameraPath, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cubic Hermite basis written out (the formula the path used before it took scipy's
    spline): positions and velocities at ``t`` inside ``[0, duration]``, before clamping."""
    k = np.clip(np.searchsorted(path.times, t, side="right") - 1, 0, path.times.size - 2)
    h = (path.times[k + 1] - path.times[k])[..., None]
    s = ((t - path.times[k]) / h[..., 0])[..., None]
    p0, p1, v0, v1 = path.points[k], path.points[k + 1], path.velocities[k], path.velocities[k + 1]
    s2, s3 = s * s, s * s * s
    pos = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * v0 + (3 * s2 - 2 * s3) * p1 + (s3 - s2) * h * v1
    vel = (6 * s2 - 6 * s) * (p0 - p1) / h + (3 * s2 - 4 * s + 1) * v0 + (3 * s2 - 2 * s) * v1
    return pos, vel


@pytest.mark.parametrize(("start", "goal"), [((60, 0), (40, 90)), ((30, -170), (80, 170)), ((50, 10), (50, 11))])
def test_the_path_is_the_hermite_curve_through_its_knots(start: tuple[float, float], goal: tuple[float, float]) -> None:
    planner = PathPlanner()
    path = planner.plan(Viewpoint.from_degrees(*start), Viewpoint.from_degrees(*goal))
    midway = planner.replan(path, 0.4 * path.duration, Viewpoint.from_degrees(45, -30))
    for p in (path, midway):
        t = np.concatenate([np.linspace(0.0, p.duration, 101), p.times])
        pos, vel = p.state(t)
        want_pos, want_vel = _hermite(p, t)
        assert np.abs(pos - want_pos).max() < 1e-12 and np.abs(vel - want_vel).max() < 1e-12
        assert pos[-1].tolist() == p.points[-1].tolist() and not np.any(vel[-1])  # exactly at the goal, at rest
