"""The input layouts (telecam's, the paper's) and each ablation of an engineered feature."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.data.state import ManipulationState
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import spherical_to_directions
from telecam.model.config import ModelConfig
from telecam.model.features import ABLATIONS, CANDIDATE_DIM, encode_candidates, encode_state, input_dims
from telecam.model.predictor import ViewpointPredictor


def test_the_paper_layout_is_the_papers_inputs(make_sequence) -> None:
    state = ManipulationState.of(make_sequence())
    enc = encode_state(state, 2.0, 20, "paper")
    tele = encode_state(state, 2.0, 20)
    assert enc.state.shape == (13,) and np.allclose(enc.state[:7], tele.state[:7])  # view, radius, position
    local = enc.state[7:].reshape(2, 3)  # the gripper's x and y axes in the frame: orthonormal
    assert np.allclose(local @ local.T, np.eye(2), atol=1e-6)
    dirs = np.eye(3)
    assert np.allclose(encode_candidates(enc, dirs), dirs @ enc.frame)  # a candidate is its direction
    assert np.array_equal(enc.motion, tele.motion)


def _busy_state(make_sequence) -> ManipulationState:
    """A state in which every engineered feature is at work: a yawed cube seen from outside the
    first symmetry sector, the gripper 1 cm off centre (below the 2 cm scale) and yawed, moving
    sideways by 1.2 cm over the history (below its scale too), a place."""
    from telecam.geometry import quat_from_yaw, spherical_to_directions

    target = np.array([0.12, -0.07, 0.025])
    view = spherical_to_directions(np.radians([55.0]), np.radians([70.0]))[0]
    seq = make_sequence(
        task="place",
        target={"position": target.tolist(), "quaternion": quat_from_yaw(0.3).tolist(), "symmetry": 4},
        gripper={"position": [0.11, -0.066, 0.09], "quaternion": quat_from_yaw(0.9).tolist(), "opening": 0.05},
        history=[[-1.5, 0.11, -0.078, 0.1, *quat_from_yaw(0.7)], [-0.5, 0.11, -0.072, 0.095, *quat_from_yaw(0.8)]],
        trajectory=[[0.0, *(target + 0.6 * view).round(6)], [1.0, *(target + 0.6 * view[::-1] * [1, 1, 1]).round(6)]],
        sources=["manual", "manual"],
    )
    return ManipulationState.of(seq)


# which state columns each ablation may change (None: the layout's width changes, or all of them may)
STATE_COLUMNS = {"task": [15, 16], "opening": [14], "size_weighting": [7, 8], "cosines": [], "world": [17, 18],
                 "sines": [], "axis": [], "yaw": None, "canonical": None}  # fmt: skip
# the offset's and the heading's cosines and sines; the sides; the fingers' axis
CANDIDATE_COLUMNS = {"cosines": [4, 8, 11, 12], "world": [5, 6], "size_weighting": [4, 8, 11, 12],
                     "sines": [7, 8, 12], "axis": [9, 10], "canonical": None}  # fmt: skip


@pytest.mark.parametrize("ablation", ABLATIONS)
def test_each_ablation_changes_its_own_inputs_and_no_others(make_sequence, ablation: str) -> None:
    state = _busy_state(make_sequence)
    full, cut = encode_state(state, 2.0, 20), encode_state(state, 2.0, 20, ablate=(ablation,))
    assert cut.state.shape == (input_dims(ablate=(ablation,))[0],)
    dirs = spherical_to_directions(np.radians([40.0, 60.0, 75.0]), np.radians([-30.0, 20.0, 80.0]))
    c_full, c_cut = encode_candidates(full, dirs), encode_candidates(cut, dirs)
    cols = STATE_COLUMNS[ablation]
    if cols is not None:
        keep = np.setdiff1d(np.arange(19), cols)
        assert np.allclose(cut.state[keep], full.state[keep])
        if cols:
            assert not np.allclose(cut.state[cols], full.state[cols])  # it did change them
    cand = CANDIDATE_COLUMNS.get(ablation, [])
    if cand is not None:
        keep = np.setdiff1d(np.arange(CANDIDATE_DIM), cand)
        assert np.allclose(c_cut[:, keep], c_full[:, keep])
        if cand:
            assert not np.allclose(c_cut[:, cand], c_full[:, cand])
    if ablation == "task":
        assert not cut.state[15:17].any()
    elif ablation == "opening":
        assert cut.state[14] == 0
    elif ablation == "cosines":
        assert not c_cut[:, [4, 8, 11, 12]].any()
    elif ablation == "sines":
        assert not c_cut[:, [7, 8, 12]].any()
    elif ablation == "axis":  # cos 2a, sin 2a: a point on the unit circle, zero without the axis
        assert np.allclose(np.hypot(c_full[:, 9], c_full[:, 10]), 1.0) and not c_cut[:, 9:11].any()
    elif ablation == "world":
        assert not cut.state[17:].any() and not c_cut[:, 5:7].any()
        assert np.allclose(c_full[:, 5:7], dirs[:, :2]) and np.allclose(
            full.state[17:], state.target.position[:2] / 0.2
        )
    elif ablation == "size_weighting":  # unit directions instead of min(1, size / 2 cm)
        assert np.linalg.norm(cut.offset) == pytest.approx(1.0) and np.linalg.norm(full.offset) < 0.9
    elif ablation == "canonical":  # the target's own frame: not the canonical one here
        assert not np.allclose(cut.frame, full.frame)
    elif ablation == "yaw":  # the gripper's plain orientation (6) instead of the 4 symmetric yaw features
        axes = cut.state[10:16].reshape(2, 3)  # after view 3, radius 1, position 3, offset 2 + 1
        assert np.allclose(axes @ axes.T, np.eye(2), atol=1e-6)
        assert np.allclose(cut.state[16:], full.state[14:])


def test_a_model_trains_and_predicts_on_every_layout(make_sequence) -> None:
    from telecam.operators import generate
    from telecam.training.config import TrainConfig
    from telecam.training.dataset import TrainingSet
    from telecam.training.loop import train_network

    seqs = generate(24, seed=2)
    state = ManipulationState.of(seqs[0])
    for cfg in (ModelConfig(features="paper", hidden=(16, 16)), ModelConfig(ablate=("yaw", "task"), hidden=(16, 16))):
        net = train_network(TrainingSet.build(seqs, cfg, along=0), cfg, TrainConfig(epochs=1, progress=False))
        pred = ViewpointPredictor(net, cfg, precision="fp32", search="full")
        assert len(pred.predict(state, 3)) == 3
    assert ModelConfig.from_json(ModelConfig(ablate=("yaw",)).to_json()).ablate == ("yaw",)


def test_unknown_layouts_and_ablations_are_refused() -> None:
    with pytest.raises(UnknownChoiceError, match="unknown input layout 'mine'; choose one of: paper, telecam"):
        ModelConfig(features="mine")
    with pytest.raises(UnknownChoiceError, match="unknown ablation 'colour'"):
        ModelConfig(ablate=("colour",))
    with pytest.raises(ConfigError, match="--ablate applies to the telecam inputs only"):
        ModelConfig(features="paper", ablate=("yaw",))


def test_the_default_leaves_out_what_failed_the_ablation() -> None:
    from telecam.model.features import DEFAULT_ABLATE

    assert ModelConfig().ablate == DEFAULT_ABLATE == ("axis", "sines", "size_weighting", "world")
    assert ModelConfig(features="paper").ablate == ()  # the paper's layout has no engineered features
    assert ModelConfig(ablate=()).ablate == ()  # every feature in
