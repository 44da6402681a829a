"""int8 copies of linear layers for prediction: weights quantised once, activations per call.

PyTorch's dynamic quantisation (``torch.ao``, fbgemm or x86 kernels; AVX2 is enough) stores each
weight as int8 with one scale per layer and quantises the activations of every call on the
fly. On an AVX2-only CPU the trunk's two 512 x 512 layers (the paper's size) over 269 candidates
take about half float32's time. ``torch.ao.quantization`` is marked deprecated in favour of ``torchao``: it is
only reached through :func:`quantize_linear`, and :func:`telecam.model.precision.cpu_capability`
probes it once, so a PyTorch without it falls back to float32 instead of failing.
"""

from __future__ import annotations

import warnings

from torch import nn

__all__ = ["quantize_linear", "quantize_mlp"]


def quantize_mlp(net: nn.Module) -> nn.Module:
    """A copy of ``net`` with every ``nn.Linear`` dynamically quantised to int8 (inference only)."""
    import torch
    from torch.ao.quantization import quantize_dynamic

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        return quantize_dynamic(net, {nn.Linear}, dtype=torch.qint8, inplace=False).eval()


def quantize_linear(layer: nn.Linear) -> nn.Module:
    """One linear layer, dynamically quantised to int8 (see :func:`quantize_mlp`)."""
    return quantize_mlp(nn.Sequential(layer))
