"""The websocket protocol between the page and the station, and its validation.

**Page -> station**: text messages, one JSON object each (at most :data:`MAX_MESSAGE_BYTES`),
``"type"`` one of :data:`MESSAGE_TYPES`; each type is a typed model (pydantic dataclasses, a
union on ``type``): every field is checked for type, range and finiteness, unknown fields are
refused, and the first problem is said in one line that names the field. A message that fails is dropped with a logged
reason (:class:`ProtocolError`); it never reaches the simulation.

- ``control``: the held inputs, sent on every change (and repeated while anything is held):
  ``{"type": "control", "seq": 7, "gripper": {"hold": true, "move": [1, 0, 0], "yaw": 0},
  "camera": {"hold": false, "dir": [0, 0]}}``. ``move`` ``(right, up, back)`` in the viewing
  frame and ``yaw`` (counter-clockwise about gravity) are fractions of full speed in ``[-1, 1]``;
  ``dir`` ``(right, up)`` is the trackpad, in ``[-1, 1]``.
- ``toggle`` (open/close the gripper: the final action), ``request`` (ask the model for a
  view), ``next`` (the next alternative view), each with ``seq``.
- ``reset``: a new trial, optionally with another ``task`` and camera ``mode``.
- ``ack``: the page drew frame ``frame`` (the station keeps few frames in flight).

``seq`` numbers the page's inputs (integers, increasing); the station stamps each video frame
with the last one it applied, which is how the input-to-frame delay is measured.

**Station -> page**: binary messages are video frames, a :class:`FrameHeader`
(:data:`HEADER_BYTES` bytes, little-endian) followed by one JPEG; text messages are JSON objects
(``hello``, ``status``, ``prediction``, ``trial``, ``recorded``, ``model``, ``rejected``).
"""

from __future__ import annotations

import dataclasses
import json
import struct
from dataclasses import field
from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, Strict, TypeAdapter, ValidationError
from pydantic.dataclasses import dataclass

from telecam.errors import CommandError

__all__ = [
    "HEADER_BYTES",
    "MAX_MESSAGE_BYTES",
    "MESSAGE_TYPES",
    "Ack",
    "CameraInput",
    "Control",
    "FrameHeader",
    "GripperInput",
    "Message",
    "NextView",
    "ProtocolError",
    "Request",
    "Reset",
    "Toggle",
    "first_error",
    "pack_frame",
    "parse_message",
    "show_value",
    "unpack_frame",
]

MAX_MESSAGE_BYTES = 2048
"""Longest text message accepted from a page, bytes."""
MAX_SEQ = 2**31 - 1
"""Largest input sequence number (and frame number) on the wire."""
MESSAGE_TYPES = ("control", "toggle", "request", "next", "reset", "ack")


class ProtocolError(CommandError):
    """A message from the page is malformed; it is dropped (the session goes on)."""


