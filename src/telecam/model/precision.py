"""Precision and device, chosen by what the hardware does, probed once per process.

bfloat16 is fast only where the CPU has it natively (AMX, AVX512_BF16); elsewhere PyTorch
emulates it and a matmul runs 6-70 times slower than in float32 (measured on an AVX2-only AMD
EPYC: 111 ms against 1.5 ms for ``(269, 512) @ (512, 512)``). So ``auto`` does not guess from
the CPU's name or flags alone: :func:`cpu_capability` asks PyTorch what the CPU has *and* times a
small bfloat16 matmul against a float32 one, and bfloat16 is native only when the flags say so
and the timing agrees (oneDNN may be limited below the CPU, e.g. ``ONEDNN_MAX_CPU_ISA=AVX2``).

Precisions (:data:`PRECISIONS`): ``fp32``; ``bf16`` (autocast in training, bfloat16 weights in
prediction); ``int8`` (prediction only: dynamically quantised linear layers, fbgemm/x86 on AVX2);
``auto``, which :func:`resolve_precision` turns into ``bf16`` where it is native and ``fp32``
elsewhere. Devices (:data:`DEVICES`): ``cpu``, ``cuda``, ``auto`` (CUDA when present).
"""

from __future__ import annotations

import os
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

from telecam.errors import ConfigError, UnknownChoiceError

if TYPE_CHECKING:
    import torch

__all__ = [
    "DEVICES",
    "PRECISIONS",
    "TRAIN_PRECISIONS",
    "CpuCapability",
    "cpu_capability",
    "describe",
    "resolve_device",
    "resolve_precision",
]

PRECISIONS = ("auto", "fp32", "bf16", "int8")
"""What ``--precision`` accepts; ``auto`` is resolved by :func:`resolve_precision`."""
TRAIN_PRECISIONS = ("auto", "fp32", "bf16")
"""int8 serves a trained model; training runs in floating point."""
DEVICES = ("auto", "cpu", "cuda")
NATIVE_BF16_MAX_RATIO = 1.0
"""bfloat16 counts as native when its probe matmul takes at most this share of float32's time
(native: 0.1-0.5; emulated: 6-70; the gap leaves room for a noisy machine)."""


@dataclass(frozen=True)
class CpuCapability:
    """What this process's CPU does, as PyTorch sees it.

    ``isa``: ``torch.backends.cpu.get_cpu_capability()`` (``"AVX2"``, ``"AVX512"``, ...; it honours
    ``ATEN_CPU_CAPABILITY``). ``amx``/``avx512_bf16``: the CPU's flags. ``bf16_ratio``: the probe's
    bfloat16 / float32 matmul time. ``native_bf16``: flags and timing agree that bfloat16 is
    native. ``int8``: dynamically quantised linear layers run here.
    """

    isa: str
    amx: bool
    avx512_bf16: bool
    bf16_ratio: float
    native_bf16: bool
    int8: bool

    def summary(self) -> str:
        """One line for ``telecam bench`` and the checkpoints.

        >>> CpuCapability("AVX2", False, False, 60.0, False, True).summary()
        'CPU AVX2 (AMX no, AVX512_BF16 no; bf16 matmul 60.0x the fp32 time: emulated), int8 yes'
        """
        yn = {True: "yes", False: "no"}
        kind = "native" if self.native_bf16 else "emulated"
        return (
            f"CPU {self.isa} (AMX {yn[self.amx]}, AVX512_BF16 {yn[self.avx512_bf16]}; "
            f"bf16 matmul {self.bf16_ratio:.1f}x the fp32 time: {kind}), int8 {yn[self.int8]}"
        )


def _flag(name: str) -> bool:
    import torch

    probe = getattr(torch.cpu, name, None)  # torch.cpu._is_*_supported: CPUID, no public name yet
    try:
        return bool(probe()) if callable(probe) else False
    except RuntimeError:
        return False


def _time(fn: Callable[[], object], repeats: int) -> float:
    """Best wall time of ``repeats`` calls of ``fn`` after one warm-up, seconds."""
    fn()
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _bf16_ratio() -> float:
    """bfloat16 / float32 time of a ``(64, 256) @ (256, 256)`` matmul (best of 3; ~10 ms emulated)."""
    import torch

    gen = torch.Generator().manual_seed(0)
    a, b = torch.randn(64, 256, generator=gen), torch.randn(256, 256, generator=gen)
    a16, b16 = a.bfloat16(), b.bfloat16()
    with torch.inference_mode():
        fp32 = _time(lambda: a @ b, 3)
        bf16 = _time(lambda: a16 @ b16, 3)
    return bf16 / max(fp32, 1e-9)


