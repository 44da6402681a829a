"""``telecam station-soak``: N websocket sessions drive attempts for M minutes against a real ``telecam serve``.

The station runs as a subprocess (:func:`telecam.station.benchmarks.served.launch`; the assist
camera, the online trainer on unless ``trainer`` is false, with the default model its 400
demonstrations as base data), and ``sessions`` :class:`~telecam.station.benchmarks.soak_client.SoakSession`
clients, in one asyncio loop in this process, drive attempts over websockets for ``minutes``.
It reports:

- **frames/s per session** received after the warm-up, and the longest stretch in which a
  session got fewer than 25 frames in the trailing second; the same stretch on the server's side,
  of the frames the session produced and sent (``/api/stats`` read every :data:`STATS_EVERY_S`), to
  tell a station that fell behind from a client (all of them in this one process) that did;
- the **input-to-frame delay** (ms) of the timed gripper presses, over all sessions;
- **records** made (the station said it recorded them), acknowledged (``recorded`` came
  back), stored (read back from the database after the server ended) and in fallback files;
  the acknowledged ones neither stored nor in a fallback file are *lost*;
- the server's **RSS** (``/proc/PID/status``, MiB) when the warm-up ended and at the end, and
  its growth in %; the **trainer**'s restarts, deaths and checkpoints (``/api/stats``); with
  ``kill_trainer_s``, the trainer SIGKILLed that many seconds in and the time until a new one runs;
- how long the server took to end after SIGTERM, whether its shutdown was whole (the station's
  last log line; uvicorn then re-raises the SIGTERM, so the exit code is -15), and every **error**: what
  the clients saw, what the station told the pages, and the server log's ``ERROR`` lines and
  tracebacks.
"""

from __future__ import annotations

import asyncio
import os
import signal
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from telecam.errors import ConfigError
from telecam.station.benchmarks.soak_client import SoakSession, longest_below
from telecam.station.config import station_default

if TYPE_CHECKING:
    from telecam.station.benchmarks.served import ServedStation

__all__ = ["MIN_FPS", "SoakSettings", "format_soak", "run_soak"]

MIN_FPS = 25.0
"""The frame rate below which a stretch counts (issue 18: none longer than 1 s)."""
RSS_EVERY_S = 5.0
STATS_EVERY_S = 0.25
"""How often the soak reads the station's per-session frame counters (``/api/stats``), seconds."""
Counters = list[tuple[float, dict[str, tuple[int, int]]]]
"""``(time, {session: (frames produced, frames sent)})`` as read from ``/api/stats``."""


@dataclass(frozen=True)
class SoakSettings:
    """``sessions`` websocket sessions (``None``: the station's maximum) for ``minutes`` after a
    ``warmup_s`` s warm-up, at ``width`` x ``height`` and ``fps`` (the station's defaults);
    ``model`` served (``None``: the default model); ``trainer``: online training on; ``db``: the
    database (``None``: a throw-away one). The ``telecam station-soak`` flags are made from the
    fields' ``metadata`` (:mod:`telecam.cli.fields`)."""

    sessions: int | None = field(default=None, metadata={"help": "websocket sessions (default: the station's maximum)"})
    minutes: float = field(default=10.0, metadata={"help": "how long the sessions drive attempts (default {default})"})
    warmup_s: float = field(default=5.0, metadata={"help": "seconds before frames are counted (default {default})"})
    width: int = field(default=station_default("width"), metadata={"help": None})
    height: int = field(default=station_default("height"), metadata={"help": None})
    fps: float = field(default=station_default("fps"), metadata={"help": "the stream rate asked for"})
    rig: str = field(default=station_default("rig"), metadata={"help": "the workplace: ur (two arms) or floating"})
    model: str | None = field(
        default=None, metadata={"help": "checkpoint to serve (default: the default model)", "metavar": "DIR"}
    )
    trainer: bool = field(default=True, metadata={"help": "without the online trainer"})
    db: str | None = field(
        default=None, metadata={"help": "the station's database (default: a throw-away one)", "metavar": "FILE"}
    )
    kill_trainer_s: float | None = field(
        default=None,
        metadata={
            "help": "SIGKILL the online trainer this many seconds in, and time its restart",
            "metavar": "S",
        },
    )

    def __post_init__(self) -> None:
        if self.sessions is not None and not 1 <= self.sessions <= 64:
            raise ConfigError(f"station-soak: sessions must be 1..64, got {self.sessions}")
        if self.kill_trainer_s is not None and not (self.trainer and self.kill_trainer_s >= 0):
            raise ConfigError(f"station-soak: kill-trainer-s needs the trainer and S >= 0, got {self.kill_trainer_s}")
        if not (self.minutes > 0 and self.warmup_s >= 0):
            raise ConfigError(f"station-soak: need minutes > 0 and warm-up >= 0; got {self.minutes}, {self.warmup_s}")
        from telecam.sim.scene import check_rig  # here: the CLI builds its parser from this module

        check_rig(self.rig)

    @property
    def n_sessions(self) -> int:
        return station_default("max_sessions") if self.sessions is None else self.sessions


