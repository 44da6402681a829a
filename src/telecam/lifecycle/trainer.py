"""The online trainer (paper Fig. 2b): a background process that learns from the growing database.

:class:`telecam.lifecycle.supervisor.OnlineTrainer` starts :func:`train_forever` in a *spawned* process (its own
interpreter: no state shared with the server but the database file and the checkpoint
folder). Every thread of the process runs at nice 19 under Linux's ``SCHED_IDLE`` policy (CPU
time nobody else wants), on one torch thread, so the video stream keeps its CPU.

Whenever the database holds records it has not trained on, it trains a model of the serving
model's configuration on the base records (e.g. the default model's simulated demonstrations)
plus every database record, through
:func:`telecam.training.layouts.fit` (with the requests along the flights, the input layout
chosen on the operator's own records once they are enough to choose on, then kept while each
round warm-starts from the last, and model selection where the training settings ask for it), and
writes a checkpoint ``v0001``, ``v0002``, ...
into its folder, then points ``latest.json`` at it. Both steps are atomic (write aside, then
rename), so a reader never sees half a checkpoint.
"""

from __future__ import annotations

import json
import logging
import multiprocessing as mp
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from telecam.errors import ConfigError

__all__ = ["LATEST_FILE", "TrainerSettings", "latest_checkpoint", "next_version", "train_forever"]

LATEST_FILE = "latest.json"
log = logging.getLogger("telecam.lifecycle.trainer")


@dataclass(frozen=True)
class TrainerSettings:
    """What the trainer process needs (plain data: it crosses a process boundary).

        ``db``: the station's SQLite file. ``out``: the checkpoint folder. ``model``: the
        :class:`~telecam.model.config.ModelConfig` as JSON (the serving model's). ``train``: the
        :class:`~telecam.training.config.TrainConfig` fields. ``base_data``: a JSONL file of records
        trained on besides the database (``None``: the database only). ``first_version``: the
        version of the first checkpoint (later ones count up). ``poll_s``: seconds between looks at
        the database. ``nice``: the least niceness of the process's threads; ``idle``: Linux's
    ``SCHED_IDLE`` policy for them too. ``threads``: torch threads.
    """

    db: str
    out: str
    model: dict[str, Any]
    train: dict[str, Any] = field(default_factory=dict)
    base_data: str | None = None
    first_version: int = 1
    poll_s: float = 0.5
    nice: int = 19
    threads: int = 1
    idle: bool = True

    def __post_init__(self) -> None:
        if self.first_version < 1:
            raise ConfigError(f"trainer: first_version must be >= 1, got {self.first_version}")
        if not self.poll_s > 0 or self.threads < 1 or self.nice < 0:
            raise ConfigError(
                f"trainer: need poll_s > 0, threads >= 1, nice >= 0; got {self.poll_s}, {self.threads}, {self.nice}"
            )


