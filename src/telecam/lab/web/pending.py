"""The study writes the database could not take yet (a full disk): kept, retried, said, never lost.

The study mode's answers, trials and completed steps are committed by
:class:`~telecam.lab.store.StudyStore`. One refused with an ``sqlite3.Error`` (``database or
disk is full``) becomes a :class:`StudyWrite`, kept by the station's own
:class:`~telecam.station.unsaved.Unsaved` (the records' mechanism: bounded, in order, the page
told "not saved yet" at once), retried every :data:`~telecam.station.unsaved.RETRY_S` seconds
by a :class:`Retrier` thread, and what is still refused at shutdown is written as JSON Lines
(one :meth:`StudyWrite.to_dict` a line) to ``DB.study-unsaved-DATE-PID.jsonl`` beside the
database (or in the user's cache). The step completes only once its write is stored, so the
participant's state stays at that step meanwhile.
"""

from __future__ import annotations

import json
import threading
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from telecam.errors import DataError
from telecam.station.unsaved import RETRY_S, Unsaved

if TYPE_CHECKING:
    from telecam.lab.store import StudyStore

__all__ = [
    "LABEL",
    "Restored",
    "Retrier",
    "StudyWrite",
    "read_writes",
    "restore",
    "store_write",
    "study_unsaved",
    "write_writes",
]

LABEL = "study-unsaved"
"""The fallback files' name part: ``DB.study-unsaved-DATE-PID.jsonl``."""
KINDS = ("trial", "answers", "complete")


@dataclass(frozen=True)
class StudyWrite:
    """One write of ``participant``'s step ``step``: ``kind`` ``"trial"`` (``data``: the trial's
    measures), ``"answers"`` (``data``: ``questionnaire``, ``condition``, ``answers``) or
    ``"complete"`` (a step with nothing to store); each completes the step.

    >>> StudyWrite("answers", "P07", 12, {"questionnaire": "tlx"}).describe()
    'answers of P07 at step 12'
    >>> StudyWrite("draft", "P07", 1)
    Traceback (most recent call last):
    ...
    telecam.errors.DataError: study write: kind must be one of trial, answers, complete, got 'draft'
    """

    kind: Literal["trial", "answers", "complete"]
    participant: str
    step: int
    data: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise DataError(f"study write: kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        if not isinstance(self.step, int) or self.step < 0:
            raise DataError(f"study write: step must be an integer >= 0, got {self.step!r}")

    def describe(self) -> str:
        return f"{'step' if self.kind == 'complete' else self.kind} of {self.participant} at step {self.step}"

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _plain(value: Any) -> Any:
    """numpy scalars as Python numbers (the measures come from numpy)."""
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"not JSON: {type(value).__name__}")


def write_writes(path: Path, writes: list[StudyWrite]) -> int:
    """Write ``writes`` to ``path`` as JSON Lines (one :meth:`StudyWrite.to_dict` a line); how many."""
    text = "".join(json.dumps(w.to_dict(), default=_plain, sort_keys=True) + "\n" for w in writes)
    Path(path).write_text(text)
    return len(writes)


def read_writes(path: Path) -> list[StudyWrite]:
    """The writes of a fallback file (:func:`write_writes`); a line that is not one is a
    :class:`~telecam.errors.DataError` naming the file and the line."""
    writes = []
    for n, line in enumerate(Path(path).read_text().splitlines(), 1):
        if not line.strip():
            continue
        where = f"{path}:{n}"
        try:
            d = json.loads(line)
            if not isinstance(d, dict) or set(d) != {"kind", "participant", "step", "data"}:
                raise DataError("a study write has exactly kind, participant, step and data", where=where)
            writes.append(StudyWrite(d["kind"], str(d["participant"]), d["step"], dict(d["data"])))
        except json.JSONDecodeError as e:
            raise DataError(f"not JSON ({e.msg})", where=where) from None
        except (TypeError, ValueError) as e:  # DataError is one: located at the line
            raise (e.at(where) if isinstance(e, DataError) else DataError(str(e), where=where)) from None
    return writes


def store_write(store: StudyStore, w: StudyWrite) -> None:
    """Store ``w`` in ``store`` and complete its step (the one way a study write is committed: the
    station's, and :func:`restore`'s). An answers write takes its condition from the step."""
    if w.kind == "trial":
        store.add_trial(w.participant, w.step, w.data)
    elif w.kind == "answers":
        q = str(w.data["questionnaire"])
        condition = None if q == "ranking" else store.plan(w.participant).step(w.step).condition
        store.add_answers(w.participant, w.step, q, condition, w.data["answers"])
    store.complete(w.participant, w.step)


@dataclass(frozen=True)
class Restored:
    """What :func:`restore` did: writes ``stored``, and ``already`` there (their step was complete)."""

    stored: int
    already: int


def restore(store: StudyStore, writes: list[StudyWrite]) -> Restored:
    """Enter a fallback file's ``writes`` into ``store`` in their order (``telecam study-restore``): a
    write whose step is already complete is skipped, any other must be its participant's current
    step (a :class:`~telecam.errors.DataError` otherwise, naming it; the writes before it stay stored)."""
    stored = already = 0
    for w in writes:
        if store.progress(w.participant) > w.step:
            already += 1
            continue
        try:
            store_write(store, w)
        except DataError as e:
            raise DataError(e.reason, where=w.describe(), field=e.field) from None
        stored += 1
    return Restored(stored, already)


def study_unsaved(db: Path) -> Unsaved[StudyWrite]:
    """The kept study writes of the database ``db``."""
    return Unsaved(db, what=StudyWrite.describe, write_file=write_writes, label=LABEL)


class Retrier:
    """A daemon thread that calls ``attempt()`` every :data:`RETRY_S` seconds once started, until
    :meth:`stop`; an exception in ``attempt`` is the caller's to handle (it ends nothing here)."""

    def __init__(self, attempt: Callable[[], object], name: str = "telecam-study-retry") -> None:
        self._attempt = attempt
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._lock = threading.Lock()

    def start(self) -> None:
        """Start the thread (once; later calls do nothing)."""
        with self._lock:
            if not self._thread.is_alive() and not self._stop.is_set():
                self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(5.0)

    def _loop(self) -> None:
        while not self._stop.wait(RETRY_S):
            self._attempt()
