"""The operator's recorded video in the LeRobot export: one frame per frame shown, the poses at each
frame, observation.images.operator as LeRobot lays a video out; without video for a record that has none."""

from __future__ import annotations

import json

import av
import numpy as np
import pyarrow.parquet as pq
import pytest
import simplejpeg

from telecam.cli import main
from telecam.data.jsonl import read_sequences
from telecam.data.sqlite import SequenceStore
from telecam.data.video import COMMAND_NAMES, recorded_video
from telecam.export.video import IMAGE_KEY, VIDEO_PATH
from tests.export.lerobot_python import needs_lerobot, run_lerobot
from tests.station.station_helpers import record_attempts

N = 50
"""Attempts recorded and exported (issue 17: an export of 50 attempts reads back frame for frame)."""
TICKS = [6 + (7 * i) % 23 for i in range(N)]
"""Each attempt's flight in ticks, so that the episodes differ in length (6 to 28)."""


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("rec")
    records, shown, _, _ = record_attempts(tmp, attempts=N, ticks=TICKS, nudge=True)
    with SequenceStore(tmp / "s.db") as store:
        for r in records:
            store.add(r)
    return tmp, records, shown


def test_an_export_reads_the_recorded_frames(recorded, capsys) -> None:
    tmp, records, shown = recorded
    out = tmp / "ds"
    assert main(["export", "--db", str(tmp / "s.db"), "--format", "lerobot", "--out", str(out)]) == 0
    assert f"the operator's video of all {N}" in capsys.readouterr().out
    info = json.loads((out / "meta/info.json").read_text())
    assert info["video_path"] == VIDEO_PATH and info["fps"] == 30
    assert info["features"][IMAGE_KEY]["dtype"] == "video" and info["features"][IMAGE_KEY]["shape"] == [36, 64, 3]
    assert info["features"]["action"]["names"][5:] == ["command." + c for c in COMMAND_NAMES]
    counts = [len(f) for f in shown]
    assert len(set(counts)) > 10  # episodes of many lengths
    assert info["total_frames"] == sum(counts)
    data = pq.read_table(out / "data/chunk-000/file-000.parquet").to_pandas()
    assert IMAGE_KEY not in data.columns  # a video is no column of the data files
    episodes = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pandas()
    assert episodes["length"].tolist() == counts  # the frames the operator was shown, each
    key = f"videos/{IMAGE_KEY}"
    assert episodes[f"{key}/from_timestamp"].tolist() == pytest.approx(np.cumsum([0, *counts[:-1]]) / 30)
    assert episodes[f"{key}/to_timestamp"].tolist() == pytest.approx(np.cumsum(counts) / 30)
    table = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet")
    assert np.asarray(table.column(f"stats/{IMAGE_KEY}/mean").to_pylist()[0]).shape == (3, 1, 1)
    stats = json.loads((out / "meta/stats.json").read_text())
    assert np.asarray(stats[IMAGE_KEY]["std"]).shape == (3, 1, 1)
    with av.open(str(out / VIDEO_PATH.format(video_key=IMAGE_KEY, chunk_index=0, file_index=0))) as c:
        assert c.streams.video[0].codec_context.name == "h264"
        decoded = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
    assert len(decoded) == sum(counts)
    originals = [simplejpeg.decode_jpeg(j, colorspace="RGB") for f in shown for _, j in f]
    error = np.mean([np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(decoded, originals, strict=True)])
    assert error < 6.0  # the same pictures, through H.264
    held = 0.0
    for i, record in enumerate(records):
        video = recorded_video(record, tmp)
        assert video is not None
        rows = data[data["episode_index"] == i]
        state = np.stack(rows["observation.state"].to_numpy())
        assert np.allclose(state[:, :8], video.table.array("gripper"), atol=1e-6)  # the poses at each frame
        assert np.allclose(state[:, 8:11], video.table.array("camera"), atol=1e-6)
        action = np.stack(rows["action"].to_numpy())
        commands = video.table.array("command")
        assert np.allclose(action[:, 5:], commands[np.minimum(np.arange(len(rows)) + 1, len(rows) - 1)], atol=1e-6)
        held += float(np.abs(commands).sum())
        assert rows["timestamp"].to_numpy() == pytest.approx(np.arange(len(rows)) / 30, abs=1e-6)
    assert held > 0  # the operator's inputs are in the actions, not zeros


