"""The running station: the database, the serving model, the online trainer and the sessions.

Records are committed by one writer thread (a commit waits for its fsync; the session threads
never do), in the order the attempts finished. After each commit the serving model counts
one recorded interaction, and a background thread does any swap that fell due (see
:mod:`telecam.lifecycle.serving`) and closes expired sessions.
"""

from __future__ import annotations

import logging
import secrets
import sqlite3
import threading
from concurrent.futures import ThreadPoolExecutor
from functools import partial
from pathlib import Path
from typing import Any

from telecam.data.record import ControlSequence
from telecam.data.sqlite import SequenceStore
from telecam.errors import TelecamError
from telecam.lifecycle.serving import ServingModel, load_predictor
from telecam.lifecycle.supervisor import OnlineTrainer
from telecam.lifecycle.trainer import TrainerSettings, latest_checkpoint, next_version
from telecam.model.api import Predictor
from telecam.model.config import ModelConfig
from telecam.robots.bridge import RobotBridge
from telecam.station.config import StationConfig
from telecam.station.extensions import Extension
from telecam.station.outbound import Error, ModelSwap, Recorded
from telecam.station.session import Session
from telecam.station.sessions import SessionHandle, SessionRegistry, new_handle
from telecam.station.streaming import Outbox, RateMeter
from telecam.station.unsaved import UnsavedRecords
from telecam.station.video import VideoStore

__all__ = ["Station"]

log = logging.getLogger("telecam.station")

POLL_S = 0.25
"""Seconds between the background thread's looks for due swaps."""
REAP_EVERY_S = 5.0
STOPPED = "the station stopped"
"""The log line :meth:`Station.stop` ends with (what a benchmark looks for: the shutdown was whole)."""


