"""Weight swaps every N records, the pacing of frames, dropping instead of queueing."""

from __future__ import annotations

import asyncio
import threading
import time
from pathlib import Path

import pytest

from telecam.data.state import ManipulationState
from telecam.errors import ConfigError
from telecam.geometry import Viewpoint
from telecam.lifecycle.serving import ServingModel, VersionedPredictor
from telecam.station.streaming import FramePacer, LatestFrame, Outbox
from tests.station.station_helpers import FixedPredictor


def _predictor(theta: float) -> FixedPredictor:
    return FixedPredictor([(Viewpoint.from_degrees(theta, 0.0), 0.5)])


class Checkpoints:
    """A stand-in for the trainer's folder: ``latest`` and ``load`` as the serving model calls them."""

    def __init__(self) -> None:
        self.newest: int | None = None
        self.loads: list[int] = []
        self.broken = False

    def latest(self) -> tuple[int, Path] | None:
        return None if self.newest is None else (self.newest, Path(f"v{self.newest}"))

    def load(self, folder: Path) -> tuple[FixedPredictor, int]:
        if self.broken:
            raise ValueError("half-written")
        v = int(folder.name[1:])
        self.loads.append(v)
        return _predictor(30.0 + v), v


def test_swaps_happen_every_n_records_and_wait_for_newer_weights() -> None:
    ck = Checkpoints()
    serving = ServingModel(_predictor(30.0), 0, swap_every=5, latest=ck.latest, loader=ck.load)
    ck.newest = 1
    for _ in range(4):
        serving.recorded()
        assert serving.poll() is None  # not due before the 5th record
    serving.recorded()
    assert serving.due
    assert serving.poll() == 1 and serving.version == 1 and not serving.due
    for _ in range(5):
        serving.recorded()
    assert serving.poll() is None and serving.due  # due, but the trainer has nothing newer than v1
    ck.newest = 3
    assert serving.poll() == 3
    assert ck.loads == [1, 3] and serving.history == [(0, 0), (5, 1), (10, 3)]


def test_a_broken_checkpoint_keeps_the_old_model_serving() -> None:
    ck = Checkpoints()
    serving = ServingModel(_predictor(30.0), 0, swap_every=1, latest=ck.latest, loader=ck.load)
    ck.newest, ck.broken = 2, True
    serving.recorded()
    assert serving.poll() is None and serving.version == 0 and serving.due
    ck.broken = False
    assert serving.poll() == 2


def test_each_prediction_knows_the_version_that_served_it(make_sequence) -> None:
    ck = Checkpoints()
    serving = ServingModel(_predictor(30.0), 0, swap_every=1, latest=ck.latest, loader=ck.load)
    asker = VersionedPredictor(serving)
    state = ManipulationState.of(make_sequence())
    assert asker.last_version is None
    assert asker.predict(state)[0].view.degrees[0] == pytest.approx(30.0)
    assert asker.last_version == 0
    ck.newest = 4
    serving.recorded()
    serving.poll()
    assert asker.predict(state)[0].view.degrees[0] == pytest.approx(34.0) and asker.last_version == 4


def test_serving_model_checks_its_arguments() -> None:
    with pytest.raises(ConfigError, match="expected a Predictor"):
        ServingModel(object(), 0)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="swap_every"):
        ServingModel(_predictor(30.0), 0, swap_every=0)


def test_pacer_keeps_the_rate_skips_stalls_and_wakes_early() -> None:
    pacer = FramePacer(100.0)
    t = [pacer.wait() for _ in range(21)]
    assert 0.17 < t[-1] - t[0] < 0.4  # 20 periods of 10 ms (a loaded machine may be late, never early)
    time.sleep(0.1)  # a stall of 10 periods
    a, b, c = pacer.wait(), pacer.wait(), pacer.wait()
    assert b - a > 0.008 and c - b > 0.008  # no burst to make up for the stall
    slow = FramePacer(2.0)  # 500 ms period
    slow.wait()
    wake = threading.Event()
    threading.Timer(0.05, wake.set).start()
    start = time.monotonic()
    slow.wait(wake)
    assert time.monotonic() - start < 0.3  # woken by the input, not the period


def test_latest_frame_drops_rather_than_queues() -> None:
    async def run() -> tuple[int, bytes, int, int]:
        slot = LatestFrame()
        slot.bind(asyncio.get_running_loop())
        for i in range(3):
            slot.put(b"frame%d" % i)
        n, data = await slot.next(0)
        waiter = asyncio.create_task(slot.next(n))
        await asyncio.sleep(0.01)
        assert not waiter.done()  # nothing newer yet: it waits
        threading.Thread(target=slot.put, args=(b"late",)).start()
        m, late = await asyncio.wait_for(waiter, 2.0)
        return n, data, slot.dropped, m if late == b"late" else -1

    n, data, dropped, m = asyncio.run(run())
    assert (n, data, dropped, m) == (3, b"frame2", 2, 4)


def test_outbox_keeps_events_in_order_and_only_the_newest_status() -> None:
    box = Outbox()
    box.post({"type": "status", "n": 1}, "status")
    box.post({"type": "trial", "n": 1})
    box.post({"type": "status", "n": 2}, "status")
    box.post({"type": "trial", "n": 2})
    assert box.drain() == [{"type": "trial", "n": 1}, {"type": "trial", "n": 2}, {"type": "status", "n": 2}]
    assert box.drain() == []