def test_a_record_without_video_exports_the_rows_as_before(recorded, capsys) -> None:
    tmp, records, _ = recorded
    jsonl = tmp / "mixed" / "records.jsonl"
    assert main(["export", "--db", str(tmp / "s.db"), "--out", str(jsonl)]) == 0
    seqs = read_sequences(jsonl).sequences
    assert all(recorded_video(s, jsonl.parent) is not None for s in seqs)  # the JSONL still finds the videos
    bare = json.loads(jsonl.read_text().splitlines()[0])
    del bare["meta"]["video"]
    jsonl.write_text("\n".join([json.dumps(bare), *jsonl.read_text().splitlines()[1:]]) + "\n")
    out = tmp / "mixed-ds"
    assert main(["export-lerobot", "--data", str(jsonl), "--out", str(out)]) == 0
    assert f"no video: 1 of {N} records have none" in capsys.readouterr().out
    info = json.loads((out / "meta/info.json").read_text())
    assert info["video_path"] is None and IMAGE_KEY not in info["features"]
    assert info["total_frames"] == sum(len(r.trajectory) for r in records)


@needs_lerobot
def test_lerobot_decodes_each_episodes_frames(recorded, tmp_path) -> None:  # pragma: no cover - needs lerobot
    """LeRobot's own loader (its "pyav" backend: scripts/lerobot-env) finds, for the first, a middle and the
    last frame of every episode, the frame the export wrote there, and that is the picture the operator saw."""
    tmp, _, shown = recorded
    out = tmp_path / "ds"
    assert main(["export", "--db", str(tmp / "s.db"), "--format", "lerobot", "--out", str(out)]) == 0
    counts = [len(f) for f in shown]
    starts = np.cumsum([0, *counts[:-1]])
    picks = sorted({int(s + j) for s, n in zip(starts, counts, strict=True) for j in (0, n // 2, n - 1)})
    frames = tmp_path / "frames.npy"
    got = run_lerobot(
        f"""
        import json
        import numpy as np
        from lerobot.datasets.lerobot_dataset import LeRobotDataset
        ds = LeRobotDataset("telecam/export", root={str(out)!r}, video_backend="pyav")
        items = [ds[i] for i in {picks!r}]
        pictures = [(it[{IMAGE_KEY!r}].permute(1, 2, 0).numpy() * 255).round().astype(np.uint8) for it in items]
        np.save({str(frames)!r}, np.stack(pictures))
        print(json.dumps({{"episodes": ds.num_episodes, "frames": ds.num_frames, "fps": ds.fps,
                          "episode": [int(it["episode_index"]) for it in items],
                          "frame": [int(it["frame_index"]) for it in items]}}))
    """,
        tmp_path,
    )
    assert (got["episodes"], got["frames"], got["fps"]) == (N, sum(counts), 30)
    episode = np.searchsorted(starts, picks, side="right") - 1
    assert got["episode"] == episode.tolist() and got["frame"] == (np.asarray(picks) - starts[episode]).tolist()
    with av.open(str(out / VIDEO_PATH.format(video_key=IMAGE_KEY, chunk_index=0, file_index=0))) as c:
        written = [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]
    loaded = np.load(frames)
    assert all(np.array_equal(loaded[k], written[i]) for k, i in enumerate(picks))  # the very frame, not a neighbour
    originals = [simplejpeg.decode_jpeg(j, colorspace="RGB") for f in shown for _, j in f]
    assert max(np.abs(loaded[k].astype(int) - originals[i].astype(int)).mean() for k, i in enumerate(picks)) < 6.0