class Station:
    """See the module docstring. ``model_config``: the serving model's configuration (what the
    trainer trains); ``base_data``: JSONL records the trainer learns from besides the database;
    ``fixed_model``: the serving model never swaps (a study with people serves one model, as in
    the paper); ``robot``: the hardware bridge its sessions drive (``None``: the simulation; one
    session at a time, closed with the station). Parts served beside the station's own sessions
    join with :meth:`extend`."""

    def __init__(
        self,
        config: StationConfig,
        predictor: Predictor,
        version: int,
        *,
        model_config: ModelConfig | None = None,
        base_data: Path | None = None,
        model_dir: Path | None = None,
        fixed_model: bool = False,
        robot: RobotBridge | None = None,
    ) -> None:
        self.config = config
        self.robot = robot
        self.model_dir = model_dir
        self.run_id = secrets.token_hex(3)
        self.store = SequenceStore(config.db)
        self.unsaved = UnsavedRecords(config.db)
        out = config.checkpoint_dir
        self.serving = ServingModel(
            predictor,
            version,
            swap_every=config.swap_every,
            latest=None if fixed_model else partial(latest_checkpoint, out),
            loader=partial(load_predictor, precision=config.precision, device=config.device),
        )
        self.trainer: OnlineTrainer | None = None
        if config.train and model_config is not None:
            settings = TrainerSettings(
                db=str(config.db), out=str(out), model=model_config.to_json(),
                train={"epochs": config.train_epochs, "device": config.device},
                base_data=None if base_data is None else str(base_data), first_version=next_version(out, version),
            )  # fmt: skip
            self.trainer = OnlineTrainer(settings)
        self.registry = SessionRegistry(self._new_handle, max_sessions=config.max_sessions, ttl_s=config.session_ttl_s)
        self.extensions: list[Extension] = []
        self.videos: VideoStore | None = None
        if config.video:
            self.videos = VideoStore(config.video_dir, budget_bytes=int(config.video_budget_mb * 2**20),
                                     fps=config.fps, notify=self._tell_every_page)  # fmt: skip
        self.frames_sent = RateMeter()
        self.recorded_this_run = 0
        self._writer = ThreadPoolExecutor(max_workers=1, thread_name_prefix="telecam-db")
        self._stop = threading.Event()
        self._poke = threading.Event()
        self._poller = threading.Thread(target=self._poll, name="telecam-swap", daemon=True)
        self._sessions_made = 0
        self._started = False

    @classmethod
    def from_config(
        cls, config: StationConfig, *, say: Any = print, fixed_model: bool = False, robot: RobotBridge | None = None
    ) -> Station:
        """Load the serving model (``config.model``, or the default model, made on first use)."""
        from telecam.lifecycle.default_model import DEMONSTRATIONS_FILE, ensure_default_model

        base = config.train_data
        if config.model is None:
            folder = ensure_default_model(say=say)
            base = base if base is not None else folder / DEMONSTRATIONS_FILE
        else:
            folder = config.model
        predictor, version = load_predictor(folder, config.precision, config.device)
        mcfg = getattr(predictor, "config", None)
        return cls(config, predictor, version, model_config=mcfg, base_data=base, model_dir=folder,
                   fixed_model=fixed_model, robot=robot)  # fmt: skip

    def extend(self, part: Extension) -> None:
        """Run ``part`` with the station (see :mod:`telecam.station.extensions`; once, however often given)."""
        if part not in self.extensions:
            self.extensions.append(part)

    def registries(self) -> list[SessionRegistry]:
        """The station's sessions and those of its parts."""
        return [self.registry, *(p.registry for p in self.extensions if p.registry is not None)]

    # -- lifecycle ----------------------------------------------------------------------------------
    def start(self) -> None:
        if self._started:
            return
        self._started = True
        if self.trainer is not None:
            self.trainer.start()
        self._poller.start()

    def stop(self) -> None:
        self._stop.set()
        self._poke.set()
        self.registry.close_all()
        for part in self.extensions:
            part.close()  # its sessions end before the writer does: their last records are committed
        if self._poller.is_alive():
            self._poller.join(2.0)
        if self.trainer is not None:
            self.trainer.stop()
        if len(self.unsaved):
            self._writer.submit(self._retry_unsaved)  # a last try
        self._writer.shutdown(wait=True)
        self.unsaved.spill()  # what the database still refuses goes to a file beside it, never lost
        if self.videos is not None:
            self.videos.close()
        self.store.close()
        if self.robot is not None:
            self.robot.close()
        log.info("%s: %d records stored this run", STOPPED, self.recorded_this_run)

    # -- sessions ---------------------------------------------------------------------------------------
    def _new_handle(self, sid: str) -> SessionHandle:
        self._sessions_made += 1

        def build(outbox: Outbox, seed: int) -> Session:
            video = None if self.videos is None else self.videos.recorder()
            return Session(sid, self.config, self.serving, record=lambda r: self.record(r, outbox), post=outbox.post,
                           run_id=self.run_id, seed=seed, robot=self.robot, video=video)  # fmt: skip

        return new_handle(self.config, build, self._sessions_made)

    # -- records ------------------------------------------------------------------------------------------
    def record(self, record: ControlSequence, outbox: Outbox | None = None) -> None:
        """Commit ``record`` (in the writer thread); the page hears back through ``outbox``."""
        self._writer.submit(self._commit, record, outbox)

    def _commit(self, record: ControlSequence, outbox: Outbox | None) -> None:
        post = None if outbox is None else (lambda m: outbox.post(m, None))
        if len(self.unsaved):  # keep the order: behind the ones still waiting, told why they wait
            self.unsaved.keep(record, post, self.unsaved.last_error or sqlite3.OperationalError("waiting"))
            return
        try:
            row = self.store.add(record)
        except sqlite3.Error as e:  # a full disk, a locked or vanished file: not the record's fault
            self.unsaved.keep(record, post, e)
            return
        except TelecamError as e:
            log.error("record %s not stored: %s", record.id, e)
            if self.videos is not None and "video" in record.meta:
                self.videos.discard(record.meta["video"])  # no video without its record
            if outbox is not None:
                outbox.post(Error(message=f"record not stored: {e}").dump(), None)
            return
        except Exception:
            log.exception("record %s not stored", record.id)
            return
        self._saved(record, row, post)

    def _saved(self, record: ControlSequence, row: int, post: Any, late: bool = False) -> None:
        self.recorded_this_run += 1
        self.serving.recorded()
        self._poke.set()
        if post is not None:
            post(Recorded(id=record.id, row=row, total=self.store.count(), late=late).dump())

    def _retry_unsaved(self) -> None:
        """In the writer thread: store the kept records, oldest first, while the store takes them."""
        self.unsaved.retry(self.store.add, lambda r, row, post: self._saved(r, row, post, late=True))

    def _tell_every_page(self, text: str) -> None:
        for registry in self.registries():
            for h in registry.handles():
                h.outbox.post(Error(message=text).dump(), None)

    def _poll(self) -> None:
        waited = 0.0
        while not self._stop.is_set():
            self._poke.wait(POLL_S)
            self._poke.clear()
            waited += POLL_S
            try:
                version = self.serving.poll()
            except Exception:
                log.exception("model swap failed")
                version = None
            if version is not None:
                for h in self.registry.handles():
                    h.outbox.post(ModelSwap(version=version, swaps=self.serving.swaps).dump(), None)
            if self.unsaved.due():
                self._writer.submit(self._retry_unsaved)
            said = self.trainer.supervise() if self.trainer is not None else None
            if said is not None:  # the trainer died, was restarted or given up: every page hears it
                for h in self.registry.handles():
                    h.outbox.post(Error(message=said).dump(), None)
            if waited >= REAP_EVERY_S:
                waited = 0.0
                for registry in self.registries():
                    registry.reap()

    # -- monitoring ------------------------------------------------------------------------------------------
    def stats(self) -> dict[str, Any]:
        """``GET /api/stats``: ``frames_sent``, ``fps``, ``sequences_recorded``, ``model_version`` and more."""
        sessions = []
        for h in [h for registry in self.registries() for h in registry.handles()]:
            s, r = h.session, h.runner
            sessions.append({
                "id": h.id[:8], "attached": h.connection is not None, "task": s.task, "mode": s.mode,
                "trial": s.trial, "frames_sent": h.sent.total, "fps": round(h.sent.rate(), 2),
                "frames_produced": r.produced.total, "produced_fps": round(r.produced.rate(), 2),
                "frames_dropped": h.frames.dropped, "recorded": s.recorded, "rejected": s.rejected,
                "timing_ms": {k: round(v, 2) for k, v in r.timing_ms.items()},
            })  # fmt: skip
        return {
            "frames_sent": self.frames_sent.total,
            "fps": round(self.frames_sent.rate(), 2),
            "sequences_recorded": self.store.count(),
            "recorded_this_run": self.recorded_this_run,
            "unsaved": len(self.unsaved),
            "saved_late": self.unsaved.saved_late,
            "unsaved_files": [str(p) for p in self.unsaved.spilled],
            "video": None
            if self.videos is None
            else {
                "folder": str(self.videos.folder),
                "bytes": self.videos.used,
                "budget_bytes": self.videos.budget_bytes,
                "written": self.videos.written,
                "stopped": self.videos.stopped,
            },
            "model_version": self.serving.version,
            "model_swaps": self.serving.swaps,
            "swap_every": self.serving.swap_every,
            "swap_due": self.serving.due,
            "trainer": None if self.trainer is None else self.trainer.status(),
            "sessions": sessions,
            "width": self.config.width,
            "height": self.config.height,
            "target_fps": self.config.fps,
        }
