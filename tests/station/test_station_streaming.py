"""The station's streaming parts: the frame pacer, the one-frame slot, the outbox."""

from __future__ import annotations

import asyncio
import threading
import time

from telecam.station.streaming import FramePacer, LatestFrame, Outbox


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