async def _kill_trainer(station: ServedStation, after_s: float, out: dict[str, Any]) -> None:
    """SIGKILL the station's trainer ``after_s`` seconds in; note in ``out`` its pid and how long
    until ``/api/stats`` shows a new one running (``restarted_s``)."""
    await asyncio.sleep(after_s)
    trainer = (await asyncio.to_thread(station.get, "/api/stats", 10.0)).get("trainer") or {}
    if not trainer.get("running"):
        out["error"] = f"no trainer running {after_s:g} s in to kill"
        return
    pid = int(trainer["pid"])
    os.kill(pid, signal.SIGKILL)
    killed = time.monotonic()
    out["killed_pid"] = pid
    while True:
        await asyncio.sleep(0.5)
        trainer = (await asyncio.to_thread(station.get, "/api/stats", 10.0)).get("trainer") or {}
        if trainer.get("running") and trainer.get("pid") != pid:
            out.update(restarted_s=round(time.monotonic() - killed, 1), new_pid=trainer["pid"])
            return


async def _drive(
    clients: list[SoakSession], deadline: float, station: ServedStation, rss: list[tuple[float, float]],
    kill: tuple[float, dict[str, Any]] | None, counters: Counters,
) -> None:  # fmt: skip
    async def sample() -> None:
        while True:
            value = station.rss_mib()
            if value is not None:
                rss.append((time.monotonic(), value))
            await asyncio.sleep(RSS_EVERY_S)

    async def count() -> None:
        while True:
            try:
                stats = await asyncio.to_thread(station.get, "/api/stats", 5.0)
                counters.append((time.monotonic(), {s["id"]: (int(s["frames_produced"]), int(s["frames_sent"]))
                                                    for s in stats.get("sessions", [])}))  # fmt: skip
            except (OSError, ValueError):
                pass  # a slow answer: the next read covers the gap
            await asyncio.sleep(STATS_EVERY_S)

    helpers = [asyncio.create_task(sample()), asyncio.create_task(count())]
    if kill is not None:
        helpers.append(asyncio.create_task(_kill_trainer(station, *kill)))
    try:
        await asyncio.gather(*(c.run(deadline) for c in clients))
    finally:
        for task in helpers:
            task.cancel()
        await asyncio.gather(*helpers, return_exceptions=True)


def _stored_ids(db: Path, pid: int) -> tuple[set[str], set[str], list[str]]:
    """The record ids in ``db`` and in the fallback files server ``pid`` wrote, and those files."""
    from telecam.data.jsonl import read_sequences
    from telecam.data.sqlite import SequenceStore
    from telecam.station.unsaved import fallback_files

    stored: set[str] = set()
    if db.exists():
        with SequenceStore(db, readonly=True) as store:
            stored = {s.id for s in store.sequences()}
    files = fallback_files(db, pid)
    fallback = {s.id for f in files for s in read_sequences(f).sequences}
    return stored, fallback, [str(f) for f in files]


def counted_times(counters: Counters, session: str, which: int) -> list[float]:
    """Frame times rebuilt from a session's counter readings (``which``: 0 produced, 1 sent): the
    frames counted between two readings spread evenly between them.

    >>> counted_times([(0.0, {"s": (0, 0)}), (1.0, {"s": (4, 2)})], "s", 0)
    [0.25, 0.5, 0.75, 1.0]
    """
    times: list[float] = []
    last: tuple[float, int] | None = None
    for t, by_session in counters:
        if session not in by_session:
            continue
        n = by_session[session][which]
        if last is not None and n > last[1]:
            k = n - last[1]
            times.extend(last[0] + (t - last[0]) * (i + 1) / k for i in range(k))
        last = (t, n)
    return times


