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
from typing import Any, Generic, TypeVar

from telecam.data.jsonl import write_sequences
from telecam.data.record import ControlSequence
from telecam.station.outbound import Error

__all__ = ["MAX_UNSAVED", "RETRY_S", "Unsaved", "UnsavedRecords", "fallback_files"]

log = logging.getLogger("telecam.station")

MAX_UNSAVED = 10_000
"""Records kept in memory while the database refuses them (a day of attempts is a few hundred)."""
RETRY_S = 1.0


def _folders(db: Path) -> tuple[Path, Path]:
    """Where the fallback files of database ``db`` go: beside it, else in the user's cache."""
    return db.parent, Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "telecam"


def _name(db: Path, pid: int, stamp: str, label: str = "unsaved") -> str:
    return f"{db.name}.{label}-{stamp}-{pid}.jsonl"


def fallback_files(db: str | Path, pid: int, label: str = "unsaved") -> list[Path]:
    """The fallback files that process ``pid`` wrote for the database ``db`` (``label``: of
    :class:`UnsavedRecords`, or of another :class:`Unsaved`), in either folder."""
    db = Path(db)
    return sorted(p for folder in _folders(db) for p in folder.glob(_name(db, pid, "*", label)))


Post = Callable[[dict[str, Any]], None]
"""Tells the page of the session that made an item (its outbox's ``post``)."""
T = TypeVar("T")
R = TypeVar("R")


class Unsaved(Generic[T]):
    """The writes the database refused (items of type ``T``), oldest first, each with how to tell
    its page. ``what(item)`` names an item in the messages (``"record r1"``); ``write_file(path,
    items)`` writes the fallback file, whose name has ``label``. See the module docstring."""

    def __init__(
        self, db: Path, *, what: Callable[[T], str], write_file: Callable[[Path, list[T]], object], label: str
    ) -> None:
        self.db = Path(db)
        self.what, self.write_file, self.label = what, write_file, label
        self._items: deque[tuple[T, Post | None]] = deque()
        self._lock = threading.Lock()
        self._last_try = 0.0
        self.spilled: list[Path] = []
        self._spills = 0
        self.saved_late = 0
        self.last_error: sqlite3.Error | None = None
        """The database's last refusal (what the items queued behind it are told too)."""

    def __len__(self) -> int:
        with self._lock:
            return len(self._items)

    def keep(self, item: T, post: Post | None, error: sqlite3.Error) -> None:
        """Keep ``item`` (refused with ``error``) and tell its page it is not saved yet."""
        self.last_error = error
        with self._lock:
            self._items.append((item, post))
            overflow = [self._items.popleft() for _ in range(len(self._items) - MAX_UNSAVED)]
            waiting = len(self._items)
        what = self.what(item)
        log.error("%s not saved yet (%s); %d waiting", what, error, waiting)
        if post is not None:
            post(Error(message=f"{what} not saved yet ({error}); kept, retrying").dump())
        if overflow:
            self.spill([r for r, _ in overflow])

    def discard(self, stale: Callable[[T], bool]) -> int:
        """Forget the kept items for which ``stale(item)`` (a newer write replaces them); how many."""
        with self._lock:
            kept = [(i, p) for i, p in self._items if not stale(i)]
            dropped = len(self._items) - len(kept)
            self._items = deque(kept)
        return dropped

    def due(self, now: float | None = None) -> bool:
        """Whether a retry is due (there are items and :data:`RETRY_S` has passed)."""
        now = time.monotonic() if now is None else now
        if not len(self) or now - self._last_try < RETRY_S:
            return False
        self._last_try = now
        return True

    def retry(self, write: Callable[[T], R], saved: Callable[[T, R, Post | None], None]) -> int:
        """Store the kept items in order with ``write`` until one is refused again (an
        ``sqlite3.Error``); ``saved`` is called for each one stored (with what ``write`` returned).
        An item refused for another reason (its data conflicts with what is stored now) is
        dropped, logged and said to its page. Returns how many were stored. Run by one thread at
        a time (the station's writer thread, for records)."""
        stored = 0
        while True:
            with self._lock:
                if not self._items:
                    return stored
                item, post = self._items[0]
            try:
                result = write(item)
            except sqlite3.Error:
                return stored
            except Exception as e:  # the item itself is refused (e.g. its id got stored meanwhile)
                with self._lock:
                    self._items.popleft()
                log.error("%s dropped from the unsaved ones: %s", self.what(item), e)
                if post is not None:
                    post(Error(message=f"{self.what(item)} not stored: {e}").dump())
                continue
            with self._lock:
                self._items.popleft()
            stored += 1
            self.saved_late += 1
            log.warning("%s saved after all", self.what(item))
            saved(item, result, post)

    def spill(self, items: list[T] | None = None) -> Path | None:
        """Write ``items`` (default: every kept one, which are then forgotten) to a fallback
        JSONL file beside the database, or in the user's cache if that fails; its path, or
        ``None`` if there was nothing to write."""
        if items is None:
            with self._lock:
                items = [r for r, _ in self._items]
                self._items.clear()
        if not items:
            return None
        self._spills += 1  # a second spill within the same second must not overwrite the first
        name = _name(self.db, os.getpid(), f"{time.strftime('%Y%m%d-%H%M%S')}.{self._spills}", self.label)
        for folder in _folders(self.db):
            path = folder / name
            try:
                folder.mkdir(parents=True, exist_ok=True)
                self.write_file(path, items)
            except (OSError, ValueError) as e:
                log.error("could not write the unsaved items to %s: %s", path, e)
                continue
            self.spilled.append(path)
            msg = f"telecam: {len(items)} item(s) the database did not take are in {path}"
            log.warning(msg)
            print(msg, file=sys.stderr)
            return path
        log.critical("%d item(s) could not be written anywhere: %s", len(items), [self.what(r) for r in items])
        return None


class UnsavedRecords(Unsaved[ControlSequence]):
    """The station's records the store refused (fallback files of telecam-sequence v1)."""

    def __init__(self, db: Path) -> None:
        super().__init__(db, what=lambda r: f"record {r.id}", write_file=write_sequences, label="unsaved")
