"""Records the database could not take yet (a full disk, a locked or vanished file): kept, retried, never lost.

A record that :meth:`telecam.data.sqlite.SequenceStore.add` refuses with an
``sqlite3.OperationalError`` (``database or disk is full``, ``disk I/O error``, ...) is not the
record's fault: :class:`UnsavedRecords` keeps it in memory (at most :data:`MAX_UNSAVED`; past
that, the oldest go to the fallback file at once), the station retries them in order every
:data:`RETRY_S` seconds, and the page is told both times ("not saved yet", then "recorded").
What is still unsaved at shutdown is written to a JSONL file beside the database (or, if that
fails too, in the user's cache), whose path is logged and printed; ``telecam train --data FILE``
reads it, and so does anything that reads telecam-sequence v1.
"""

from __future__ import annotations

import logging
import os
import sqlite3
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from pathlib import Path
from typing import Any

from telecam.data.jsonl import write_sequences
from telecam.data.record import ControlSequence
from telecam.station.outbound import Error

__all__ = ["MAX_UNSAVED", "RETRY_S", "UnsavedRecords"]

log = logging.getLogger("telecam.station")

MAX_UNSAVED = 10_000
"""Records kept in memory while the database refuses them (a day of attempts is a few hundred)."""
RETRY_S = 1.0

Post = Callable[[dict[str, Any]], None]
"""Tells the page of the session that made a record (its outbox's ``post``)."""


class UnsavedRecords:
    """The records the store refused, oldest first, each with how to tell its page."""

    def __init__(self, db: Path) -> None:
        self.db = Path(db)
        self._items: deque[tuple[ControlSequence, Post | None]] = deque()
        self._lock = threading.Lock()
        self._last_try = 0.0
        self.spilled: list[Path] = []
        self.saved_late = 0

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)

    def keep(self, record: ControlSequence, post: Post | None, error: sqlite3.Error) -> None:
        """Keep ``record`` (refused with ``error``) and tell its page it is not saved yet."""
        with self._lock:
            self._items.append((record, post))
            overflow = [self._items.popleft() for _ in range(len(self._items) - MAX_UNSAVED)]
            waiting = len(self._items)
        log.error("record %s not saved yet (%s); %d waiting", record.id, error, waiting)
        if post is not None:
            post(Error(message=f"record {record.id} not saved yet ({error}); kept, retrying").dump())
        if overflow:
            self.spill([r for r, _ in overflow])

    def due(self, now: float | None = None) -> bool:
        """Whether a retry is due (there are records and :data:`RETRY_S` has passed)."""
        now = time.monotonic() if now is None else now
        if not len(self) or now - self._last_try < RETRY_S:
            return False
        self._last_try = now
        return True

    def retry(
        self, add: Callable[[ControlSequence], int], saved: Callable[[ControlSequence, int, Post | None], None]
    ) -> int:
        """Store the kept records in order with ``add`` until one is refused again; ``saved`` is
        called for each one stored (with its row). Returns how many were stored. Runs in the
        station's writer thread, like every other commit."""
        stored = 0
        while True:
            with self._lock:
                if not self._items:
                    return stored
                record, post = self._items[0]
            try:
                row = add(record)
            except sqlite3.Error:
                return stored
            except Exception as e:  # the record itself is refused (e.g. its id got stored meanwhile)
                with self._lock:
                    self._items.popleft()
                log.error("record %s dropped from the unsaved ones: %s", record.id, e)
                if post is not None:
                    post(Error(message=f"record {record.id} not stored: {e}").dump())
                continue
            with self._lock:
                self._items.popleft()
            stored += 1
            self.saved_late += 1
            log.warning("record %s saved after all (row %d)", record.id, row)
            saved(record, row, post)

    def spill(self, records: list[ControlSequence] | None = None) -> Path | None:
        """Write ``records`` (default: every kept one, which are then forgotten) to a fallback
        JSONL file beside the database, or in the user's cache if that fails; its path, or
        ``None`` if there was nothing to write."""
        if records is None:
            with self._lock:
                records = [r for r, _ in self._items]
                self._items.clear()
        if not records:
            return None
        name = f"{self.db.name}.unsaved-{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}.jsonl"
        cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "telecam"
        for folder in (self.db.parent, cache):
            path = folder / name
            try:
                folder.mkdir(parents=True, exist_ok=True)
                write_sequences(path, records)
            except (OSError, ValueError) as e:
                log.error("could not write the unsaved records to %s: %s", path, e)
                continue
            self.spilled.append(path)
            msg = f"telecam: {len(records)} record(s) the database did not take are in {path}"
            log.warning(msg)
            print(msg, file=sys.stderr)
            return path
        log.critical("%d record(s) could not be written anywhere: %s", len(records), [r.id for r in records])
        return None
