"""The records an export reads: a station database or a JSONL file, told apart by their bytes."""

from __future__ import annotations

from pathlib import Path

from telecam.data.jsonl import read_sequences
from telecam.data.record import ControlSequence
from telecam.data.sqlite import SequenceStore
from telecam.errors import DataError

__all__ = ["SQLITE_MAGIC", "load_records"]

SQLITE_MAGIC = b"SQLite format 3\x00"
"""The first 16 bytes of every SQLite file."""


def load_records(path: str | Path, *, skip_invalid: bool = False) -> list[ControlSequence]:
    """The validated records of ``path``: a station database (:mod:`telecam.data.sqlite`) or a
    JSONL file of telecam-sequence v1 records (``skip_invalid``: skip its bad lines). A missing or
    empty source is a :class:`DataError` naming the file."""
    path = Path(path)
    if not path.is_file():
        raise DataError("no such file", where=str(path))
    with path.open("rb") as f:
        head = f.read(len(SQLITE_MAGIC))
    if head == SQLITE_MAGIC:
        with SequenceStore(path, readonly=True) as store:
            seqs = store.sequences()
    else:
        seqs = read_sequences(path, skip_invalid=skip_invalid).sequences
    if not seqs:
        raise DataError("no records", where=str(path))
    return seqs
