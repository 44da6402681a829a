"""The study page's requests (``POST /study/api/...``) and their validation.

Each request body is one JSON object (at most :data:`MAX_BODY_BYTES`), a typed model
(:class:`Begin`, :class:`Submit`: pydantic dataclasses); every field is checked for type and size
and unknown fields are refused, as in :mod:`telecam.station.protocol`. A
request that fails raises :class:`~telecam.station.protocol.ProtocolError` (HTTP 400 with the
one-line reason); what the answers *mean* (an item answered 1..7, a ranking that is a
permutation) is checked after this, by :mod:`telecam.lab.questionnaires`.

- ``begin``: ``{"participant": "P07"}`` starts the participant's plan, or resumes it;
- ``submit``: ``{"participant": "P07", "step": 12}`` finishes step 12 (an intro, a tutorial, a
  break), with ``"answers": {"mental": 3, ...}`` for a questionnaire or the demographics, with
  ``"ranking": ["auto", "manual", ...]`` (best first) for the ranking.
"""

from __future__ import annotations

import dataclasses
import json
import re
from typing import Annotated, Any

from pydantic import ConfigDict, Field, Strict, StringConstraints, TypeAdapter, ValidationError
from pydantic.dataclasses import dataclass

from telecam.lab.forms import TEXT_MAX_CHARS
from telecam.station.protocol import ProtocolError, first_error, show_value

__all__ = [
    "MAX_ANSWERS",
    "MAX_BODY_BYTES",
    "MAX_STEP",
    "Begin",
    "Submit",
    "parse_begin",
    "parse_participant_id",
    "parse_submit",
]

MAX_BODY_BYTES = 8192
"""Longest request body accepted, bytes."""
MAX_STEP = 100_000
"""Largest step index on the wire."""
MAX_ANSWERS = 64
"""Most answers in one submission."""
MAX_TEXT = TEXT_MAX_CHARS
"""Longest text answer, characters (a form's text field's: :data:`telecam.lab.forms.TEXT_MAX_CHARS`)."""
MAX_KEY = 40
"""Longest item key, participant ID or condition name, characters."""
_NAME = r"^[A-Za-z0-9_.-]+$"
Key = Annotated[str, Strict(), StringConstraints(min_length=1, max_length=MAX_KEY, pattern=_NAME)]
"""An item key, a participant ID or a condition name on the wire."""
Answer = (
    Annotated[int, Strict(), Field(gt=-(2**31), lt=2**31)] | Annotated[str, Strict(), Field(max_length=MAX_TEXT)] | None
)
"""One answer: an integer (a scale's point, an age), a text, or ``None`` (not answered)."""
_FORBID = ConfigDict(extra="forbid")


@dataclass(frozen=True, config=_FORBID)
class Begin:
    """Start (or resume) ``participant``'s plan."""

    participant: Key


@dataclass(frozen=True, config=_FORBID)
class Submit:
    """Finish ``step`` of ``participant``'s plan, with ``answers`` (item key -> answer) or a
    ``ranking`` (best first) where the step asks for them."""

    participant: Key
    step: Annotated[int, Strict(), Field(ge=0, le=MAX_STEP)]
    answers: Annotated[dict[Key, Answer], Field(max_length=MAX_ANSWERS)] | None = None
    ranking: Annotated[tuple[Key, ...], Field(min_length=1, max_length=16)] | None = None


_BEGIN: TypeAdapter[Begin] = TypeAdapter(Begin)
_SUBMIT: TypeAdapter[Submit] = TypeAdapter(Submit)


def _name_error(what: str, value: Any) -> str:
    return f"{what}: expected a name of 1-{MAX_KEY} characters A-Z a-z 0-9 _ . -, got {show_value(value)}"


