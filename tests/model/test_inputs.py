"""The input layouts (telecam's, the paper's) and each ablation of an engineered feature."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from telecam.data.state import ManipulationState
from telecam.errors import UnknownChoiceError
from telecam.model.config import ModelConfig
from telecam.model.features import ABLATIONS, encode_candidates, encode_state, input_dims
from telecam.model.network import build_network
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


@pytest.mark.parametrize("ablation", ABLATIONS)
def test_each_ablation_removes_its_feature_only(make_sequence, ablation: str) -> None:
    state = ManipulationState.of(make_sequence(task="place"))
    full, cut = encode_state(state, 2.0, 20), encode_state(state, 2.0, 20, ablate=(ablation,))
    assert cut.state.shape == (input_dims(ablate=(ablation,))[0],)
    changed = {
        "task": [15, 16], "opening": [14], "yaw": None, "canonical": None, "size_weighting": [7, 8], "cosines": [],
        "world": [17, 18],
    }[ablation]  # fmt: skip
    if ablation == "task":
        assert not cut.state[15:17].any()
    if ablation == "opening":
        assert cut.state[14] == 0
    if changed is not None:
        keep = np.setdiff1d(np.arange(19), changed)
        assert np.allclose(cut.state[keep], full.state[keep])
    dirs = np.eye(3)
    if ablation == "cosines":
        assert not encode_candidates(cut, dirs)[:, [4, 7]].any()
        assert np.allclose(encode_candidates(cut, dirs)[:, :4], encode_candidates(full, dirs)[:, :4])
    if ablation == "world":
        assert not cut.state[17:].any() and not encode_candidates(cut, dirs)[:, 5:7].any()
        assert np.allclose(encode_candidates(full, dirs)[:, 5:7], dirs[:, :2])
        assert np.allclose(full.state[17:], np.asarray(state.target.position[:2]) / 0.2)


def test_a_model_trains_and_predicts_on_every_layout(make_sequence) -> None:
    state = ManipulationState.of(make_sequence())
    for cfg in (ModelConfig(features="paper", hidden=(16, 16)), ModelConfig(ablate=("yaw", "task"), hidden=(16, 16))):
        torch.manual_seed(0)
        pred = ViewpointPredictor(build_network(cfg), cfg, precision="fp32", search="full")
        assert len(pred.predict(state, 3)) == 3
    assert ModelConfig.from_json(ModelConfig(ablate=("yaw",)).to_json()).ablate == ("yaw",)


def test_unknown_layouts_and_ablations_are_refused() -> None:
    with pytest.raises(UnknownChoiceError, match="unknown input layout 'mine'; choose one of: paper, telecam"):
        ModelConfig(features="mine")
    with pytest.raises(UnknownChoiceError, match="unknown ablation 'colour'"):
        ModelConfig(ablate=("colour",))
    with pytest.raises(UnknownChoiceError, match="input layout for ablations"):
        ModelConfig(features="paper", ablate=("yaw",))
