"""The online trainer, supervised: started, watched, restarted with a back-off, stopped for sure.

:class:`OnlineTrainer` runs :func:`telecam.lifecycle.trainer.train_forever` in a spawned process.
The station's background thread calls :meth:`OnlineTrainer.supervise` a few times a second: a
trainer that died (a crash, an out-of-memory kill, a ``kill -9``) is logged with its exit code,
said to the pages, and started again after :data:`BACKOFF_S` (doubling up to
:data:`MAX_BACKOFF_S`); after :data:`MAX_DEATHS` deaths within :data:`DEATH_WINDOW_S` it is given
up, loudly. The process is told to stop by a file, not by a ``multiprocessing`` event: a process
killed while it held the event's lock would leave :meth:`OnlineTrainer.stop` waiting forever
(seen: the station then ignored SIGTERM). :meth:`stop` waits a few seconds, then terminates,
then kills: it returns within :data:`STOP_TIMEOUT_S` + 4 s whatever the child does.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import secrets
import time
from collections.abc import Callable
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from telecam.errors import ConfigError
from telecam.lifecycle.trainer import TrainerSettings, latest_checkpoint, next_version, train_forever

__all__ = ["BACKOFF_S", "DEATH_WINDOW_S", "MAX_BACKOFF_S", "MAX_DEATHS", "STOP_TIMEOUT_S", "OnlineTrainer"]

log = logging.getLogger("telecam.lifecycle.trainer")

BACKOFF_S = 2.0
"""Seconds before the first restart of a dead trainer; each further death doubles it."""
MAX_BACKOFF_S = 30.0
MAX_DEATHS = 5
"""Deaths within :data:`DEATH_WINDOW_S` after which the trainer is given up."""
DEATH_WINDOW_S = 600.0
STOP_TIMEOUT_S = 3.0
"""Seconds :meth:`OnlineTrainer.stop` waits for the process to finish its round before ending it."""


class OnlineTrainer:
    """Runs and supervises the trainer process of ``settings``; ``clock`` is monotonic seconds
    (tests pass a fake one)."""

    def __init__(self, settings: TrainerSettings, clock: Callable[[], float] = time.monotonic) -> None:
        self.settings = settings
        self._clock = clock
        self._ctx = mp.get_context("spawn")
        self._process: Any = None
        self._stop_file = Path(settings.out) / f".stop-{secrets.token_hex(4)}"
        self._stopping = False
        self._deaths: list[float] = []
        self._last_exit: int | None = None
        self._restart_at: float | None = None
        self.restarts = 0
        self.gave_up = False

    @property
    def alive(self) -> bool:
        return self._process is not None and self._process.is_alive()

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    def latest(self) -> tuple[int, Path] | None:
        """The newest checkpoint written so far (see :func:`~telecam.lifecycle.trainer.latest_checkpoint`)."""
        return latest_checkpoint(self.settings.out)

    def start(self) -> None:
        if self._process is not None:
            raise ConfigError("trainer: already started")
        self._spawn(self.settings)

    def _spawn(self, settings: TrainerSettings) -> None:
        Path(settings.out).mkdir(parents=True, exist_ok=True)
        self._stop_file.unlink(missing_ok=True)
        self._process = self._ctx.Process(
            target=train_forever, args=(settings, str(self._stop_file)), name="telecam-trainer", daemon=True
        )
        self._process.start()

    def supervise(self) -> str | None:
        """Look at the process once: what to tell the pages when it died, was restarted or was
        given up (else ``None``). Cheap; called by the station's background thread."""
        proc = self._process
        if proc is None or self._stopping or self.gave_up:
            return None
        now = self._clock()
        if self._restart_at is not None:
            if now < self._restart_at:
                return None
            self._restart_at = None
            latest = self.latest()
            first = next_version(self.settings.out, latest[0] if latest else self.settings.first_version - 1)
            self._spawn(replace(self.settings, first_version=first))
            self.restarts += 1
            log.warning("online trainer restarted (restart %d, pid %s)", self.restarts, self.pid)
            return f"online trainer restarted (restart {self.restarts})"
        if proc.is_alive():
            return None
        self._last_exit = proc.exitcode
        self._deaths = [t for t in self._deaths if now - t < DEATH_WINDOW_S] + [now]
        if len(self._deaths) >= MAX_DEATHS:
            self.gave_up = True
            msg = (f"online trainer died {len(self._deaths)} times in {DEATH_WINDOW_S / 60:.0f} min "
                   f"(last exit code {self._last_exit}); given up: online learning is off until a restart")  # fmt: skip
            log.error(msg)
            return msg
        wait = min(MAX_BACKOFF_S, BACKOFF_S * 2 ** (len(self._deaths) - 1))
        self._restart_at = now + wait
        msg = f"online trainer died (exit code {self._last_exit}); restarting in {wait:.0f} s"
        log.error(msg)
        return msg

    def stop(self, timeout: float = STOP_TIMEOUT_S) -> None:
        """Ask the process to stop after its round; terminate it after ``timeout`` seconds, kill it
        2 s later. Holds no lock the child could have left taken."""
        self._stopping = True
        proc = self._process
        if proc is None:
            return
        try:
            self._stop_file.touch()
        except OSError as e:  # a full or read-only disk: terminate it instead
            log.warning("trainer: could not write the stop file (%s); terminating it", e)
        proc.join(timeout)
        if proc.is_alive():
            proc.terminate()
            proc.join(2.0)
        if proc.is_alive():
            proc.kill()
            proc.join(2.0)
        self._stop_file.unlink(missing_ok=True)

    def status(self) -> dict[str, Any]:
        """JSON-ready: whether it runs, its pid and last exit code, restarts, whether it was given
        up, when it restarts next, the newest checkpoint's version, the settings."""
        latest = self.latest()
        proc = self._process
        exitcode = proc.exitcode if proc is not None and not proc.is_alive() else self._last_exit
        return {
            "running": self.alive,
            "pid": self.pid,
            "exitcode": exitcode,
            "restarts": self.restarts,
            "deaths": len(self._deaths),
            "gave_up": self.gave_up,
            "restart_in_s": None if self._restart_at is None else round(max(0.0, self._restart_at - self._clock()), 1),
            "latest_version": None if latest is None else latest[0],
            "settings": asdict(self.settings),
        }