def _reason(kind: str, error: ValidationError) -> str:
    """The first of ``error``'s problems in one line: where (``submit.answers.mental``) and why."""
    first = first_error(error)
    loc, why, value = first["loc"], first["type"], first["input"]
    name = str(loc[0]) if loc else ""
    if why == "missing":
        return f"{kind}: missing field {name!r}"
    if why == "unexpected_keyword_argument":
        valid = [f.name for f in dataclasses.fields(Begin if kind == "begin" else Submit)]
        return f"{kind}: unknown field {name!r}; valid: {', '.join(valid)}"
    if name == "participant":
        return _name_error("participant", value)
    if name == "step":
        return f"submit.step: expected an integer in [0, {MAX_STEP}], got {show_value(value)}"
    if name == "answers" and len(loc) == 1:
        if why == "too_long":
            return f"submit.answers: at most {MAX_ANSWERS} answers, got {len(value)}"
        return f"submit.answers: expected an object of item: answer, got {show_value(value)}"
    if name == "answers" and loc[-1] == "[key]":
        return _name_error("submit.answers key", value)
    if name == "answers":
        return (f"submit.answers.{loc[1]}: expected an integer, a text of at most {MAX_TEXT} characters or null, "
                f"got {show_value(value)}")  # fmt: skip
    if name == "ranking" and len(loc) > 1:
        return _name_error(f"submit.ranking[{loc[1]}]", value)
    return f"submit.ranking: expected a list of 1-16 condition names, got {show_value(value)}"


def parse_participant_id(value: Any) -> str:
    """A participant ID as the wire carries it (its form is checked by the plan).

    >>> parse_participant_id("P07")
    'P07'
    >>> parse_participant_id("../etc")
    Traceback (most recent call last):
    ...
    telecam.station.protocol.ProtocolError: participant: expected a name of 1-40 characters A-Z a-z 0-9 _ . -, \
got '../etc'
    """
    if not isinstance(value, str) or not 0 < len(value) <= MAX_KEY or not re.match(_NAME, value):
        raise ProtocolError(_name_error("participant", value))
    return value


def _json_object(kind: str, body: bytes | str) -> Any:
    data = body.encode("utf-8", "replace") if isinstance(body, str) else bytes(body)
    if len(data) > MAX_BODY_BYTES:
        raise ProtocolError(f"{kind}: body longer than {MAX_BODY_BYTES} bytes")
    try:
        return json.loads(data.decode("utf-8"), parse_constant=_no_constant)
    except UnicodeDecodeError:
        raise ProtocolError(f"{kind}: the body is not UTF-8 text") from None
    except (json.JSONDecodeError, RecursionError) as e:
        raise ProtocolError(f"{kind}: not valid JSON ({getattr(e, 'msg', e)})") from None


def parse_begin(body: bytes | str) -> Begin:
    """Validate the body of a ``begin`` request.

    >>> parse_begin('{"participant": "P07"}')
    Begin(participant='P07')
    """
    return _validate("begin", _BEGIN, _json_object("begin", body))


def parse_submit(body: bytes | str) -> Submit:
    """Validate the body of a ``submit`` request.

    >>> parse_submit('{"participant": "P07", "step": 3, "answers": {"mental": 2}}')
    Submit(participant='P07', step=3, answers={'mental': 2}, ranking=None)
    >>> parse_submit('{"participant": "P07", "step": 3, "answers": {"mental": 2.5}}')
    Traceback (most recent call last):
    ...
    telecam.station.protocol.ProtocolError: submit.answers.mental: expected an integer, a text of at most 200 \
characters or null, got 2.5
    """
    obj = _json_object("submit", body)
    if isinstance(obj, dict):
        if "answers" in obj and "ranking" in obj:
            raise ProtocolError("submit: send answers or a ranking, not both")
        for name in ("answers", "ranking"):  # given, they are given as something (null is no answer)
            if name in obj and obj[name] is None:
                what = "an object of item: answer" if name == "answers" else "a list of 1-16 condition names"
                raise ProtocolError(f"submit.{name}: expected {what}, got None")
    return _validate("submit", _SUBMIT, obj)


def _validate(kind: str, adapter: TypeAdapter[Any], obj: Any) -> Any:
    if not isinstance(obj, dict):
        raise ProtocolError(f"{kind}: expected an object, got {show_value(obj)}")
    try:
        return adapter.validate_python(obj)
    except ValidationError as e:
        raise ProtocolError(_reason(kind, e)) from None


def _no_constant(name: str) -> Any:
    raise ProtocolError(f"not valid JSON ({name} is not a number)")
