"""The LeRobot v3.0 export read back: the layout and feature schema LeRobot documents, the frames
of each episode, the poses to 1e-6, the statistics, the database and JSONL sources, refusals."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from telecam.cli import main
from telecam.data.jsonl import write_sequences
from telecam.data.sqlite import SequenceStore
from telecam.errors import ConfigError, DataError
from telecam.export import ACTION_NAMES, STATE_NAMES, TASK_TEXT, export_lerobot, load_records
from telecam.geometry.spherical import directions_to_spherical
from telecam.operators import generate
from tests.export.lerobot_python import needs_lerobot, run_lerobot

N = 50
INFO_KEYS = {  # lerobot v0.4.4 datasets/utils.py: create_empty_dataset_info, then save_episode's totals
    "codebase_version", "robot_type", "total_episodes", "total_frames", "total_tasks", "chunks_size",
    "data_files_size_in_mb", "video_files_size_in_mb", "fps", "splits", "data_path", "video_path", "features",
}  # fmt: skip
DEFAULTS = ("timestamp", "frame_index", "episode_index", "index", "task_index")
STATS = ("min", "max", "mean", "std", "count", "q01", "q10", "q50", "q90", "q99")
ARROW = {"float32": pa.float32(), "int64": pa.int64(), "bool": pa.bool_()}


@pytest.fixture(scope="module")
def records():
    return generate(N, seed=3)


@pytest.fixture(scope="module")
def exported(records, tmp_path_factory):
    out = tmp_path_factory.mktemp("lr") / "ds"
    summary = export_lerobot(records, out)
    return out, summary


def test_layout_and_info_are_lerobots_v3(exported, records) -> None:
    out, summary = exported
    files = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert files == ["data/chunk-000/file-000.parquet", "meta/episodes/chunk-000/file-000.parquet",
                     "meta/info.json", "meta/stats.json", "meta/tasks.parquet"]  # fmt: skip
    info = json.loads((out / "meta/info.json").read_text())
    assert set(info) == INFO_KEYS
    assert info["codebase_version"] == "v3.0" and info["video_path"] is None
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    frames = sum(len(s.trajectory) for s in records)
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (N, frames, 2)
    assert info["splits"] == {"train": f"0:{N}"} and info["fps"] == summary.fps == 10
    feats = info["features"]
    assert list(feats)[-5:] == list(DEFAULTS)
    for name, ft in feats.items():
        assert "/" not in name and set(ft) == {"dtype", "shape", "names"}
        assert isinstance(ft["shape"], list) and ft["dtype"] in ARROW
    assert feats["observation.state"]["names"] == list(STATE_NAMES)
    assert feats["action"]["names"] == list(ACTION_NAMES)


def test_data_files_match_the_feature_schema(exported) -> None:
    out, _ = exported
    feats = json.loads((out / "meta/info.json").read_text())["features"]
    table = pq.read_table(out / "data/chunk-000/file-000.parquet")
    assert table.column_names == list(feats)
    for name, ft in feats.items():
        t = table.schema.field(name).type
        if ft["shape"] == [1]:
            assert t == ARROW[ft["dtype"]], name
        else:
            assert pa.types.is_fixed_size_list(t) and t.list_size == ft["shape"][0]
            assert t.value_type == ARROW[ft["dtype"]]
    hf = json.loads(table.schema.metadata[b"huggingface"])["info"]["features"]
    assert hf["observation.state"] == {"feature": {"dtype": "float32", "_type": "Value"}, "length": 14, "_type": "List"}
    assert hf["index"] == {"dtype": "int64", "_type": "Value"}


def test_every_episode_has_its_records_rows_and_poses(exported, records) -> None:
    out, _ = exported
    data = pq.read_table(out / "data/chunk-000/file-000.parquet").to_pydict()
    eps = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pydict()
    tasks = pd.read_parquet(out / "meta/tasks.parquet")
    assert eps["episode_index"] == list(range(N))
    assert data["index"] == list(range(len(data["index"])))
    ep_of = np.asarray(data["episode_index"])
    state, action = np.asarray(data["observation.state"]), np.asarray(data["action"])
    for i, seq in enumerate(records):
        rows = np.flatnonzero(ep_of == i)
        n = len(seq.trajectory)
        assert len(rows) == n == eps["length"][i]
        assert (eps["dataset_from_index"][i], eps["dataset_to_index"][i]) == (rows[0], rows[-1] + 1)
        assert eps["telecam/record_id"][i] == seq.id and eps["tasks"][i] == [TASK_TEXT[seq.task]]
        assert [data["frame_index"][r] for r in rows] == list(range(n))
        assert np.allclose([data["timestamp"][r] for r in rows], seq.trajectory[:, 0], atol=1e-6)
        s = state[rows]
        np.testing.assert_allclose(s[:, 0:3], np.broadcast_to(seq.gripper.position, (n, 3)), atol=1e-6, rtol=0)
        np.testing.assert_allclose(s[:, 3:7], np.broadcast_to(seq.gripper.quaternion, (n, 4)), atol=1e-6, rtol=0)
        np.testing.assert_allclose(s[:, 7], seq.gripper.opening, atol=1e-6, rtol=0)
        np.testing.assert_allclose(s[:, 8:11], seq.trajectory[:, 1:], atol=1e-6, rtol=0)
        off = seq.camera_offsets
        theta, phi, _ = directions_to_spherical(off / np.linalg.norm(off, axis=1, keepdims=True))
        np.testing.assert_allclose(s[:, 11], np.degrees(theta), atol=1e-4, rtol=0)
        np.testing.assert_allclose(s[:, 12], np.degrees(phi), atol=1e-4, rtol=0)
        np.testing.assert_allclose(action[rows[:-1], 0:3], seq.trajectory[1:, 1:], atol=1e-6, rtol=0)
        np.testing.assert_allclose(action[rows, 4], np.eye(n)[-1])
        assert data["next.success"][rows[-1]] == seq.success and data["next.done"][rows[-1]]
        task = tasks.iloc[data["task_index"][rows[0]]].name
        assert task == TASK_TEXT[seq.task]


def test_stats_are_lerobots_keys_and_the_datas(exported) -> None:
    out, _ = exported
    feats = json.loads((out / "meta/info.json").read_text())["features"]
    stats = json.loads((out / "meta/stats.json").read_text())
    data = pq.read_table(out / "data/chunk-000/file-000.parquet").to_pydict()
    assert set(stats) == set(feats)
    for name, ft in feats.items():
        assert set(stats[name]) == set(STATS), name
        values = np.asarray(data[name], dtype=np.float64).reshape(len(data[name]), -1)
        assert stats[name]["count"] == [len(values)]
        for key in ("min", "max", "mean", "std"):
            assert len(stats[name][key]) == ft["shape"][0]
        np.testing.assert_allclose(stats[name]["mean"], values.mean(0), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(stats[name]["std"], values.std(0), rtol=1e-4, atol=1e-5)
        np.testing.assert_allclose(stats[name]["min"], values.min(0))
    eps = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet")
    assert {f"stats/{k}/{s}" for k in feats for s in STATS} <= set(eps.column_names)


def test_database_and_jsonl_give_the_same_dataset(tmp_path, records, exported, capsys) -> None:
    db = tmp_path / "station.db"
    with SequenceStore(db) as store:
        for s in records:
            store.add(s)
    jsonl = tmp_path / "r.jsonl"
    write_sequences(jsonl, records)
    assert [s.id for s in load_records(db)] == [s.id for s in load_records(jsonl)]
    assert main(["export-lerobot", "--db", str(db), "--out", str(tmp_path / "a")]) == 0
    assert "wrote 50 episodes" in capsys.readouterr().out
    assert main(["export-lerobot", "--data", str(jsonl), "--out", str(tmp_path / "b")]) == 0
    assert main(["export", "--db", str(db), "--format", "lerobot", "--out", str(tmp_path / "c")]) == 0
    assert "wrote 50 episodes" in capsys.readouterr().out
    for rel in ("data/chunk-000/file-000.parquet", "meta/episodes/chunk-000/file-000.parquet"):
        assert pq.read_table(tmp_path / "a" / rel).equals(pq.read_table(tmp_path / "b" / rel))
        assert pq.read_table(tmp_path / "a" / rel).equals(pq.read_table(tmp_path / "c" / rel))
    # both sources store records rounded to 6 decimals (micrometres); the in-memory export is not rounded
    a = pq.read_table(tmp_path / "a/data/chunk-000/file-000.parquet").to_pydict()
    ref = pq.read_table(exported[0] / "data/chunk-000/file-000.parquet").to_pydict()
    got, want = np.asarray(a["observation.state"]), np.asarray(ref["observation.state"])
    np.testing.assert_allclose(got[:, :11], want[:, :11], atol=2e-6, rtol=0)  # the poses; the angles to 1e-3 deg
    np.testing.assert_allclose(got[:, 11:13], want[:, 11:13], atol=1e-3, rtol=0)
    assert a["index"] == ref["index"] and a["episode_index"] == ref["episode_index"]


def test_refusals_are_one_line_and_keep_what_is_there(tmp_path, records, capsys) -> None:
    out = tmp_path / "ds"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    with pytest.raises(ConfigError, match="already exists"):
        export_lerobot(records[:2], out)
    assert (out / "keep.txt").read_text() == "mine"
    with pytest.raises(DataError, match="no records"):
        export_lerobot([], tmp_path / "none")
    empty = tmp_path / "empty.db"
    SequenceStore(empty).close()
    assert main(["export-lerobot", "--db", str(empty), "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == f"telecam export-lerobot: error: {empty}: no records" and "\n" not in err
    assert not (tmp_path / "x").exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no half-written folder


@needs_lerobot
def test_lerobot_loads_the_export(exported, records, tmp_path) -> None:  # pragma: no cover - needs lerobot
    out, _ = exported
    got = run_lerobot(
        f"""
        import json
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
        ds = LeRobotDataset("telecam/export", root={str(out)!r})
        lengths = [int(n) for n in ds.meta.episodes["length"]]
        last = ds[ds.num_frames - 1]
        print(json.dumps({{"episodes": ds.num_episodes, "frames": ds.num_frames, "fps": ds.fps, "lengths": lengths,
                          "state": last["observation.state"].tolist(), "task": last["task"],
                          "episode": int(last["episode_index"]), "stats": list(ds.meta.stats)}}))
    """,
        tmp_path,
    )
    assert (got["episodes"], got["fps"]) == (N, 10)
    assert got["lengths"] == [len(s.trajectory) for s in records] and got["frames"] == sum(got["lengths"])
    last = records[-1]
    assert got["episode"] == N - 1 and got["task"] == TASK_TEXT[last.task]
    np.testing.assert_allclose(got["state"][8:11], last.trajectory[-1, 1:], atol=1e-6, rtol=0)
    np.testing.assert_allclose(got["state"][0:3], last.gripper.position, atol=1e-6, rtol=0)
    assert {"observation.state", "action", "timestamp"} <= set(got["stats"])


def test_data_files_roll_over_by_size_and_chunks_by_count(tmp_path, records, monkeypatch) -> None:
    import telecam.export.lerobot as lr

    monkeypatch.setattr(lr, "DATA_FILE_MB", 2e-3)  # about 2 kB: a few episodes per file
    monkeypatch.setattr(lr, "CHUNKS_SIZE", 3)
    export_lerobot(records[:20], tmp_path / "ds")
    eps = pq.read_table(tmp_path / "ds/meta/episodes/chunk-000/file-000.parquet").to_pydict()
    places = list(zip(eps["data/chunk_index"], eps["data/file_index"], strict=True))
    files = sorted(set(places))
    assert len(files) > 3 and files[:4] == [(0, 0), (0, 1), (0, 2), (1, 0)]  # 3 files a chunk, then the next
    for i, (chunk, file) in enumerate(places):
        table = pq.read_table(tmp_path / f"ds/data/chunk-{chunk:03d}/file-{file:03d}.parquet").to_pydict()
        rows = [j for j, e in enumerate(table["episode_index"]) if e == i]
        assert len(rows) == eps["length"][i]  # an episode is never split across files
        assert table["index"][rows[0]] == eps["dataset_from_index"][i]


def test_fps_is_the_records_rate_or_the_given_one(tmp_path, make_sequence) -> None:
    seq = make_sequence()  # rows 0.5 s apart
    assert export_lerobot([seq], tmp_path / "a").fps == 2
    assert export_lerobot([seq], tmp_path / "b", fps=30).fps == 30
    with pytest.raises(ConfigError, match="fps must be >= 1"):
        export_lerobot([seq], tmp_path / "c", fps=0)
    assert not (tmp_path / "c").exists()
