"""The visible share of a target's pixels (segmentation rendering)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from telecam.errors import ConfigError
from telecam.geometry.spherical import Viewpoint
from telecam.sim import Workplace
from telecam.sim.occlusion import visible_fraction
from telecam.sim.render import FrameRenderer
from telecam.sim.scripted import go_to


def _fraction(wp: Workplace) -> float:
    """The red cube's visible share (the workplace's target while picking)."""
    assert wp.phase == "pick"
    return wp.visible_fraction()


def test_segmentation_names_the_geoms_in_view(make_workplace: Callable[..., Workplace]) -> None:
    wp = make_workplace("top-place")
    renderer = FrameRenderer(wp.rig.model)
    try:
        seg = renderer.segment(wp.rig.data, wp._mjv_camera, 160, 90)
        assert seg.shape == (90, 160) and seg.dtype == np.int32
        names = {wp.rig.model.geom(int(g)).name for g in np.unique(seg) if g >= 0}
        assert {"red_cube", "table", "cube_0"} <= names
        alone = renderer.segment(wp.rig.data, wp._mjv_camera, 160, 90, only=[wp.rig._red_geom])
        assert set(np.unique(alone).tolist()) == {-1, wp.rig._red_geom}
        frame = renderer.render(wp.rig.data, wp._mjv_camera, 160, 90)  # the flags are back: colour again
        assert frame.std() > 5
        with pytest.raises(ConfigError, match="within"):
            renderer.segment(wp.rig.data, wp._mjv_camera, 4000, 90)
    finally:
        renderer.close()


def test_nothing_hides_the_red_cube_at_the_start(make_workplace: Callable[..., Workplace]) -> None:
    assert _fraction(make_workplace("top-place")) == pytest.approx(1.0)


def test_the_gripper_in_the_line_of_sight_hides_the_cube(make_workplace: Callable[..., Workplace]) -> None:
    wp = make_workplace("pick")
    view = Viewpoint.from_degrees(60.0, 20.0)
    red = wp.target().position
    palm = np.array([0.0, 0.0, 0.07])  # the palm above the TCP: the open fingers would frame the cube
    go_to(wp, red + 0.16 * view.direction - palm, 0.0, tol=0.004)  # the gripper between the camera and the cube
    wp.set_camera(view)
    hidden = _fraction(wp)
    wp.set_camera(Viewpoint.from_degrees(60.0, 80.0))
    seen = _fraction(wp)
    assert hidden < 0.5 < seen


def test_out_of_frame_is_zero_and_bad_ids_are_refused(make_workplace: Callable[..., Workplace]) -> None:
    wp = make_workplace("pick")
    view = Viewpoint.from_degrees(60.0, 20.0)
    wp.set_camera(view, look_at=wp.target().position - view.direction)  # the cube behind the camera
    assert _fraction(wp) == 0.0
    renderer = FrameRenderer(wp.rig.model)
    try:
        with pytest.raises(ConfigError, match="at least one geom"):
            visible_fraction(renderer, wp.rig.data, wp._mjv_camera, [])
        with pytest.raises(ConfigError, match="geom ids"):
            visible_fraction(renderer, wp.rig.data, wp._mjv_camera, [10_000])
    finally:
        renderer.close()


@pytest.mark.parametrize(("rig", "task"), [("floating", "top-place"), ("ur", "top-place"), ("ur", "side-place")])
def test_every_attempt_logs_how_much_of_its_target_the_camera_saw(
    rig: str, task: str, make_workplace: Callable[..., Workplace]
) -> None:
    """Each attempt's ``meta.visible``: the pick's of the red cube, the placement's of the place
    target (a cube, or the table's mark in side-place), the carried cube not counted as hiding it."""
    from telecam.sim.scripted import pick_and_place

    wp = make_workplace(task, rig=rig)
    pick_and_place(wp)
    records = [wp.record_attempt(a, f"a{i}") for i, a in enumerate(wp.attempts)]
    assert [r.meta["sim_task"] for r in records] == [task, task]
    for a, r in zip(wp.attempts, records, strict=True):
        assert a.visible is not None and 0.3 < a.visible <= 1.0 and r.meta["visible"] == round(a.visible, 6)


@pytest.mark.parametrize("rig", ["floating", "ur"])
def test_a_view_not_taken_is_measured_where_the_camera_would_be(
    rig: str, make_workplace: Callable[..., Workplace]
) -> None:
    """``visible_from`` tells a view the gripper blocks from a clear one without moving the camera, and
    agrees with the camera's own measure at its current view (the camera arm, left out, hides nothing there)."""
    wp = make_workplace("pick", rig=rig)
    view = Viewpoint.from_degrees(60.0, 20.0)
    red = wp.target().position
    palm = np.array([0.0, 0.0, 0.07])
    go_to(wp, red + 0.16 * view.direction - palm, 0.0, tol=0.004)
    here = wp.camera_view
    blocked, clear = wp.visible_from(view), wp.visible_from(Viewpoint.from_degrees(60.0, 80.0))
    assert blocked < 0.5 < clear and wp.camera_view == here
    assert wp.visible_from(here) == pytest.approx(wp.visible_fraction(), abs=0.05)


def test_an_attempt_is_kept_without_its_measure_where_nothing_renders(
    make_workplace: Callable[..., Workplace], monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    from telecam.sim.scripted import pick_and_place

    wp = make_workplace("top-place")

    def no_gl() -> None:
        raise ConfigError("rendering is disabled (MUJOCO_GL); set MUJOCO_GL=egl to render frames")

    monkeypatch.setattr(wp, "_frames", no_gl)
    pick_and_place(wp)
    assert len(wp.attempts) == 2 and all(a.visible is None for a in wp.attempts)
    assert "visible" not in wp.record_attempt(wp.attempts[0], "a").meta
    assert [r.message for r in caplog.records].count(
        "attempts carry no meta.visible: cannot render here (rendering is disabled (MUJOCO_GL); set MUJOCO_GL=egl "
        "to render frames)"
    ) == 1
