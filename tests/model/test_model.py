import json
from pathlib import Path

import numpy as np
import pytest
import torch

from telecam.data import ManipulationState, Target
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import quat_from_yaw
from telecam.model.api import Predictor
from telecam.model.checkpoint import load_checkpoint, save_checkpoint
from telecam.model.config import VARIANTS, ModelConfig
from telecam.model.features import encode_candidates, encode_state
from telecam.model.network import build_network
from telecam.model.predictor import ViewpointPredictor


def _rotated(state: ManipulationState, quarter_turns: int) -> ManipulationState:
    """The same state with the (4-fold symmetric) target turned by quarter turns."""
    assert np.allclose(state.target.quaternion, [1, 0, 0, 0])  # the fixture's target is unrotated
    t = Target(state.target.position, quat_from_yaw(quarter_turns * np.pi / 2), state.target.symmetry)
    return ManipulationState(state.task, t, state.gripper, state.history, state.camera)


def test_features_respect_the_targets_symmetry(make_sequence) -> None:
    state = ManipulationState.of(make_sequence())
    a = encode_state(state, 2.0, 20)
    for k in (1, 2, 3):
        b = encode_state(_rotated(state, k), 2.0, 20)
        assert np.allclose(a.state, b.state, atol=1e-6) and np.allclose(a.motion, b.motion, atol=1e-6)
        assert np.allclose(a.frame, b.frame, atol=1e-9)


def test_features_are_in_the_target_frame(make_sequence) -> None:
    state = ManipulationState.of(make_sequence())
    enc = encode_state(state, 2.0, 20)
    # the view's local azimuth lies in the canonical sector
    assert abs(np.arctan2(enc.view[1], enc.view[0])) <= np.pi / 4 + 1e-9
    c = encode_candidates(enc, np.array([state.view_offset / np.linalg.norm(state.view_offset)]))
    assert c[0, :3] == pytest.approx(enc.view, abs=1e-6) and c[0, 3] == pytest.approx(1.0, abs=1e-6)
    # motion: the history descended 5 cm in the last second -> positive z displacement in the past
    assert enc.motion.reshape(20, 4)[0, 2] > 0


@pytest.mark.parametrize(("dx_m", "weight"), [(0.0, 0.0), (0.001, 0.05), (0.01, 0.5), (0.02, 1.0), (0.05, 1.0)])
def test_offset_and_heading_directions_are_weighed_by_their_size(make_sequence, dx_m: float, weight: float) -> None:
    """A millimetre of offset or of tremor has a random direction: its features fade with its size
    (a fixed share of ``OFFSET_SCALE_M`` / ``HEADING_SCALE_M``, 2 cm) instead of jumping to a unit vector."""
    target = [0.1, -0.05, 0.025]
    at = [target[0] - dx_m, target[1], 0.1]  # dx_m short of the target along x
    came_from = [at[0] - dx_m, at[1], 0.1]  # and moved dx_m along x in the last second
    seq = make_sequence(
        gripper={"position": at, "quaternion": [1.0, 0, 0, 0], "opening": 0.085},
        history=[[-1.0, *came_from, 1.0, 0, 0, 0], [-0.5, *came_from, 1.0, 0, 0, 0]],
    )
    enc = encode_state(ManipulationState.of(seq), 2.0, 20)
    assert np.linalg.norm(enc.offset) == pytest.approx(weight, abs=1e-6)
    assert np.linalg.norm(enc.heading) == pytest.approx(weight, abs=1e-6)
    if weight:  # both point along world +x, towards the target
        world = enc.frame[:2, :2] @ enc.offset / weight
        assert world == pytest.approx([1.0, 0.0], abs=1e-6)
        assert enc.frame[:2, :2] @ enc.heading / weight == pytest.approx([1.0, 0.0], abs=1e-6)


def test_config_validates_and_round_trips() -> None:
    with pytest.raises(UnknownChoiceError, match="contrastive-2s"):
        ModelConfig(variant="big")
    with pytest.raises(ConfigError):
        ModelConfig(hidden=())
    cfg = ModelConfig(variant="regression", hidden=(8, 8))
    assert ModelConfig.from_json(json.loads(cfg.dumps())) == cfg