def show_value(value: Any) -> str:
    """``value`` for a refusal's message: its ``repr``, cut to 40 characters."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


Seq = Annotated[int, Strict(), Field(ge=0, le=MAX_SEQ)]
"""An input sequence number or a frame number on the wire (an integer, never a boolean)."""
Unit = Annotated[float, Strict(), Field(ge=-1.0, le=1.0, allow_inf_nan=False)]
"""A finite fraction of full speed (or of the trackpad's reach) in ``[-1, 1]``."""
Flag = Annotated[bool, Strict()]
Name = Annotated[str, Strict(), Field(min_length=1, max_length=32)]
"""A task's or a camera mode's name (checked against the choices by the session)."""
_FORBID = ConfigDict(extra="forbid")


@dataclass(frozen=True, config=_FORBID)
class GripperInput:
    """The gripper controller: trigger ``hold``; ``move`` ``(right, up, back)`` and ``yaw`` in ``[-1, 1]``."""

    hold: Flag = False
    move: tuple[Unit, Unit, Unit] = (0.0, 0.0, 0.0)
    yaw: Unit = 0.0

    @property
    def moving(self) -> bool:
        """Whether any motion is asked for (whatever the trigger)."""
        return any(v != 0.0 for v in self.move) or self.yaw != 0.0


@dataclass(frozen=True, config=_FORBID)
class CameraInput:
    """The camera controller: trigger ``hold``; the trackpad ``dir`` ``(right, up)`` in ``[-1, 1]``."""

    hold: Flag = False
    dir: tuple[Unit, Unit] = (0.0, 0.0)

    @property
    def pushed(self) -> bool:
        """Whether the trackpad is pushed."""
        return any(v != 0.0 for v in self.dir)


@dataclass(frozen=True, config=_FORBID)
class Control:
    """The held inputs as of page input ``seq``."""

    seq: Seq
    gripper: GripperInput = field(default_factory=GripperInput)
    camera: CameraInput = field(default_factory=CameraInput)
    type: Literal["control"] = field(default="control", repr=False)


@dataclass(frozen=True, config=_FORBID)
class Toggle:
    """Open or close the gripper (the final action while it matters)."""

    seq: Seq
    type: Literal["toggle"] = field(default="toggle", repr=False)


@dataclass(frozen=True, config=_FORBID)
class Request:
    """Ask the model for a view (the camera trigger without the trackpad)."""

    seq: Seq
    type: Literal["request"] = field(default="request", repr=False)


@dataclass(frozen=True, config=_FORBID)
class NextView:
    """Fly to the next alternative view of the last request."""

    seq: Seq
    type: Literal["next"] = field(default="next", repr=False)


@dataclass(frozen=True, config=_FORBID)
class Reset:
    """Start a new trial, optionally of another ``task`` and camera ``mode`` (checked by the session)."""

    seq: Seq
    task: Name | None = None
    mode: Name | None = None
    type: Literal["reset"] = field(default="reset", repr=False)


@dataclass(frozen=True, config=_FORBID)
class Ack:
    """The page has drawn video frame ``frame``."""

    frame: Seq
    type: Literal["ack"] = field(default="ack", repr=False)


Message = Control | Toggle | Request | NextView | Reset | Ack
_MESSAGES: TypeAdapter[Message] = TypeAdapter(Annotated[Message, Field(discriminator="type")])
_PARTS: dict[str, type] = {"gripper": GripperInput, "camera": CameraInput}
_KINDS: dict[str, type] = {"control": Control, "toggle": Toggle, "request": Request, "next": NextView,
                           "reset": Reset, "ack": Ack}  # fmt: skip


def parse_message(data: str | bytes) -> Message:
    """Validate one text message from the page (the typed models above: a union on ``type``,
    no unknown fields, finite numbers in range); :class:`ProtocolError` says why it is refused.

    >>> parse_message('{"type": "toggle", "seq": 3}')
    Toggle(seq=3)
    >>> parse_message('{"type": "control", "seq": 1, "gripper": {"hold": true, "move": [2, 0, 0]}}')
    Traceback (most recent call last):
    ...
    telecam.station.protocol.ProtocolError: gripper.move[0]: must be in [-1, 1], got 2
    """
    if isinstance(data, bytes | bytearray):
        raise ProtocolError("expected a text message (JSON), got binary data")
    if not isinstance(data, str):
        raise ProtocolError(f"expected a text message, got {type(data).__name__}")
    if len(data.encode("utf-8", "replace")) > MAX_MESSAGE_BYTES:
        raise ProtocolError(f"message longer than {MAX_MESSAGE_BYTES} bytes")
    try:
        obj = json.loads(data, parse_constant=_no_constant)
    except (json.JSONDecodeError, RecursionError) as e:
        raise ProtocolError(f"not valid JSON ({getattr(e, 'msg', e)})") from None
    if not isinstance(obj, dict):
        raise ProtocolError(f"expected a JSON object, got {show_value(obj)}")
    kind = obj.get("type")
    if kind not in MESSAGE_TYPES:
        raise ProtocolError(f"unknown message type {show_value(kind)}; choose one of: {', '.join(MESSAGE_TYPES)}")
    try:
        return _MESSAGES.validate_python(obj)
    except ValidationError as e:
        raise ProtocolError(_reason(e)) from None
    except RecursionError:
        raise ProtocolError(f"{kind}: nested too deeply") from None


def _no_constant(name: str) -> Any:
    raise ProtocolError(f"not valid JSON ({name} is not a number)")


_ORDER = {"unexpected_keyword_argument": 0, "missing": 1}


def _precedence(error: Any) -> tuple[int, int, int, str]:
    """Which of several problems is named: an object's unknown fields (by name), then its missing
    ones, the outer object's before an inner one's; then the values, in the fields' order."""
    loc = error["loc"]
    rank = _ORDER.get(error["type"], 2)
    return (0 if rank < 2 else 1, len(loc) if rank < 2 else 0, rank, str(loc[-1]) if rank < 2 else "")


def first_error(error: ValidationError) -> Any:
    """The one of a pydantic ``error``'s problems that a one-line refusal names (by
    :func:`_precedence`; the study's requests name theirs the same way)."""
    return min(error.errors(include_url=False), key=_precedence)


def _reason(error: ValidationError) -> str:
    """The first of ``error``'s problems in one line: where (``control.seq``, ``gripper.move[0]``) and why."""
    first = first_error(error)
    loc, kind, value = first["loc"], first["type"], first["input"]
    names = [str(x) for x in loc if isinstance(x, str)]
    if kind == "unexpected_keyword_argument" or (kind == "missing" and not isinstance(loc[-1], int)):
        owner = ".".join(names[:-1])
        if kind == "missing":
            return f"{owner}: missing field {names[-1]!r}"
        fields = [f.name for f in dataclasses.fields(_PARTS.get(names[-2], _KINDS[names[0]])) if f.name != "type"]
        valid = fields if len(names) > 2 else ["type", *fields]
        return f"{owner}: unknown field {names[-1]!r}; valid: {', '.join(valid)}"
    leaf = names[-1]
    where = ".".join(names if len(names) < 3 else names[1:])
    if kind == "dataclass_type":
        return f"{where}: expected an object, got {show_value(value)}"
    if leaf in ("seq", "frame"):
        return f"{where}: expected an integer in [0, {MAX_SEQ}], got {show_value(value)}"
    if leaf == "hold":
        return f"{where}: expected true or false, got {show_value(value)}"
    if leaf in ("task", "mode"):
        return f"{where}: expected a name, got {show_value(value)}"
    if leaf in ("move", "dir") and (not isinstance(loc[-1], int) or kind == "missing"):
        n = 3 if leaf == "move" else 2
        return f"{where}: expected a list of {n} numbers in [-1, 1], got {show_value(value)}"
    at = where + (f"[{loc[-1]}]" if isinstance(loc[-1], int) else "")
    if kind in ("greater_than_equal", "less_than_equal"):
        return f"{at}: must be in [-1, 1], got {value!r}"
    return f"{at}: expected a finite number in [-1, 1], got {show_value(value)}"


# -- video frames --------------------------------------------------------------------------------
_HEADER = struct.Struct("<4sIIId")
HEADER_BYTES = _HEADER.size
"""Bytes of the frame header: magic ``b"TCF1"``, frame number, input seq, flags, time (ms)."""
MAGIC = b"TCF1"
FLAG_MASKED = 1
"""Flag bit: the frame is masked (black) while the camera moves (Study 1)."""


@dataclasses.dataclass(frozen=True)
class FrameHeader:
    """What precedes each JPEG: ``frame`` number (1, 2, ...), the last page input ``seq`` the
    frame reflects, ``masked``, and ``time_ms`` (the station's clock when the frame was rendered)."""

    frame: int
    seq: int
    masked: bool = False
    time_ms: float = 0.0


def pack_frame(header: FrameHeader, jpeg: bytes) -> bytes:
    """The binary websocket message of one frame.

    >>> data = pack_frame(FrameHeader(5, 2, False, 1.5), b"\\xff\\xd8")
    >>> unpack_frame(data)
    (FrameHeader(frame=5, seq=2, masked=False, time_ms=1.5), b'\\xff\\xd8')
    """
    flags = FLAG_MASKED if header.masked else 0
    return _HEADER.pack(MAGIC, header.frame & MAX_SEQ, header.seq & MAX_SEQ, flags, float(header.time_ms)) + jpeg


def unpack_frame(data: bytes) -> tuple[FrameHeader, bytes]:
    """The header and JPEG of a binary frame message; :class:`ProtocolError` if it is not one."""
    if len(data) < HEADER_BYTES:
        raise ProtocolError(f"frame: {len(data)} bytes is shorter than the {HEADER_BYTES}-byte header")
    magic, frame, seq, flags, time_ms = _HEADER.unpack_from(data)
    if magic != MAGIC:
        raise ProtocolError(f"frame: bad magic {magic!r}")
    return FrameHeader(frame, seq, bool(flags & FLAG_MASKED), time_ms), bytes(data[HEADER_BYTES:])
