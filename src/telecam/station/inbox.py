"""What other threads hand a session: the page's validated messages, a released page, new rules.

The websocket side and the study desk put things in (any thread); the session's own thread takes
them all at the start of its next step (:meth:`Inbox.take`), so a step sees one consistent batch.
"""

from __future__ import annotations

import threading
from collections import deque
from dataclasses import dataclass
from typing import Generic, TypeVar

from telecam.station.protocol import Message

__all__ = ["INBOX_LIMIT", "Batch", "Inbox"]

INBOX_LIMIT = 512
"""Messages kept for the next step at most (a flood is cut, oldest first)."""

R = TypeVar("R")


@dataclass(frozen=True)
class Batch(Generic[R]):
    """What one step takes: the ``messages`` in order, whether the page was ``released`` (its held
    inputs go, its inputs count from 0 again), and the ``rules`` assigned since (``None``: none)."""

    messages: tuple[Message, ...]
    released: bool
    rules: R | None


class Inbox(Generic[R]):
    """Thread-safe; ``R`` is the type of the rules handed over (:class:`~telecam.station.rules.TrialRules`)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._messages: deque[Message] = deque(maxlen=INBOX_LIMIT)
        self._released = False
        self._rules: R | None = None

    def submit(self, message: Message) -> None:
        """Queue a validated message for the next step."""
        with self._lock:
            self._messages.append(message)

    def release(self) -> None:
        """The page went away: drop its queued messages; the next step releases its held inputs."""
        with self._lock:
            self._messages.clear()
            self._released = True

    def assign(self, rules: R) -> None:
        """Run ``rules`` from the next step on (a later assignment replaces an earlier one)."""
        with self._lock:
            self._rules = rules

    def pending(self) -> R | None:
        """The rules assigned and not yet taken."""
        with self._lock:
            return self._rules

    def take_rules(self) -> R | None:
        """Take only the rules assigned (the session opens with them)."""
        with self._lock:
            rules, self._rules = self._rules, None
            return rules

    def take(self) -> Batch[R]:
        """Everything handed over since the last step, emptied."""
        with self._lock:
            batch = Batch(tuple(self._messages), self._released, self._rules)
            self._messages.clear()
            self._released, self._rules = False, None
            return batch