@pytest.mark.parametrize("variant", VARIANTS)
def test_checkpoint_round_trip(tmp_path: Path, variant: str) -> None:
    cfg = ModelConfig(variant=variant, hidden=(16, 16, 16), motion_hidden=8, motion_dim=4)
    torch.manual_seed(0)
    net = build_network(cfg)
    save_checkpoint(tmp_path, net, cfg, {"version": 3})
    net2, cfg2, info = load_checkpoint(tmp_path)
    assert cfg2 == cfg and info["version"] == 3
    for (k, v), (k2, v2) in zip(net.state_dict().items(), net2.state_dict().items(), strict=True):
        assert k == k2 and torch.equal(v, v2)
    assert (tmp_path / "model.safetensors").read_bytes()[:8] != b"\x80\x04\x95"  # not a pickle


def test_checkpoint_errors(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="not a telecam checkpoint"):
        load_checkpoint(tmp_path)
    cfg = ModelConfig(hidden=(16, 16))
    save_checkpoint(tmp_path, build_network(cfg), cfg)
    doc = json.loads((tmp_path / "config.json").read_text())
    doc["model"]["hidden"] = [32, 32]
    (tmp_path / "config.json").write_text(json.dumps(doc))
    with pytest.raises(ConfigError, match="do not fit"):
        load_checkpoint(tmp_path)


@pytest.mark.parametrize("variant", VARIANTS)
def test_predictor_ranks_feasible_views(make_sequence, variant: str) -> None:
    cfg = ModelConfig(variant=variant, hidden=(32, 32, 32))
    torch.manual_seed(1)
    pred = ViewpointPredictor(build_network(cfg), cfg, bf16=False)
    assert isinstance(pred, Predictor)
    state = ManipulationState.of(make_sequence())
    views = pred.predict(state, top_k=5)
    assert len(views) == 5
    scores = [v.score for v in views]
    assert scores == sorted(scores, reverse=True) and all(0 <= s <= 1 for s in scores)
    for v in views:
        assert bool(cfg.region.contains(v.view.theta, v.view.phi))
        assert np.linalg.norm(v.position - state.target.position) == pytest.approx(0.6)
    # bfloat16 (the fast path) ranks like float32 on the same network
    p16 = ViewpointPredictor(pred.network, cfg, bf16=True)
    z16, z32 = p16.logits(state), pred.logits(state)
    assert np.corrcoef(z16, z32)[0, 1] > 0.99
    assert p16.predict(state, 1)[0].view in [v.view for v in views]


def test_motion_resampling_matches_linear_interpolation(make_sequence) -> None:
    from telecam.data import Gripper
    from telecam.geometry import quat_to_yaw

    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(-2.5, -0.01, 30))
    yaw = np.cumsum(rng.normal(0, 0.3, 30))
    pos = np.cumsum(rng.normal(0, 0.01, (30, 3)), axis=0)
    hist = np.column_stack([t, pos, quat_from_yaw(yaw)])
    base = ManipulationState.of(make_sequence())
    g = Gripper([0.0, 0.0, 0.1], quat_from_yaw(0.4), 0.08)
    state = ManipulationState(base.task, base.target, g, hist, base.camera)
    enc = encode_state(state, 2.0, 20)
    times = -2.0 + 2.0 * np.arange(20) / 20
    tt = np.append(t, 0.0)
    pp = np.vstack([pos, g.position]) - g.position
    yy = np.unwrap(np.append(quat_to_yaw(quat_from_yaw(yaw)), 0.4))
    ref = np.stack([np.interp(times, tt, pp[:, k]) for k in range(3)], axis=1) @ enc.frame / 0.05
    got = enc.motion.reshape(20, 4)
    assert got[:, :3] == pytest.approx(ref, abs=1e-4)
    assert got[:, 3] == pytest.approx(np.interp(times, tt, yy - yy[-1]), abs=1e-5)
    # an empty history gives no motion
    st = ManipulationState(base.task, base.target, g, np.zeros((0, 8)), base.camera)
    assert not encode_state(st, 2.0, 20).motion.any()


def test_checkpoint_of_another_feature_layout_is_refused(tmp_path: Path) -> None:
    cfg = ModelConfig(hidden=(16, 16))
    save_checkpoint(tmp_path, build_network(cfg), cfg)
    doc = json.loads((tmp_path / "config.json").read_text())
    doc["features"] = 1
    (tmp_path / "config.json").write_text(json.dumps(doc))
    with pytest.raises(ConfigError, match="input features v1"):
        load_checkpoint(tmp_path)
