"""The model that serves the station's predictions, and its weight swaps (paper Fig. 2b).

:class:`ServingModel` holds one predictor and its version. Every ``swap_every`` recorded
interactions a swap falls due: the serving model is replaced by a copy of the online
trainer's latest weights (loaded from its newest checkpoint, outside any lock, then swapped
in by one reference assignment), so predictions and the video never wait for it. When a swap
is due but the trainer has not yet written weights newer than the serving ones, the swap
waits for the next checkpoint.

Each session asks through a :class:`VersionedPredictor`, which remembers the version that
served its last prediction (the page shows it, the record's ``meta`` keeps it).
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from pathlib import Path

from telecam.checks import check_int
from telecam.data.state import ManipulationState
from telecam.errors import ConfigError
from telecam.geometry.reach import ViewReach
from telecam.model.api import Predictor, ScoredView

__all__ = ["Loader", "ServingModel", "VersionedPredictor", "load_predictor"]

log = logging.getLogger("telecam.lifecycle.serving")

Loader = Callable[[Path], tuple[Predictor, int]]
"""Loads a checkpoint folder: the predictor and its version."""
Latest = Callable[[], tuple[int, Path] | None]
"""The newest checkpoint of the trainer, ``(version, folder)``, or ``None``."""


class ServingModel:
    """The serving predictor, swapped for the trainer's latest weights every ``swap_every`` records."""

    def __init__(
        self,
        predictor: Predictor,
        version: int,
        *,
        swap_every: int = 5,
        latest: Latest | None = None,
        loader: Loader | None = None,
    ) -> None:
        if not isinstance(predictor, Predictor):
            raise ConfigError(f"serving model: expected a Predictor, got {type(predictor).__name__}")
        check_int("serving model: swap_every", swap_every, 1)
        self.swap_every = swap_every
        self._latest = latest
        self._loader = loader
        self._lock = threading.Lock()
        self._swap_lock = threading.Lock()
        self._predictor = predictor
        self._version = int(version)
        self._since_swap = 0
        self._due = False
        self.swaps = 0
        """How many swaps happened."""
        self.history: list[tuple[int, int]] = [(0, self._version)]
        """``(records so far, version)`` at the start and after each swap."""
        self._records = 0

    @property
    def version(self) -> int:
        """The version serving now."""
        return self._version

    @property
    def due(self) -> bool:
        """Whether a swap is waiting for newer weights."""
        return self._due

    def current(self) -> tuple[Predictor, int]:
        """The serving predictor and its version (one consistent pair)."""
        with self._lock:
            return self._predictor, self._version

    def recorded(self) -> None:
        """One interaction was recorded: count it; every ``swap_every``-th makes a swap due."""
        with self._lock:
            self._records += 1
            self._since_swap += 1
            if self._since_swap >= self.swap_every:
                self._since_swap = 0
                self._due = True

    def poll(self) -> int | None:
        """Do a due swap if the trainer has newer weights; returns the new version, else ``None``.

        Loading happens here (call it from a background thread), not under the lock that
        :meth:`current` takes.
        """
        if not self._due or self._latest is None or self._loader is None:
            return None
        with self._swap_lock:
            latest = self._latest()
            if latest is None or latest[0] <= self._version:
                return None
            folder = latest[1]
            try:
                predictor, loaded = self._loader(folder)
            except Exception as e:  # a half-written or broken checkpoint: keep serving, retry later
                log.warning("could not load checkpoint %s: %s", folder, e)
                return None
            with self._lock:
                self._predictor, self._version = predictor, int(loaded)
                self._due = False
                self.swaps += 1
                self.history.append((self._records, self._version))
                new = self._version
        log.info("serving model v%d after %d recorded interactions", new, self._records)
        return new


class VersionedPredictor:
    """A session's view of the :class:`ServingModel` (implements :class:`~telecam.model.api.Predictor`)."""

    def __init__(self, serving: ServingModel) -> None:
        self.serving = serving
        self.last_version: int | None = None
        """The version that served the last prediction (``None`` before the first)."""
        self.last: tuple[Predictor, ManipulationState] | None = None
        """The predictor that served the last prediction and the state it was asked about."""

    def predict(self, state: ManipulationState, top_k: int = 1, reach: ViewReach | None = None) -> list[ScoredView]:
        predictor, version = self.serving.current()
        # the keyword only with a reach: a served predictor of the paper's interface works without one
        views = predictor.predict(state, top_k) if reach is None else predictor.predict(state, top_k, reach=reach)
        self.last_version, self.last = version, (predictor, state)
        return views


def load_predictor(folder: Path, precision: str = "auto", device: str = "auto") -> tuple[Predictor, int]:
    """A checkpoint folder's predictor (``precision`` by the CPU's capability unless given; on
    the GPU where ``device`` says so) and its version: the station's :data:`Loader`."""
    from telecam.model.precision import resolve_device
    from telecam.model.predictor import ViewpointPredictor

    dev = "cpu" if precision == "int8" else str(resolve_device(device))
    predictor = ViewpointPredictor.load(folder, precision=precision, device=dev)
    return predictor, predictor.version
