"""Validation of every message from the page: junk is refused with a reason, never let through."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from telecam.station.protocol import (
    MAX_MESSAGE_BYTES,
    Ack,
    CameraInput,
    Control,
    FrameHeader,
    GripperInput,
    NextView,
    ProtocolError,
    Request,
    Reset,
    Toggle,
    pack_frame,
    parse_message,
    unpack_frame,
)


def test_valid_messages_parse_into_their_types() -> None:
    c = parse_message(json.dumps({"type": "control", "seq": 4, "gripper": {"hold": True, "move": [1, -0.5, 0],
                                  "yaw": 0.25}, "camera": {"hold": False, "dir": [0, 0]}}))  # fmt: skip
    assert c == Control(4, GripperInput(True, (1.0, -0.5, 0.0), 0.25), CameraInput(False, (0.0, 0.0)))
    assert parse_message('{"type": "control", "seq": 0}') == Control(0)
    assert parse_message('{"type": "toggle", "seq": 1}') == Toggle(1)
    assert parse_message('{"type": "request", "seq": 2}') == Request(2)
    assert parse_message('{"type": "next", "seq": 3}') == NextView(3)
    assert parse_message('{"type": "reset", "seq": 5, "task": "pick"}') == Reset(5, "pick", None)
    assert parse_message('{"type": "ack", "frame": 9}') == Ack(9)


JUNK = [
    ("", "not valid JSON"),
    ("garbage", "not valid JSON"),
    ("[1, 2]", "expected a JSON object"),
    ('{"seq": 1}', "unknown message type None"),
    ('{"type": "fly", "seq": 1}', "unknown message type 'fly'"),
    ('{"type": "toggle"}', "missing field 'seq'"),
    ('{"type": "toggle", "seq": true}', "expected an integer"),
    ('{"type": "toggle", "seq": -1}', "expected an integer"),
    ('{"type": "toggle", "seq": 1.5}', "expected an integer"),
    ('{"type": "toggle", "seq": 99999999999}', "expected an integer"),
    ('{"type": "toggle", "seq": 1, "x": 2}', "unknown field 'x'"),
    ('{"type": "control", "seq": 1, "gripper": {"hold": 1}}', "gripper.hold: expected true or false"),
    ('{"type": "control", "seq": 1, "gripper": {"move": [1, 0]}}', "expected a list of 3 numbers"),
    ('{"type": "control", "seq": 1, "gripper": {"move": [NaN, 0, 0]}}', "NaN is not a number"),
    ('{"type": "control", "seq": 1, "gripper": {"move": [Infinity, 0, 0]}}', "Infinity is not a number"),
    ('{"type": "control", "seq": 1, "gripper": {"move": [1e400, 0, 0]}}', "finite number"),
    ('{"type": "control", "seq": 1, "gripper": {"move": [1.01, 0, 0]}}', r"must be in \[-1, 1\]"),
    ('{"type": "control", "seq": 1, "gripper": {"move": ["1", 0, 0]}}', "finite number"),
    ('{"type": "control", "seq": 1, "gripper": {"yaw": [0]}}', "gripper.yaw: expected a finite number"),
    ('{"type": "control", "seq": 1, "gripper": {"fly": true}}', "unknown field 'fly'"),
    ('{"type": "control", "seq": 1, "gripper": [1, 2]}', "control.gripper: expected an object"),
    ('{"type": "control", "seq": 1, "camera": {"dir": [0, -2]}}', r"camera.dir\[1\]: must be in \[-1, 1\]"),
    ('{"type": "control", "seq": 1, "camera": {"dir": 5}}', "expected a list of 2 numbers"),
    ('{"type": "reset", "seq": 1, "task": 3}', "reset.task: expected a name"),
    ('{"type": "reset", "seq": 1, "mode": "' + "x" * 40 + '"}', "reset.mode: expected a name"),
    ('{"type": "ack"}', "missing field 'frame'"),
    ("[" * 5000 + "]" * 5000, "longer than"),
    ('{"type": "toggle", "seq": 1, "pad": "' + "x" * MAX_MESSAGE_BYTES + '"}', "longer than"),
]


@pytest.mark.parametrize(("text", "reason"), JUNK)
def test_junk_is_refused_with_a_reason(text, reason) -> None:
    with pytest.raises(ProtocolError, match=reason):
        parse_message(text)


def test_binary_messages_are_refused() -> None:
    with pytest.raises(ProtocolError, match="binary"):
        parse_message(b'{"type": "toggle", "seq": 1}')


def test_deep_nesting_is_refused_not_a_crash() -> None:
    with pytest.raises(ProtocolError):
        parse_message('{"type": "control", "seq": 1, "gripper": ' + "[" * 900 + "]" * 900 + "}")


NUMBER = st.integers(-3, 2**32) | st.floats(allow_nan=True, allow_infinity=True) | st.booleans()
LEAF = st.none() | NUMBER | st.text(max_size=4) | st.lists(NUMBER, max_size=4)
FIELDS = st.sampled_from(["type", "seq", "gripper", "camera", "move", "hold", "dir", "yaw", "frame", "task"])
VALUE = LEAF | st.dictionaries(FIELDS, LEAF, max_size=3)


@settings(max_examples=200, deadline=None)
@given(
    st.sampled_from(["control", "toggle", "request", "next", "reset", "ack", "other"]),
    st.dictionaries(FIELDS, VALUE, max_size=4),
)
def test_anything_either_parses_or_is_refused(kind, fields) -> None:
    text = json.dumps({"type": kind, **fields}, allow_nan=True)
    try:
        message = parse_message(text)
    except ProtocolError:
        return
    assert type(message).__name__ in {"Control", "Toggle", "Request", "NextView", "Reset", "Ack"}
    if isinstance(message, Control):  # what passes is in range
        assert all(-1.0 <= v <= 1.0 for v in (*message.gripper.move, message.gripper.yaw, *message.camera.dir))


def test_frames_round_trip_and_bad_frames_are_refused() -> None:
    data = pack_frame(FrameHeader(12, 34, True, 5.5), b"\xff\xd8jpeg")
    assert unpack_frame(data) == (FrameHeader(12, 34, True, 5.5), b"\xff\xd8jpeg")
    with pytest.raises(ProtocolError, match="shorter"):
        unpack_frame(b"TCF1")
    with pytest.raises(ProtocolError, match="magic"):
        unpack_frame(b"XXXX" + data[4:])