def latest_checkpoint(out: str | Path) -> tuple[int, Path] | None:
    """The trainer's newest checkpoint in ``out`` as ``(version, folder)``, or ``None``.

    >>> import tempfile
    >>> latest_checkpoint(tempfile.mkdtemp()) is None
    True
    """
    path = Path(out) / LATEST_FILE
    try:
        doc = json.loads(path.read_text())
        version, folder = int(doc["version"]), Path(out) / str(doc["folder"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return (version, folder) if folder.is_dir() else None


def _write_json(path: Path, doc: dict[str, Any]) -> None:
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(doc, indent=2) + "\n")
    os.replace(tmp, path)


def _lower_priority(nice: int, idle_policy: bool = True) -> None:
    """Give every thread of this process a niceness of at least ``nice`` and, where the system
    has it and ``idle_policy``, the ``SCHED_IDLE`` policy (run only on CPU time nobody else wants)."""
    tasks = Path("/proc/self/task")
    tids = [int(t.name) for t in tasks.iterdir()] if tasks.is_dir() else [0]
    idle = getattr(os, "SCHED_IDLE", None) if idle_policy else None
    for tid in tids:
        try:
            if os.getpriority(os.PRIO_PROCESS, tid) < nice:
                os.setpriority(os.PRIO_PROCESS, tid, nice)
            if idle is not None:
                os.sched_setscheduler(tid, idle, os.sched_param(0))
        except OSError:  # the thread ended meanwhile
            pass


def _stopping(stop_file: Path, parent: Any) -> bool:
    return stop_file.exists() or (parent is not None and not parent.is_alive())


def _wait(stop_file: Path, parent: Any, seconds: float) -> None:
    """Sleep ``seconds``, in steps of at most 0.2 s, unless asked to stop."""
    end = time.monotonic() + seconds
    while not _stopping(stop_file, parent) and time.monotonic() < end:
        time.sleep(min(0.2, max(0.0, end - time.monotonic())))


def train_forever(settings: TrainerSettings, stop_file: str) -> None:
    """The trainer process's body: train a new checkpoint whenever the database grew; until the
    file ``stop_file`` exists (a file, not a shared lock: a process killed at any moment leaves
    nothing its parent could wait on).

    Also stops when the parent process is gone (so a ``kill -9`` of the server leaves no orphan).
    """
    # Cap the threads before torch starts its pools (they read these once), and lower the
    # priority of every thread (on Linux niceness is per thread; new threads inherit it).
    _lower_priority(settings.nice, settings.idle)
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = str(settings.threads)
    import numpy as np
    import torch

    from telecam.data.jsonl import read_sequences
    from telecam.data.sqlite import SequenceStore
    from telecam.model.checkpoint import save_checkpoint
    from telecam.model.config import ModelConfig
    from telecam.training.config import TrainConfig
    from telecam.training.layouts import LayoutChoice, fit

    torch.set_num_threads(settings.threads)
    _lower_priority(settings.nice, settings.idle)  # threads the imports started
    logging.basicConfig(level=logging.INFO, format="%(asctime)s trainer: %(message)s")
    mcfg = ModelConfig.from_json(settings.model)
    tcfg = TrainConfig(**{**settings.train, "progress": False})
    base = read_sequences(settings.base_data).sequences if settings.base_data else []
    out = Path(settings.out)
    out.mkdir(parents=True, exist_ok=True)
    version = settings.first_version
    trained_on = 0
    network = None  # each round starts from the last round's weights
    chosen: LayoutChoice | None = None  # the layout's choice, once made
    parent = mp.parent_process()
    stop = Path(stop_file)
    while not _stopping(stop, parent):
        try:
            with SequenceStore(settings.db, readonly=True) as store:
                n = store.count()
                records = store.sequences() if n > trained_on else []
        except Exception as e:  # the server may not have created the file yet
            log.info("waiting for the database: %s", e)
            _wait(stop, parent, settings.poll_s)
            continue
        if not records:
            _wait(stop, parent, settings.poll_s)
            continue
        start = time.perf_counter()
        # the layout is chosen on the operator's own records (never the base data); until they
        # are enough to choose on, each round trains afresh in the layout given, then warm-starts
        result, layout = fit([*base, *records], mcfg, tcfg, init=network if chosen else None,
                             eligible=np.arange(len(base), len(base) + len(records)))  # fmt: skip
        if layout.how != "too few sequences to choose":
            chosen = chosen or layout  # the choice is kept, and recorded in every later checkpoint
        network, mcfg = result.network, layout.config
        seconds = time.perf_counter() - start
        name = f"v{version:04d}"
        tmp = out / f".{name}.tmp"
        shutil.rmtree(tmp, ignore_errors=True)
        info = {"version": version, "db_records": len(records), "base_records": len(base), "train": tcfg.to_json(),
                "seconds": round(seconds, 3), "data": settings.db,
                "training": {**result.info(), "layout": chosen.info() if chosen else layout.info()}}  # fmt: skip
        save_checkpoint(tmp, network, mcfg, info)
        shutil.rmtree(out / name, ignore_errors=True)
        os.replace(tmp, out / name)
        _write_json(out / LATEST_FILE, {"version": version, "folder": name, "db_records": len(records),
                                         "seconds": round(seconds, 3), "finished_at": time.time()})  # fmt: skip
        log.info("v%d: trained on %d records (+%d base) in %.1f s", version, len(records), len(base), seconds)
        trained_on = len(records)
        version += 1


def next_version(out: str | Path, serving_version: int) -> int:
    """The version a new trainer run starts at: after the serving one and after any in ``out``.

    >>> import tempfile
    >>> next_version(tempfile.mkdtemp(), 0)
    1
    """
    latest = latest_checkpoint(out)
    return max(int(serving_version), latest[0] if latest else 0) + 1
