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


def _shifted(make_sequence, offset_m: float, moved_m: float, target_yaw: float = 0.0):
    """A state ``offset_m`` short of the target along world x, having moved ``moved_m`` along +y in the last second."""
    target = [0.1, -0.05, 0.025]
    at = [target[0] - offset_m, target[1], 0.1]
    came_from = [at[0], at[1] - moved_m, 0.1]
    seq = make_sequence(
        target={"position": target, "quaternion": quat_from_yaw(target_yaw).tolist(), "symmetry": 4},
        gripper={"position": at, "quaternion": [1.0, 0, 0, 0], "opening": 0.085},
        history=[[-1.0, *came_from, 1.0, 0, 0, 0], [-0.5, *came_from, 1.0, 0, 0, 0]],
    )
    return ManipulationState.of(seq)


@pytest.mark.parametrize(("size_m", "weight"), [(0.0, 0.0), (0.001, 0.05), (0.01, 0.5), (0.02, 1.0), (0.05, 1.0)])
def test_offset_and_heading_directions_are_weighed_by_their_size(make_sequence, size_m: float, weight: float) -> None:
    """A millimetre of offset or of tremor has a random direction: its features fade with its size
    (``OFFSET_SCALE_M`` for the offset, ``HEADING_SCALE_M`` for the motion, both 2 cm) instead of
    jumping to a unit vector. The offset is ``size_m``, the motion half of it (so the two scales
    cannot be swapped unnoticed)."""
    enc = encode_state(_shifted(make_sequence, size_m, size_m / 2), 2.0, 20)
    heading_weight = min(1.0, size_m / 2 / 0.02)
    assert np.linalg.norm(enc.offset) == pytest.approx(weight, abs=1e-6)
    assert np.linalg.norm(enc.heading) == pytest.approx(heading_weight, abs=1e-6)
    assert enc.state[7:9] == pytest.approx(enc.offset, abs=1e-6)  # the state carries the weighed offset
    rot = enc.frame[:2, :2]  # local -> world about z
    if weight:  # towards the target: world +x; the motion: world +y
        assert rot @ enc.offset / weight == pytest.approx([1.0, 0.0], abs=1e-6)
        assert rot @ enc.heading / heading_weight == pytest.approx([0.0, 1.0], abs=1e-6)
    # the candidate cosines are weighed alike: a view along +x (the offset) and one along +y (the motion)
    views = np.array([[np.sin(1.0), 0.0, np.cos(1.0)], [0.0, np.sin(1.0), np.cos(1.0)]])
    c = encode_candidates(enc, views)
    assert c[0, 4] == pytest.approx(weight, abs=1e-5) and c[1, 11] == pytest.approx(heading_weight, abs=1e-5)


@pytest.mark.parametrize("size_m", [0.003, 0.012, 0.05])
def test_weighed_directions_respect_the_targets_symmetry(make_sequence, size_m: float) -> None:
    """Turning a 4-fold target by quarter turns changes none of the inputs, the weighed offset and
    heading and the candidate features included."""
    views = np.array([[np.sin(0.9) * np.cos(a), np.sin(0.9) * np.sin(a), np.cos(0.9)] for a in (-0.5, 0.2, 1.1)])
    a = encode_state(_shifted(make_sequence, size_m, size_m / 3), 2.0, 20)
    for k in (1, 2, 3):
        b = encode_state(_shifted(make_sequence, size_m, size_m / 3, k * np.pi / 2), 2.0, 20)
        assert np.allclose(a.state, b.state, atol=1e-6) and np.allclose(a.offset, b.offset, atol=1e-9)
        assert np.allclose(a.heading, b.heading, atol=1e-9)
        assert np.allclose(encode_candidates(a, views), encode_candidates(b, views), atol=1e-6)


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
    pred = ViewpointPredictor(build_network(cfg), cfg, precision="fp32", search="full")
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
    p16 = ViewpointPredictor(pred.network, cfg, precision="bf16", search="full")
    z16, z32 = p16.logits(state), pred.logits(state)
    assert np.corrcoef(z16, z32)[0, 1] > 0.99
    assert p16.best(state)[0][0] in pred.best(state, 5)[0]  # its best candidate among float32's top 5


@pytest.mark.parametrize("variant", ["contrastive-2s", "contrastive-0s"])
def test_the_predictors_fast_path_equals_the_network(make_sequence, variant: str) -> None:
    """The folded state share, the packed layers and the state-as-bias give the network's own logits."""
    cfg = ModelConfig(variant=variant, hidden=(32, 32, 32))
    torch.manual_seed(2)
    net = build_network(cfg).eval()
    pred = ViewpointPredictor(net, cfg, precision="fp32")
    state = ManipulationState.of(make_sequence())
    enc = encode_state(state, cfg.history_s, cfg.history_steps, cfg.features, cfg.ablate)
    cand = torch.from_numpy(encode_candidates(enc, pred.candidates.directions))[None]
    with torch.no_grad():
        want = net(torch.from_numpy(enc.state)[None], torch.from_numpy(enc.motion)[None], cand)[0].numpy()
    assert pred.logits(state) == pytest.approx(want, abs=1e-5)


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


@pytest.fixture(scope="module")
def trained() -> tuple[ViewpointPredictor, list[ManipulationState]]:
    from telecam.operators import generate
    from telecam.training.config import TrainConfig
    from telecam.training.dataset import TrainingSet
    from telecam.training.loop import train_network

    cfg = ModelConfig(hidden=(64, 64, 64), motion_hidden=32, motion_dim=16)
    seqs = generate(120, seed=4)
    net = train_network(TrainingSet.build(seqs, cfg, along=0), cfg, TrainConfig(epochs=4, progress=False))
    return ViewpointPredictor(net, cfg, precision="fp32", search="full"), [ManipulationState.of(s) for s in seqs]


def test_the_coarse_search_finds_the_full_scans_view(trained) -> None:
    full, states = trained
    coarse = ViewpointPredictor(full.network, full.config, precision="fp32", search="coarse")
    same = [coarse.best(s)[0][0] == full.best(s)[0][0] for s in states]
    assert np.mean(same) >= 0.97
    assert all(coarse.best(s)[2] < 0.4 * len(coarse.candidates) for s in states[:5])
    top = coarse.predict(states[0], top_k=5)
    assert len(top) == 5 and [v.score for v in top] == sorted((v.score for v in top), reverse=True)


def test_int8_ranks_like_float32(trained) -> None:
    from telecam.model.precision import cpu_capability

    if not cpu_capability().int8:
        pytest.skip("no dynamically quantised linear layers in this PyTorch")
    full, states = trained
    q = ViewpointPredictor(full.network, full.config, precision="int8", search="full")
    assert q.precision == "int8" and not q.packed
    for s in states[:10]:
        assert np.corrcoef(q.logits(s), full.logits(s))[0, 1] > 0.99
