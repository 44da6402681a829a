"""The study page's requests (``POST /study/api/...``) and their validation.

Each request body is one JSON object (at most :data:`MAX_BODY_BYTES`); every field is checked
for type and size and unknown fields are refused, as in :mod:`telecam.station.protocol`. A
request that fails raises :class:`~telecam.station.protocol.ProtocolError` (HTTP 400 with the
one-line reason); what the answers *mean* (an item answered 1..7, a ranking that is a
permutation) is checked after this, by :mod:`telecam.lab.questionnaires`.

- ``begin``: ``{"participant": "P07"}`` starts the participant's plan, or resumes it;
- ``submit``: ``{"participant": "P07", "step": 12}`` finishes step 12 (an intro, a tutorial, a
  break), with ``"answers": {"mental": 3, ...}`` for a questionnaire or the demographics, with
  ``"ranking": ["auto", "manual", ...]`` (best first) for the ranking.
"""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from telecam.lab.forms import TEXT_MAX_CHARS
from telecam.station.protocol import ProtocolError, check_fields, show_value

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
_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")


@dataclass(frozen=True)
class Begin:
    """Start (or resume) ``participant``'s plan."""

    participant: str


@dataclass(frozen=True)
class Submit:
    """Finish ``step`` of ``participant``'s plan, with ``answers`` (item key -> answer) or a
    ``ranking`` (best first) where the step asks for them."""

    participant: str
    step: int
    answers: Mapping[str, int | str | None] | None = None
    ranking: tuple[str, ...] | None = None


def _name(value: Any, what: str) -> str:
    if not isinstance(value, str) or not 0 < len(value) <= MAX_KEY or not _NAME.match(value):
        shown = show_value(value)
        raise ProtocolError(f"{what}: expected a name of 1-{MAX_KEY} characters A-Z a-z 0-9 _ . -, got {shown}")
    return value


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
    return _name(value, "participant")


def _answers(value: Any) -> dict[str, int | str | None]:
    if not isinstance(value, dict):
        raise ProtocolError(f"submit.answers: expected an object of item: answer, got {show_value(value)}")
    if len(value) > MAX_ANSWERS:
        raise ProtocolError(f"submit.answers: at most {MAX_ANSWERS} answers, got {len(value)}")
    out: dict[str, int | str | None] = {}
    for key, answer in value.items():
        _name(key, "submit.answers key")
        integer = isinstance(answer, int) and not isinstance(answer, bool) and abs(answer) < 2**31
        if answer is None or integer or (isinstance(answer, str) and len(answer) <= MAX_TEXT):
            out[key] = answer
        else:
            raise ProtocolError(f"submit.answers.{key}: expected an integer, a text of at most {MAX_TEXT} "
                                f"characters or null, got {show_value(answer)}")  # fmt: skip
    return out


def _ranking(value: Any) -> tuple[str, ...]:
    if not isinstance(value, list) or not 0 < len(value) <= 16:
        raise ProtocolError(f"submit.ranking: expected a list of 1-16 condition names, got {show_value(value)}")
    return tuple(_name(v, f"submit.ranking[{i}]") for i, v in enumerate(value))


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
    f = check_fields(_json_object("begin", body), "begin", ("participant",), ("participant",))
    return Begin(parse_participant_id(f["participant"]))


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
    f = check_fields(obj, "submit", ("participant", "step", "answers", "ranking"), ("participant", "step"))
    step = f["step"]
    if isinstance(step, bool) or not isinstance(step, int) or not 0 <= step <= MAX_STEP:
        raise ProtocolError(f"submit.step: expected an integer in [0, {MAX_STEP}], got {show_value(step)}")
    if "answers" in f and "ranking" in f:
        raise ProtocolError("submit: send answers or a ranking, not both")
    answers = _answers(f["answers"]) if "answers" in f else None
    ranking = _ranking(f["ranking"]) if "ranking" in f else None
    return Submit(parse_participant_id(f["participant"]), step, answers, ranking)


def _no_constant(name: str) -> Any:
    raise ProtocolError(f"not valid JSON ({name} is not a number)")
