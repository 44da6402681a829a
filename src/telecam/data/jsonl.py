"""Reading and writing telecam-sequence v1 JSON Lines files, with file:line errors."""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from telecam.data.record import ControlSequence
from telecam.errors import DataError

__all__ = ["ReadResult", "dumps", "iter_sequences", "read_sequences", "write_sequences"]


@dataclass
class ReadResult:
    """The valid sequences of a file and the errors of the records that were skipped."""

    sequences: list[ControlSequence] = field(default_factory=list)
    skipped: list[DataError] = field(default_factory=list)


def _parse_line(text: str, where: str) -> ControlSequence:
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        raise DataError(f"not valid JSON ({e.msg} at column {e.colno})", where=where) from None
    try:
        return ControlSequence.from_dict(obj)
    except DataError as e:
        raise e.at(where) from None


def iter_sequences(
    path: str | Path, *, skip_invalid: bool = False, skipped: list[DataError] | None = None
) -> Iterator[ControlSequence]:
    """Yield the records of ``path`` one at a time, validated.

    Blank lines are ignored. A bad record raises :class:`DataError` naming
    ``file:line`` and the field, unless ``skip_invalid``: then its error is
    appended to ``skipped`` and reading goes on. Duplicate ids are bad records.
    """
    path = Path(path)
    seen: set[str] = set()
    try:
        handle = path.open(encoding="utf-8")
    except OSError as e:
        raise DataError(f"cannot read: {e.strerror}", where=str(path)) from None
    with handle:
        for number, line in enumerate(handle, start=1):
            if not line.strip():
                continue
            where = f"{path}:{number}"
            try:
                seq = _parse_line(line, where)
                if seq.id in seen:
                    raise DataError(f"duplicate id {seq.id!r}", where=where, field="id")
            except DataError as e:
                if not skip_invalid:
                    raise
                if skipped is not None:
                    skipped.append(e)
                continue
            seen.add(seq.id)
            yield seq


def read_sequences(path: str | Path, *, skip_invalid: bool = False) -> ReadResult:
    """All valid records of ``path``; see :func:`iter_sequences`."""
    result = ReadResult()
    result.sequences = list(iter_sequences(path, skip_invalid=skip_invalid, skipped=result.skipped))
    return result


def dumps(seq: ControlSequence) -> str:
    """One record as one JSON line (no newline)."""
    return json.dumps(seq.to_dict(), separators=(",", ":"), allow_nan=False)


def write_sequences(path: str | Path, sequences: Iterable[ControlSequence]) -> int:
    """Write records to ``path`` (overwriting; written aside and renamed, so ``path`` is never
    half-written, and nothing is left behind when writing fails), one per line; returns how many."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n = 0
    tmp = path.with_name(path.name + ".tmp")
    try:
        with tmp.open("w", encoding="utf-8") as f:
            for seq in sequences:
                f.write(dumps(seq) + "\n")
                n += 1
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)  # a full disk leaves no half-written file behind
        raise
    return n
