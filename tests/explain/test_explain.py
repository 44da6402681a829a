"""The picture of the model's mind: the scores drawn, the marked chosen view is the predictor's
(the argmax refined), the CLI and its refusals, and the Rerun recording."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from telecam.cli import main
from telecam.data.jsonl import write_sequences
from telecam.data.state import ManipulationState
from telecam.explain import equal_area, explain, explanation_figure, plot_explanation
from telecam.model.checkpoint import save_checkpoint
from telecam.model.config import ModelConfig
from telecam.model.network import build_network
from telecam.model.predictor import ViewpointPredictor
from telecam.operators import generate


@pytest.fixture(scope="module")
def model_dir(tmp_path_factory):
    torch.manual_seed(0)
    cfg = ModelConfig(hidden=(32, 32, 32), motion_hidden=16, motion_dim=8)
    out = tmp_path_factory.mktemp("model")
    save_checkpoint(out, build_network(cfg), cfg)
    return out


@pytest.fixture(scope="module")
def records():
    return generate(6, seed=1)


def _line(fig, label):
    (line,) = [ln for ln in fig.axes[0].lines if ln.get_label() == label]
    return np.column_stack([line.get_xdata(), line.get_ydata()])


def test_marked_chosen_view_is_the_predictors_refined_argmax(model_dir, records) -> None:
    predictor = ViewpointPredictor.load(model_dir, precision="fp32", search="full")
    for seq in records:
        e = explain(predictor, seq, alternatives=3)
        scores = predictor.scores(ManipulationState.of(seq))
        assert e.chosen == int(np.argmax(scores)) and np.allclose(e.scores, scores)
        best = predictor.predict(ManipulationState.of(seq))[0]
        assert e.chosen_view.degrees == pytest.approx(best.view.degrees, abs=1e-9)  # the refined view
        assert e.chosen not in e.alternatives and len(e.alternatives) <= 3
        assert all(e.scores[a] <= e.scores[e.chosen] for a in e.alternatives)
        fig = explanation_figure(e)
        chosen = _line(fig, "chosen")
        want = equal_area(np.array([e.view[0]]), np.array([e.view[1]]))
        np.testing.assert_allclose(chosen, want, atol=1e-12)
        np.testing.assert_allclose(_line(fig, "final"), equal_area(e.path[-1:, 0], e.path[-1:, 1]), atol=1e-12)
        np.testing.assert_allclose(_line(fig, "current"), equal_area(e.path[:1, 0], e.path[:1, 1]), atol=1e-12)
        if e.alternatives:
            alts = equal_area(e.theta[list(e.alternatives)], e.phi[list(e.alternatives)])
            np.testing.assert_allclose(_line(fig, "alternatives"), alts, atol=1e-12)


def test_alternatives_are_apart(model_dir, records) -> None:
    predictor = ViewpointPredictor.load(model_dir, precision="fp32", search="full")
    e = explain(predictor, records[0], alternatives=4, min_separation_deg=25.0)
    marked = [e.chosen, *e.alternatives]
    d = predictor.candidates.directions[marked]
    angles = np.degrees(np.arccos(np.clip(d @ d.T, -1, 1)))
    assert np.all(angles[~np.eye(len(marked), dtype=bool)] >= 25.0 - 1e-9)


def test_cli_writes_the_picture_and_refuses_an_unknown_id(tmp_path, model_dir, records, capsys) -> None:
    data = tmp_path / "r.jsonl"
    write_sequences(data, records)
    out = tmp_path / "pics" / "view.png"
    assert main(["explain", "--model", str(model_dir), "--data", str(data), "--id", records[2].id,
                 "--out", str(out)]) == 0  # fmt: skip
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert f"{records[2].id}: chosen theta" in capsys.readouterr().out
    assert main(["explain", "--model", str(model_dir), "--data", str(data), "--id", "nope",
                 "--out", str(tmp_path / "x.png")]) == 2  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert "no record with id 'nope'; its ids are: " in err and "\n" not in err
    assert not (tmp_path / "x.png").exists()
    assert main(["explain", "--model", str(model_dir), "--data", str(data), "--id", records[0].id]) == 2
    assert "give --out" in capsys.readouterr().err


def test_plot_writes_a_png(tmp_path, model_dir, records) -> None:
    predictor = ViewpointPredictor.load(model_dir, precision="fp32", search="full")
    path = plot_explanation(explain(predictor, records[1], alternatives=0), tmp_path / "a.png")
    assert path.stat().st_size > 10_000


def test_rerun_recording_of_several_attempts(tmp_path, model_dir, records) -> None:
    pytest.importorskip("rerun", reason="rerun-sdk is the 'rerun' extra (pip install -e '.[rerun]')")
    data = tmp_path / "r.jsonl"
    write_sequences(data, records)
    rrd = tmp_path / "out.rrd"
    ids = [s.id for s in records[:3]]
    assert main(["explain", "--model", str(model_dir), "--data", str(data), "--id", *ids, "--rerun", str(rrd)]) == 0
    assert rrd.stat().st_size > 20_000
    blob = rrd.read_bytes()
    assert all(i.encode() in blob for i in ids)


def test_rerun_recording_logs_the_operators_video(tmp_path, model_dir, capsys) -> None:
    pytest.importorskip("rerun", reason="rerun-sdk is the 'rerun' extra (pip install -e '.[rerun]')")
    from rerun.chunk import RrdReader

    from tests.station.station_helpers import record_attempts

    recs, shown, _, _ = record_attempts(tmp_path, attempts=1)
    data = tmp_path / "r.jsonl"
    write_sequences(data, recs)
    rrd = tmp_path / "video.rrd"
    args = ["explain", "--model", str(model_dir), "--data", str(data), "--id", recs[0].id, "--rerun", str(rrd)]
    assert main(args) == 0
    assert "1 with the operator's video" in capsys.readouterr().out
    frames = []
    for chunk in RrdReader(rrd).stream():
        if chunk.entity_path == f"/attempts/{recs[0].id}/video":
            batch = chunk.to_record_batch()
            frames += [bytes(b[0]) for b in batch.column("EncodedImage:blob").to_pylist()]
    assert frames == [jpeg for _, jpeg in shown[0]]  # every frame shown, as it was