def _int8_works() -> bool:
    """Whether a dynamically quantised linear layer runs and matches float32 on a probe."""
    import torch

    try:
        from telecam.model.quantized import quantize_linear
    except ImportError:  # pragma: no cover - a PyTorch without torch.ao
        return False
    layer = torch.nn.Linear(32, 16)
    with torch.no_grad():
        layer.weight.copy_(torch.randn(16, 32, generator=torch.Generator().manual_seed(0)) * 0.2)
    x = torch.randn(8, 32, generator=torch.Generator().manual_seed(1))
    try:
        q = quantize_linear(layer)
        with torch.inference_mode():
            got, want = q(x), layer(x)
    except (RuntimeError, AttributeError, NotImplementedError):
        return False
    return bool(torch.isfinite(got).all()) and float((got - want).abs().max()) <= 0.05 * float(want.abs().max())


@lru_cache(maxsize=1)
def cpu_capability() -> CpuCapability:
    """Probe this CPU once per process (a few milliseconds; tens where bfloat16 is emulated)."""
    import torch

    amx, avx512_bf16 = _flag("_is_amx_tile_supported"), _flag("_is_avx512_bf16_supported")
    ratio = _bf16_ratio()
    isa = str(torch.backends.cpu.get_cpu_capability())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        int8 = _int8_works()
    native = (amx or avx512_bf16) and ratio <= NATIVE_BF16_MAX_RATIO
    return CpuCapability(isa, amx, avx512_bf16, round(ratio, 2), native, int8)


def resolve_device(device: str) -> torch.device:
    """``auto`` -> CUDA when present, else the CPU; ``cuda`` without a GPU is an error.

    >>> resolve_device("cpu")
    device(type='cpu')
    >>> resolve_device("tpu")
    Traceback (most recent call last):
    ...
    telecam.errors.UnknownChoiceError: unknown device 'tpu'; choose one of: auto, cpu, cuda
    """
    import torch

    if device not in DEVICES:
        raise UnknownChoiceError("device", device, DEVICES)
    if device == "cuda" and not torch.cuda.is_available():
        raise ConfigError("--device cuda: no CUDA device here (torch.cuda.is_available() is False); use auto or cpu")
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    return torch.device(device)


def resolve_precision(precision: str, device: torch.device | str = "cpu", *, training: bool = False) -> str:
    """``fp32``, ``bf16`` or ``int8`` for ``precision`` on ``device``.

    ``auto`` is ``bf16`` where it is native (on the CPU per :func:`cpu_capability`; on CUDA where
    the GPU supports it) and ``fp32`` elsewhere. An explicit choice is kept (``bf16`` where it is
    emulated is slow, not wrong); ``int8`` is for prediction on the CPU only.

    >>> resolve_precision("fp32")
    'fp32'
    >>> resolve_precision("int8", training=True)
    Traceback (most recent call last):
    ...
    telecam.errors.UnknownChoiceError: unknown training precision 'int8'; choose one of: auto, bf16, fp32
    """
    import torch

    choices = TRAIN_PRECISIONS if training else PRECISIONS
    if precision not in choices:
        raise UnknownChoiceError("training precision" if training else "precision", precision, choices)
    dev = torch.device(device)
    if precision == "int8" and dev.type != "cpu":
        raise ConfigError(f"--precision int8 runs on the CPU only, not on {dev.type}; use auto, fp32 or bf16")
    if precision == "int8" and not cpu_capability().int8:
        raise ConfigError("--precision int8: this PyTorch has no working dynamic quantisation; use auto, fp32 or bf16")
    if precision != "auto":
        return precision
    if dev.type == "cuda":
        return "bf16" if torch.cuda.is_bf16_supported() else "fp32"
    return "bf16" if cpu_capability().native_bf16 else "fp32"


def describe(precision: str, device: torch.device | str = "cpu", *, training: bool = False) -> str:
    """One line: the device, its capability and what ``precision`` resolves to there."""
    import torch

    dev = torch.device(device)
    chosen = resolve_precision(precision, dev, training=training)
    if dev.type == "cuda":
        where = f"GPU {torch.cuda.get_device_name(dev)}"
    else:
        where = f"{cpu_capability().summary()}, {torch.get_num_threads()} threads"
    forced = " (ATEN_CPU_CAPABILITY set)" if os.environ.get("ATEN_CPU_CAPABILITY") else ""
    return f"{where}{forced}; precision {precision} -> {chosen}"
