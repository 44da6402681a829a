"""The operator's video, recorded: the frames shown, their rows, the meta reference, the budget, --no-video."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from telecam.cli import build_parser
from telecam.cli.fields import config_kwargs
from telecam.data.video import VideoRef, read_jpegs, recorded_video, videos_folder
from telecam.errors import DataError
from telecam.station.config import StationConfig
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor, record_attempts


def test_a_recorded_attempt_keeps_the_frames_shown_with_their_times_and_poses(tmp_path) -> None:
    records, shown, store, notices = record_attempts(tmp_path, attempts=2)
    assert len(records) == 2 and notices == []
    for record, frames in zip(records, shown, strict=True):
        video = recorded_video(record, tmp_path)
        assert video is not None and video.path.name == f"{record.id}.mkv"
        jpegs = read_jpegs(video.path)
        assert len(jpegs) == len(frames) == video.ref.frames == len(video.table)  # every frame shown, no other
        assert [j for _, j in jpegs] == [jpeg for _, jpeg in frames]  # the stream's own bytes
        stamps = [h.time_ms for h, _ in frames]
        assert video.table.wall_ms == pytest.approx(stamps, abs=1e-3)
        assert [p for p, _ in jpegs] == [round(s - stamps[0]) for s in stamps]  # pts: ms from the first frame
        t = video.table.array("t")
        assert t[0] < 0.0 <= t[-1] <= record.duration + 1e-6  # the record's clock: frames before the request too
        assert np.all(np.diff(t) > 0)
        assert video.table.gripper[-1][:3] == pytest.approx(record.gripper.position.tolist(), abs=1e-6)
        assert video.table.camera[-1] == pytest.approx(record.trajectory[-1, 1:].tolist(), abs=1e-6)
        assert video.ref.bytes == sum(len(j) for _, j in frames)
    assert sorted(p.name for p in store.folder.iterdir()) == sorted(
        n for r in records for n in (f"{r.id}.mkv", f"{r.id}.frames.json")
    )  # the abandoned trials' frames left nothing
    store.discard(records[0].meta["video"])  # what the station does when the database refuses the record
    store.flush()
    assert sorted(p.name for p in store.folder.iterdir()) == [f"{records[1].id}.frames.json", f"{records[1].id}.mkv"]


def test_the_meta_reference_validates_and_a_bad_one_names_the_field(tmp_path) -> None:
    (record,), _, _, _ = record_attempts(tmp_path, attempts=1)
    ref = VideoRef.model_validate(record.meta["video"])
    assert ref.file == f"s.db.videos/{record.id}.mkv" and ref.codec == "mjpeg"
    assert json.loads(json.dumps(record.to_dict()))["meta"]["video"] == record.meta["video"]
    bad = [({"frames": 0}, "frames"), ({"codec": "h265"}, "codec"), ({"extra": 1}, "extra"),
           ({"frames": ref.frames + 1}, "frames"), ({"file": "s.db.videos/none.mkv"}, "no such file")]  # fmt: skip
    for change, said in bad:
        broken = replace(record, meta={**record.meta, "video": {**record.meta["video"], **change}})
        with pytest.raises(DataError, match=said) as e:
            recorded_video(broken, tmp_path)
        assert record.id in str(e.value) and "meta.video" in str(e.value)
    assert recorded_video(replace(record, meta={}), tmp_path) is None


def test_the_budget_stops_recording_with_a_notice_and_collection_goes_on(tmp_path, caplog) -> None:
    records, _, store, notices = record_attempts(tmp_path, attempts=2, budget_mb=0.004)  # a few small frames
    assert len(records) == 2  # both attempts recorded
    assert all("video" not in r.meta for r in records)
    assert store.stopped is not None and len(notices) == 1 and "budget of 0.004 MB is reached" in notices[0]
    assert "video recording stopped" in caplog.text
    assert list(store.folder.iterdir()) == []  # the attempt under way lost its frames


def test_a_folder_already_over_the_budget_records_nothing(tmp_path) -> None:
    folder = videos_folder(tmp_path / "s.db")
    folder.mkdir()
    (folder / "old.mkv").write_bytes(b"x" * 5000)
    (folder / "attempt-1.mkv.part").write_bytes(b"x" * 100)  # an attempt under way when the station stopped
    config = StationConfig(db=tmp_path / "s.db", video_budget_mb=0.004)
    station = Station(config, FixedPredictor([]), 0)
    try:
        assert station.videos is not None and station.videos.stopped is not None
        assert "already holds" in station.stats()["video"]["stopped"]
    finally:
        station.stop()
    assert [p.name for p in folder.iterdir()] == ["old.mkv"]


def test_no_video_records_none(tmp_path) -> None:
    args = build_parser().parse_args(["serve", "--no-video", "--video-budget-mb", "10", "--db", str(tmp_path / "s.db")])
    config = StationConfig(**config_kwargs(StationConfig, args))
    assert config.video is False and config.video_budget_mb == 10.0
    station = Station(config, FixedPredictor([]), 0)
    try:
        assert station.videos is None and station.stats()["video"] is None
        assert station._new_handle("S" * 22).session.video is None
    finally:
        station.stop()
    assert not videos_folder(config.db).exists()
    with pytest.raises(Exception, match="video_budget_mb"):
        StationConfig(video_budget_mb=-1.0)
