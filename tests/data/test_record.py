"""Validation of telecam-sequence v1: one test per kind of bad record."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from telecam.data import ControlSequence, ManipulationState, read_sequences, record_attempt, write_sequences
from telecam.errors import DataError


def test_valid_record_round_trips(make_record, tmp_path: Path) -> None:
    seq = ControlSequence.from_dict(make_record())
    again = ControlSequence.from_dict(json.loads(json.dumps(seq.to_dict())))
    assert again.to_dict() == seq.to_dict()
    assert seq.camera_offsets.shape == (3, 3)
    assert np.linalg.norm(seq.final_offset) == pytest.approx(0.6, abs=1e-5)
    write_sequences(tmp_path / "a.jsonl", [seq])
    assert read_sequences(tmp_path / "a.jsonl").sequences[0].to_dict() == seq.to_dict()


def test_a_failed_write_leaves_the_old_file_and_no_partial_one(make_record, tmp_path: Path) -> None:
    seq = ControlSequence.from_dict(make_record())
    path = tmp_path / "a.jsonl"
    write_sequences(path, [seq])

    def failing():
        yield seq
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space left"):
        write_sequences(path, failing())
    assert [p.name for p in tmp_path.iterdir()] == ["a.jsonl"] and len(read_sequences(path).sequences) == 1


def _bad(make_record, **fields):
    return make_record(**fields)


BAD = {
    "missing field": (lambda r: r.pop("gripper"), "gripper", "missing"),
    "missing nested field": (lambda r: r["target"].pop("symmetry"), "target.symmetry", "missing"),
    "unknown field": (lambda r: r.update(colour="red"), "colour", "unknown field"),
    "wrong type": (lambda r: r.update(success="yes"), "success", "true or false"),
    "wrong length": (lambda r: r["target"].update(position=[0, 0]), "target.position", "3 numbers"),
    "string number": (lambda r: r["gripper"].update(position=[0, "a", 0]), "gripper.position", "numbers"),
    "NaN": (lambda r: r["trajectory"][1].__setitem__(2, math.nan), "trajectory", "finite"),
    "infinity": (lambda r: r["gripper"].update(opening=math.inf), "gripper.opening", "finite"),
    "non-unit quaternion": (lambda r: r["target"].update(quaternion=[1, 1, 0, 0]), "target.quaternion", "unit"),
    "non-unit history quaternion": (lambda r: r["history"][0].__setitem__(4, 2.0), "history[0]", "unit"),
    "t out of order": (lambda r: r["trajectory"][2].__setitem__(0, 0.2), "trajectory", "time order"),
    "history after request": (lambda r: r["history"][1].__setitem__(0, 0.5), "history", "<= 0"),
    "trajectory not from 0": (lambda r: r["trajectory"][0].__setitem__(0, 0.1), "trajectory", "t=0"),
    "empty trajectory": (lambda r: r.update(trajectory=[], sources=None), "trajectory", "empty"),
    "bad row width": (lambda r: r["trajectory"].__setitem__(1, [0.5, 1.0]), "trajectory", "row 1"),
    "unknown version": (lambda r: r.update(version=2), "version", "unknown version"),
    "wrong format": (lambda r: r.update(format="other"), "format", "telecam-sequence"),
    "unknown task": (lambda r: r.update(task="throw"), "task", "pick, place"),
    "bad symmetry": (lambda r: r["target"].update(symmetry=0), "target.symmetry", ">= 1"),
    "negative opening": (lambda r: r["gripper"].update(opening=-0.01), "gripper.opening", ">= 0"),
    "sources length": (lambda r: r.update(sources=["auto"]), "sources", "one per trajectory row"),
    "unknown source": (lambda r: r.update(sources=["auto", "robot", "auto"]), "sources", "auto, manual"),
    "empty id": (lambda r: r.update(id=""), "id", "non-empty"),
    "camera at target": (
        lambda r: r["trajectory"][1].__setitem__(slice(1, 4), [0.1, -0.05, 0.025]),
        "trajectory",
        "coincides",
    ),
    "meta not object": (lambda r: r.update(meta=[1]), "meta", "object"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_record_names_field_and_reason(make_record, kind: str) -> None:
    mutate, field, reason = BAD[kind]
    rec = make_record()
    mutate(rec)
    rec = {k: v for k, v in rec.items() if v is not None}
    with pytest.raises(DataError) as err:
        ControlSequence.from_dict(rec)
    assert err.value.field == field
    assert reason in str(err.value)
    assert "\n" not in str(err.value)


def test_reader_names_file_and_line(make_record, tmp_path: Path) -> None:
    path = tmp_path / "d.jsonl"
    bad = make_record(id="b")
    bad["target"]["quaternion"] = [2, 0, 0, 0]
    lines = [json.dumps(make_record(id="a")), "", "{not json", json.dumps(bad), json.dumps(make_record(id="a"))]
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(DataError, match=r"d\.jsonl:3: not valid JSON"):
        read_sequences(path)
    result = read_sequences(path, skip_invalid=True)
    assert [s.id for s in result.sequences] == ["a"]
    assert [str(e).split(": ")[0].rsplit(":", 1)[1] for e in result.skipped] == ["3", "4", "5"]
    assert "target.quaternion" in str(result.skipped[1])
    assert "duplicate id" in str(result.skipped[2])


def test_missing_file_is_a_data_error(tmp_path: Path) -> None:
    with pytest.raises(DataError, match="cannot read"):
        read_sequences(tmp_path / "nope.jsonl")


def test_record_attempt_is_the_one_writer(make_sequence) -> None:
    seq = make_sequence()
    state = ManipulationState.of(seq)
    assert state.view_offset == pytest.approx(seq.camera_offsets[0])
    again = record_attempt(state, seq.trajectory, success=True, id="x", sources=seq.sources, meta={"a": 1})
    assert again.to_dict() | {"id": seq.id, "meta": seq.meta} == seq.to_dict()
    with pytest.raises(DataError, match="t=0"):
        record_attempt(state, seq.trajectory + np.array([1.0, 0, 0, 0]), success=False, id="y")
