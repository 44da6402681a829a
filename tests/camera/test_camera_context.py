"""The tick's inputs and outputs: trackpad directions, validation of everything a caller passes."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.camera import TRACKPAD_DIRECTIONS, CameraContext, CameraTick, trackpad_vector
from telecam.errors import CommandError, UnknownChoiceError
from telecam.geometry import Viewpoint
from tests.camera.camera_helpers import GRIPPER, TARGET


def test_eight_directions_are_unit_vectors_45_degrees_apart() -> None:
    vectors = np.array([trackpad_vector(d) for d in TRACKPAD_DIRECTIONS])
    assert len(vectors) == 8
    assert np.allclose(np.linalg.norm(vectors, axis=1), 1.0)
    angles = np.sort(np.degrees(np.arctan2(vectors[:, 1], vectors[:, 0])) % 360)
    assert np.allclose(np.diff(angles), 45.0)
    assert trackpad_vector("n").tolist() == [0.0, 1.0] and trackpad_vector("E").tolist() == [1.0, 0.0]


def test_trackpad_vectors_are_clipped_to_unit_length_and_none_is_zero() -> None:
    assert np.linalg.norm(trackpad_vector([1.0, 1.0])) == pytest.approx(1.0)
    assert trackpad_vector([0.3, -0.2]).tolist() == [0.3, -0.2]
    assert not np.any(trackpad_vector(None)) and not np.any(trackpad_vector(""))


@pytest.mark.parametrize("bad", [[np.nan, 0.0], [1.0, np.inf], [1.0, 2.0, 3.0], "up-left", ["a", "b"]])
def test_bad_trackpad_input_is_rejected(bad: object) -> None:
    with pytest.raises((CommandError, UnknownChoiceError)):
        trackpad_vector(bad)  # type: ignore[arg-type]


def test_context_normalises_and_freezes_its_inputs() -> None:
    ctx = CameraContext(0, Viewpoint(1.0, 0.0), TARGET.tolist(), GRIPPER, manual="SW", request=np.bool_(True))  # type: ignore[arg-type]
    assert isinstance(ctx.time, float) and ctx.request is True and ctx.has_manual_input
    assert ctx.trackpad == pytest.approx([-np.sqrt(0.5), -np.sqrt(0.5)])
    with pytest.raises(ValueError, match="read-only"):
        ctx.target[0] = 5.0
    assert not CameraContext(0.0, Viewpoint(1.0, 0.0), TARGET, GRIPPER).has_manual_input


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("time", float("nan"), "time"),
        ("time", True, "time"),
        ("view", (1.0, 0.0), "view"),
        ("target", [0.0, 0.0], "target"),
        ("gripper", [0.0, np.inf, 0.0], "gripper"),
        ("gripper_stationary", "yes", "gripper_stationary"),
        ("request", 1, "request"),
        ("state", {"camera": [0, 0, 0]}, "state"),
    ],
)
def test_bad_context_is_a_command_error(field: str, value: object, message: str) -> None:
    kwargs: dict[str, object] = {"time": 0.0, "view": Viewpoint(1.0, 0.0), "target": TARGET, "gripper": GRIPPER}
    kwargs[field] = value
    with pytest.raises(CommandError, match=message):
        CameraContext(**kwargs)  # type: ignore[arg-type]


def test_tick_validates_source_and_event() -> None:
    v = Viewpoint(1.0, 0.0)
    with pytest.raises(CommandError, match="source"):
        CameraTick(v, v.position(TARGET), TARGET, "robot")  # type: ignore[arg-type]
    with pytest.raises(UnknownChoiceError, match="camera event"):
        CameraTick(v, v.position(TARGET), TARGET, "auto", event="teleported")
    with pytest.raises(CommandError, match="position"):
        CameraTick(v, [0.0, 0.0, np.nan], TARGET)  # type: ignore[arg-type]


def test_a_trusted_context_is_built_unchecked_but_its_trackpad_is_still_scaled() -> None:
    ctx = CameraContext.trusted(0.5, Viewpoint(1.0, 0.0), TARGET, GRIPPER, True, np.array([3.0, 4.0]), False, None)
    assert ctx.trackpad.tolist() == [0.6, 0.8] and ctx.target is TARGET
    idle = CameraContext.trusted(0.5, Viewpoint(1.0, 0.0), TARGET, GRIPPER, False, None, False, None)
    assert not idle.has_manual_input and idle.trackpad.tolist() == [0.0, 0.0]


def test_a_trusted_tick_keeps_what_the_controller_made() -> None:
    v = Viewpoint(1.0, 0.0)
    tick = CameraTick.trusted(v, v.position(TARGET), TARGET, "auto", event="planned")
    assert (
        tick.view is v
        and tick.look_at is TARGET
        and (tick.source, tick.masked, tick.event) == ("auto", False, "planned")
    )
