"""The SQLite store: round trip, WAL durability, kill -9 of a writer, refusals."""

from __future__ import annotations

import json
import signal
import sqlite3
import subprocess
import sys
import textwrap
import threading

import pytest

from telecam.data.jsonl import dumps
from telecam.data.sqlite import SequenceStore
from telecam.errors import DataError


def test_round_trip_keeps_order_and_content(tmp_path, make_sequence) -> None:
    seqs = [make_sequence(id=f"s{i}", success=i % 2 == 0) for i in range(5)]
    with SequenceStore(tmp_path / "a.db") as store:
        rows = [store.add(s) for s in seqs]
        assert rows == [1, 2, 3, 4, 5]
        assert store.count() == 5
    with SequenceStore(tmp_path / "a.db", readonly=True) as store:
        back = store.sequences()
        assert [dumps(s) for s in back] == [dumps(s) for s in seqs]
        assert [s.id for s in store.sequences(since=3)] == ["s3", "s4"]


def test_database_is_in_wal_mode_with_full_sync(tmp_path, make_sequence) -> None:
    with SequenceStore(tmp_path / "w.db") as store:
        store.add(make_sequence())
        assert store._connection.execute("PRAGMA synchronous").fetchone()[0] == 2  # FULL
        raw = sqlite3.connect(tmp_path / "w.db")
        assert raw.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
        raw.close()


def test_duplicate_ids_and_readonly_writes_are_refused(tmp_path, make_sequence) -> None:
    with SequenceStore(tmp_path / "d.db") as store:
        store.add(make_sequence(id="x"))
        with pytest.raises(DataError, match="duplicate id 'x'"):
            store.add(make_sequence(id="x"))
        with pytest.raises(DataError, match="expected a ControlSequence"):
            store.add({"id": "y"})  # type: ignore[arg-type]
        assert store.count() == 1
    with SequenceStore(tmp_path / "d.db", readonly=True) as store, pytest.raises(DataError, match="read-only"):
        store.add(make_sequence(id="z"))


def test_files_that_are_not_telecam_databases_are_refused(tmp_path) -> None:
    with pytest.raises(DataError, match="no such database file"):
        SequenceStore(tmp_path / "missing.db", readonly=True)
    junk = tmp_path / "junk.db"
    junk.write_text("not a database at all, " * 100)
    with pytest.raises(DataError, match="cannot open the database"):
        SequenceStore(junk)
    other = tmp_path / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE t (x)")
    con.commit()
    con.close()
    with pytest.raises(DataError, match="not a telecam database"):
        SequenceStore(other)


def test_a_bad_stored_row_is_named(tmp_path, make_sequence) -> None:
    path = tmp_path / "b.db"
    with SequenceStore(path) as store:
        store.add(make_sequence(id="good"))
    con = sqlite3.connect(path)
    bad = json.loads(dumps(make_sequence(id="bad")))
    bad["trajectory"][0][0] = 0.5  # row 0 must be at t = 0
    con.execute("INSERT INTO sequences (id, recorded_at, record) VALUES ('bad', 0, ?)", (json.dumps(bad),))
    con.commit()
    con.close()
    with SequenceStore(path, readonly=True) as store, pytest.raises(DataError, match=r"b\.db:row 2: trajectory"):
        store.sequences()


def test_a_reader_sees_commits_while_the_writer_is_open(tmp_path, make_sequence) -> None:
    path = tmp_path / "r.db"
    with SequenceStore(path) as writer:
        writer.add(make_sequence(id="a"))
        with SequenceStore(path, readonly=True) as reader:
            assert reader.count() == 1
            writer.add(make_sequence(id="b"))
            assert [s.id for s in reader.sequences()] == ["a", "b"]


def test_threads_may_share_a_store(tmp_path, make_sequence) -> None:
    with SequenceStore(tmp_path / "t.db") as store:
        threads = [
            threading.Thread(target=lambda k=k: [store.add(make_sequence(id=f"{k}-{i}")) for i in range(10)])
            for k in range(4)
        ]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert store.count() == 40


WRITER = textwrap.dedent(
    """
    import sqlite3, sys, time
    sys.path.insert(0, {tests!r})
    from tests.conftest import sequence_dict
    from telecam.data.jsonl import dumps
    from telecam.data.record import ControlSequence
    from telecam.data.sqlite import SequenceStore
    path = sys.argv[1]
    store = SequenceStore(path)
    i = 0
    while i < 30:  # commit records one by one, saying so after each commit
        store.add(ControlSequence.from_dict(sequence_dict(id=f"r{{i}}")))
        print(f"committed r{{i}}", flush=True)
        i += 1
    # then a transaction that never commits: the half-finished attempt
    con = sqlite3.connect(path, isolation_level=None)
    con.execute("BEGIN IMMEDIATE")
    half = dumps(ControlSequence.from_dict(sequence_dict(id="half")))
    con.execute("INSERT INTO sequences (id, recorded_at, record) VALUES ('half', 0, ?)", (half,))
    print("pending", flush=True)
    time.sleep(60)
    """
)


def test_committed_records_survive_kill_9_and_an_open_transaction_does_not(tmp_path) -> None:
    path = tmp_path / "k.db"
    script = WRITER.format(tests=str(__import__("pathlib").Path(__file__).parents[1]))
    proc = subprocess.Popen([sys.executable, "-c", script, str(path)], stdout=subprocess.PIPE, text=True)
    committed = []
    assert proc.stdout is not None
    for line in proc.stdout:
        if line.startswith("committed"):
            committed.append(line.split()[1])
        if line.startswith("pending"):
            break
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    assert proc.returncode == -signal.SIGKILL
    assert len(committed) == 30
    with SequenceStore(path, readonly=True) as store:
        ids = [s.id for s in store.sequences()]
    assert ids == committed  # every commit is there, in order, valid; the open transaction is not
