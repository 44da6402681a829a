"""Inference-only copies of linear layers with their weights pre-packed for oneDNN.

Eager ``nn.Linear`` in bfloat16 hands oneDNN plain ``(out, in)`` weights, which it re-blocks on
every call, and runs the bias and the ReLU as separate passes over the activations. For the
predictor (the few hundred feasible candidates through ``-> 256 -> 256 -> 256 -> 1``) that is
most of the time: here the weights are re-blocked once, for the batch size the predictor uses,
and each layer is one fused matmul + bias + ReLU (AMX on CPUs that have it). Where the fused
operators are missing (a PyTorch built without oneDNN, another backend), or a packed layer
does not reproduce the plain one on a probe, that layer runs as a plain ``linear`` instead.
Neither class records gradients: call them under ``torch.inference_mode()`` or ``torch.no_grad()``.
"""

from __future__ import annotations

import torch
from torch import nn

__all__ = ["PackedLinear", "PackedMLP"]

PROBE_TOLERANCE = 0.02
"""Largest difference of a packed layer's output from the plain one on the probe, as a share of
the output's scale (bfloat16 keeps about 3 significant digits)."""
ACTIVATIONS = ("none", "relu")


class PackedLinear:
    """``layer`` in ``dtype`` for inputs ``(batch, in_features)``, then ``activation`` (one of
    :data:`ACTIVATIONS`); maps them to ``(batch, out_features)``.

    ``bias``, when given to the call, replaces the layer's own (shape ``(out_features,)``): how a
    term shared by all rows, such as the state's share of the first layer, joins the fused op.
    ``packed`` says whether the fused, pre-packed operator is in use. The copy is frozen: later
    changes to ``layer`` do not reach it.
    """

    def __init__(self, layer: nn.Linear, batch: int, dtype: torch.dtype = torch.bfloat16, activation: str = "none"):
        if activation not in ACTIVATIONS:
            raise ValueError(f"PackedLinear: activation {activation!r} is not one of {ACTIVATIONS}")
        self.dtype, self.activation = dtype, activation
        self.weight = layer.weight.detach().to(dtype).clone()
        self.bias = None if layer.bias is None else layer.bias.detach().to(dtype).clone()
        self.packed = False
        try:
            packed = torch.ops.mkldnn._reorder_linear_weight(self.weight, batch)
        except (RuntimeError, AttributeError):
            return
        if self._agrees(packed, batch):
            self.weight, self.packed = packed, True

    def __call__(self, x: torch.Tensor, bias: torch.Tensor | None = None) -> torch.Tensor:
        b = self.bias if bias is None else bias.to(self.dtype)
        if self.packed:
            return torch.ops.mkldnn._linear_pointwise(x.to(self.dtype), self.weight, b, self.activation, [], "")
        y = nn.functional.linear(x.to(self.dtype), self.weight, b)
        return y.relu_() if self.activation == "relu" else y

    @torch.inference_mode()
    def _agrees(self, packed: torch.Tensor, batch: int) -> bool:
        """Whether the packed weight reproduces the plain one on a seeded probe ``(batch, in)``."""
        probe = torch.randn(batch, self.weight.shape[1], generator=torch.Generator().manual_seed(0)).to(self.dtype)
        want = self(probe).float()
        try:
            got = torch.ops.mkldnn._linear_pointwise(probe, packed, self.bias, self.activation, [], "").float()
        except RuntimeError:
            return False
        scale = float(want.abs().max()) or 1.0
        return bool(torch.isfinite(got).all()) and float((got - want).abs().max()) <= PROBE_TOLERANCE * scale


class PackedMLP:
    """``net`` (an ``nn.Sequential`` of ``nn.Linear``, each optionally followed by ``nn.ReLU``) as
    :class:`PackedLinear` layers in ``dtype``, for inputs ``(batch, in_features)``."""

    def __init__(self, net: nn.Sequential, batch: int, dtype: torch.dtype = torch.bfloat16) -> None:
        self.layers = [PackedLinear(m, batch, dtype, act) for m, act in _linear_layers(net)]

    @property
    def packed(self) -> bool:
        """Whether every layer runs the fused, pre-packed operator."""
        return all(layer.packed for layer in self.layers)

    def __call__(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.layers:
            x = layer(x)
        return x


def _linear_layers(net: nn.Sequential) -> list[tuple[nn.Linear, str]]:
    """``(layer, "relu" | "none")`` per linear layer of ``net``."""
    mods = list(net)
    layers: list[tuple[nn.Linear, str]] = []
    for i, m in enumerate(mods):
        if isinstance(m, nn.Linear):
            relu = i + 1 < len(mods) and isinstance(mods[i + 1], nn.ReLU)
            layers.append((m, "relu" if relu else "none"))
        elif not isinstance(m, nn.ReLU) or i == 0 or not isinstance(mods[i - 1], nn.Linear):
            raise TypeError(f"PackedMLP: layer {i} is {type(m).__name__}; expected Linear, each optionally then ReLU")
    if not layers:
        raise TypeError("PackedMLP: no Linear layer")
    return layers
