"""The pre-packed inference copy of the trunk: same outputs as the eager layers, and a fallback."""

from __future__ import annotations

import pytest
import torch
from torch import nn

from telecam.model.packed import PackedLinear, PackedMLP


def _stack(seed: int = 0) -> nn.Sequential:
    torch.manual_seed(seed)
    return nn.Sequential(nn.Linear(64, 48), nn.ReLU(), nn.Linear(48, 48), nn.ReLU(), nn.Linear(48, 1))


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
def test_packed_stack_matches_the_float32_layers(dtype: torch.dtype) -> None:
    net = _stack()
    x = torch.randn(37, 64, generator=torch.Generator().manual_seed(1))
    with torch.inference_mode():
        want = net(x)
        got = PackedMLP(net, batch=37, dtype=dtype)(x).float()
    assert got.shape == (37, 1)
    tol = 1e-5 if dtype == torch.float32 else 0.03
    assert float((got - want).abs().max()) <= tol * float(want.abs().max())


def _fused_works(layer: nn.Linear, batch: int, dtype: torch.dtype) -> bool:
    """Whether oneDNN's pre-packed fused linear runs here and reproduces the plain layer."""
    w = layer.weight.detach().to(dtype)
    b = layer.bias.detach().to(dtype)
    x = torch.randn(batch, w.shape[1], generator=torch.Generator().manual_seed(3)).to(dtype)
    try:
        with torch.inference_mode():
            got = torch.ops.mkldnn._linear_pointwise(
                x, torch.ops.mkldnn._reorder_linear_weight(w, batch), b, "none", [], ""
            )
    except (RuntimeError, AttributeError):
        return False
    want = nn.functional.linear(x.float(), w.float(), b.float())
    return float((got.float() - want).abs().max()) <= 0.05 * float(want.abs().max())


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
def test_the_fused_path_is_used_exactly_where_it_works(dtype: torch.dtype) -> None:
    """On every CPU: the packed operators run where they work here (AMX, AVX-512 or AVX2 alike),
    and the plain layers where they do not; either way the outputs are the plain layers' (above)."""
    net = _stack()
    mlp = PackedMLP(net, batch=16, dtype=dtype)
    assert mlp.layers[0].packed == _fused_works(net[0], 16, dtype)


def test_falls_back_to_the_eager_layers(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object) -> None:
        raise RuntimeError("no oneDNN here")

    monkeypatch.setattr(torch.ops.mkldnn, "_reorder_linear_weight", refuse)
    net = _stack()
    mlp = PackedMLP(net, batch=8, dtype=torch.float32)
    assert not mlp.packed
    x = torch.randn(8, 64)
    with torch.inference_mode():
        assert torch.allclose(mlp(x), net(x))


def test_the_copy_is_frozen() -> None:
    net = _stack()
    mlp = PackedMLP(net, batch=4, dtype=torch.float32)
    x = torch.randn(4, 64)
    with torch.inference_mode():
        before = mlp(x).clone()
        net[0].weight.add_(1.0)
        assert torch.equal(mlp(x), before)


def test_refuses_other_layers() -> None:
    with pytest.raises(TypeError, match="layer 1 is Tanh"):
        PackedMLP(nn.Sequential(nn.Linear(4, 4), nn.Tanh()), batch=2)


@pytest.mark.parametrize("dtype", [torch.float32, torch.bfloat16])
def test_a_call_bias_replaces_the_layers_own(dtype: torch.dtype) -> None:
    torch.manual_seed(2)
    layer = nn.Linear(6, 32, bias=False)
    shared = torch.randn(32)
    x = torch.randn(50, 6)
    with torch.inference_mode():
        want = torch.relu(layer(x) + shared)
        got = PackedLinear(layer, batch=50, dtype=dtype, activation="relu")(x, bias=shared).float()
    tol = 1e-5 if dtype == torch.float32 else 0.03
    assert float((got - want).abs().max()) <= tol * float(want.abs().max())
    with pytest.raises(ValueError, match="activation 'tanh' is not one of"):
        PackedLinear(layer, batch=2, activation="tanh")


@pytest.mark.parametrize("variant", ["contrastive-2s", "contrastive-0s"])
def test_the_folded_state_share_equals_the_networks(variant: str) -> None:
    from telecam.model.config import ModelConfig
    from telecam.model.network import StateShare, ViewpointScorer

    torch.manual_seed(3)
    net = ViewpointScorer(ModelConfig(variant=variant))
    state, motion = torch.randn(5, net.state_dim), torch.randn(5, 80)
    with torch.inference_mode():
        assert torch.allclose(StateShare(net)(state, motion), net.state_features(state, motion), atol=1e-5)