def _session_figures(c: SoakSession, start: float, end: float, counters: Counters) -> dict[str, Any]:
    counted = [t for t in c.frames if start <= t <= end]
    sid = c.session_id[:8]
    server = {
        f"server_{name}_longest_below_s": round(longest_below(counted_times(counters, sid, i), start, end, MIN_FPS), 2)
        for i, name in enumerate(("produced", "sent"))
    }
    return {"session": sid, "fps": round(len(counted) / max(end - start, 1e-9), 2),
            "longest_below_s": round(longest_below(c.frames, start, end, MIN_FPS), 2), **server,
            "presses_timed": len(c.delays_ms), "presses_unanswered": c.unanswered, "made": len(c.made),
            "acknowledged": len(c.acknowledged), "late": c.late, "rejected": c.rejected}  # fmt: skip


def _log_errors(text: str) -> list[str]:
    """The server log's error lines and tracebacks (the log names each line's level).

    >>> _log_errors("t INFO telecam.station: ok\\nt ERROR telecam.station: record r not saved yet\\nTraceback (most")
    ['t ERROR telecam.station: record r not saved yet', 'Traceback (most']
    """
    marks = (" ERROR ", " CRITICAL ", "ERROR:")
    return [line[:300] for line in text.splitlines() if line.startswith("Traceback") or any(m in line for m in marks)]


def run_soak(settings: SoakSettings) -> dict[str, Any]:
    """Run the soak (see the module docstring); a JSON-ready dict of the figures."""
    from telecam.station.bench import summary
    from telecam.station.benchmarks.served import cpu_name, launch
    from telecam.station.service import STOPPED

    n = settings.n_sessions
    load = round(os.getloadavg()[0], 2)
    args = ["--width", str(settings.width), "--height", str(settings.height), "--fps", str(settings.fps),
            "--mode", "assist", "--rig", settings.rig,
            "--max-sessions", str(max(n, station_default("max_sessions")))]  # fmt: skip
    db = None if settings.db is None else Path(settings.db)
    with launch(args, model=settings.model, trainer=settings.trainer, db=db) as station:
        pid = station.process.pid
        rss_idle = station.rss_mib()
        clients = [SoakSession(station.base, station.token, i) for i in range(n)]
        began = time.monotonic()
        start = began + settings.warmup_s
        end = start + 60.0 * settings.minutes
        rss: list[tuple[float, float]] = []
        killed: dict[str, Any] = {}
        kill = None if settings.kill_trainer_s is None else (settings.kill_trainer_s, killed)
        counters: Counters = []
        asyncio.run(_drive(clients, end, station, rss, kill, counters))
        rss_end = station.rss_mib()
        died = station.process.poll()  # the server ended during the run: that is an error to report
        try:
            stats = station.get("/api/stats", 10.0)
            unanswered = None
        except (OSError, ValueError) as e:
            stats, unanswered = {}, f"/api/stats did not answer at the end: {e}"
        stop_s = station.stop()
        exit_code = station.process.returncode
        stored, fallback, files = _stored_ids(station.db, pid)
        output = station.output()
        log_errors = _log_errors(output)
    made = {i for c in clients for i in c.made}
    acked = {i for c in clients for i in c.acknowledged}
    rss_start = next((v for t, v in rss if t >= start), rss_end)
    delays = [d for c in clients for d in c.delays_ms]
    told = [m for c in clients for m in c.told]
    trainer = stats.get("trainer") or {}
    return {
        "settings": {**asdict(settings), "sessions": n},
        "sessions": [_session_figures(c, start, end, counters) for c in clients],
        "delay_ms": summary(delays) if delays else None,
        "records": {
            "made": len(made),
            "acknowledged": len(acked),
            "stored": len(made & stored),
            "in_fallback": len(made & fallback),
            "lost_acknowledged": len(acked - stored - fallback),
            "lost_made": len(made - stored - fallback),
            "saved_late": stats.get("saved_late"),
            "fallback_files": files,
        },
        "rss_mib": {
            "idle": rss_idle,
            "start": rss_start,
            "end": rss_end,
            "max": max((v for _, v in rss), default=None),
            "growth_pct": None if not (rss_start and rss_end) else round(100 * (rss_end / rss_start - 1), 1),
        },
        "trainer": {k: trainer.get(k) for k in ("running", "restarts", "deaths", "gave_up", "latest_version")},
        "trainer_killed": None if kill is None else {**killed, "pages_told": sum("trainer" in m for m in told)},
        "model_swaps": stats.get("model_swaps"),
        "server": {"stop_s": round(stop_s, 2), "exit_code": exit_code, "stopped_whole": STOPPED in output},
        "errors": {
            "server": [e for e in (unanswered, None if died is None else f"the server ended by itself ({died})") if e],
            "clients": [f for c in clients for f in c.failures],
            "told_pages": len(told),
            "told_examples": sorted(set(told))[:5],
            "server_log": log_errors[:20],
            "server_log_count": len(log_errors),
        },
        "machine": {"cpus": os.cpu_count(), "cpu": cpu_name(), "load_average_1m": load},
    }


def format_soak(r: dict[str, Any]) -> str:
    """The figures as a few lines of text."""
    s, rec, rss, tr, srv, err = r["settings"], r["records"], r["rss_mib"], r["trainer"], r["server"], r["errors"]
    lines = [f"{s['sessions']} sessions x {s['minutes']:g} min at {s['width']}x{s['height']}, {s['fps']:g} fps asked, "
             f"online trainer {'on' if s['trainer'] else 'off'}"]  # fmt: skip
    for x in r["sessions"]:
        lines.append(f"  session {x['session']}: {x['fps']:.1f} frames/s, longest stretch below {MIN_FPS:g} "
                     f"frames/s {x['longest_below_s']:.2f} s (the station's: produced "
                     f"{x['server_produced_longest_below_s']:.2f} s, sent {x['server_sent_longest_below_s']:.2f} s); "
                     f"{x['made']} records made, {x['acknowledged']} acknowledged")  # fmt: skip
    d = r["delay_ms"]
    if d is None:
        lines.append("input-to-frame: no press timed")
    else:
        lines.append(f"input-to-frame over {d['n']} presses: p50 {d['p50']:.1f} ms, p95 {d['p95']:.1f} ms, "
                     f"max {d['max']:.1f} ms")  # fmt: skip
    lines.append(f"records: {rec['made']} made, {rec['acknowledged']} acknowledged, {rec['stored']} stored, "
                 f"{rec['in_fallback']} in fallback files, {rec['saved_late']} saved late; lost: "
                 f"{rec['lost_acknowledged']} acknowledged, {rec['lost_made']} made")  # fmt: skip
    lines.append(f"server RSS: {rss['start']} MiB after the warm-up, {rss['end']} MiB at the end "
                 f"({rss['growth_pct']:+.1f} %); {rss['idle']} MiB before any session" if rss["growth_pct"] is not None
                 else f"server RSS: {rss}")  # fmt: skip
    lines.append(f"trainer: restarts {tr['restarts']}, deaths {tr['deaths']}, gave up {tr['gave_up']}, latest "
                 f"checkpoint {tr['latest_version']}; {r['model_swaps']} model swaps")  # fmt: skip
    how = "its shutdown complete" if srv["stopped_whole"] else "without completing its shutdown"
    if r["trainer_killed"] is not None:
        k = r["trainer_killed"]
        what = k.get("error") or f"pid {k.get('killed_pid')}"
        lines.append(f"trainer SIGKILLed: {what}; a new one running {k.get('restarted_s', 'never')} s later; "
                     f"{k['pages_told']} trainer messages to the pages")  # fmt: skip
    lines.append(f"server ended {srv['stop_s']:.1f} s after SIGTERM, {how} (exit code {srv['exit_code']})")
    lines.append(f"errors: {len(err['server'])} of the server, {len(err['clients'])} in the clients, "
                 f"{err['told_pages']} told to the pages, {err['server_log_count']} in the server log")  # fmt: skip
    lines += [f"  {e}" for e in [*err["server"], *err["clients"][:5], *err["told_examples"], *err["server_log"][:5]]]
    m = r["machine"]
    lines.append(f"machine: {m['cpu']}, {m['cpus']} CPUs (load average {m['load_average_1m']} before the run)")
    return "\n".join(lines)
