"""Precision and device chosen by what this CPU does: the probe, the rule, the errors."""

from __future__ import annotations

import pytest
import torch

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.model import precision
from telecam.model.precision import CpuCapability, cpu_capability, describe, resolve_device, resolve_precision


def test_the_probe_agrees_with_this_cpu() -> None:
    cap = cpu_capability()
    assert cap is cpu_capability()  # probed once per process
    assert cap.isa == torch.backends.cpu.get_cpu_capability()
    assert cap.bf16_ratio > 0
    # native needs both the flags and the timing: never from one of them alone
    assert cap.native_bf16 == ((cap.amx or cap.avx512_bf16) and cap.bf16_ratio <= precision.NATIVE_BF16_MAX_RATIO)


@pytest.mark.parametrize(
    ("flags", "ratio", "native"),
    [((True, False), 0.3, True), ((False, True), 0.5, True), ((True, True), 8.0, False), ((False, False), 0.3, False)],
)
def test_auto_is_bf16_only_where_it_is_native(
    monkeypatch: pytest.MonkeyPatch, flags: tuple[bool, bool], ratio: float, native: bool
) -> None:
    """An AMX CPU limited to AVX2 (ONEDNN_MAX_CPU_ISA) still has the flag but not the speed: fp32."""
    amx, avx = flags
    monkeypatch.setattr(precision, "_flag", lambda name: amx if "amx" in name else avx)
    monkeypatch.setattr(precision, "_bf16_ratio", lambda: ratio)
    cpu_capability.cache_clear()
    try:
        assert cpu_capability().native_bf16 is native
        assert resolve_precision("auto") == ("bf16" if native else "fp32")
        assert resolve_precision("auto", training=True) == ("bf16" if native else "fp32")
        assert describe("auto").endswith(f"precision auto -> {'bf16' if native else 'fp32'}")
    finally:
        cpu_capability.cache_clear()


def test_explicit_choices_are_kept_and_bad_ones_refused() -> None:
    assert [resolve_precision(p) for p in ("fp32", "bf16", "int8")] == ["fp32", "bf16", "int8"]
    with pytest.raises(UnknownChoiceError, match="unknown precision 'fp16'; choose one of: auto, bf16, fp32, int8"):
        resolve_precision("fp16")
    with pytest.raises(UnknownChoiceError, match="training precision 'int8'"):
        resolve_precision("int8", training=True)
    with pytest.raises(ConfigError, match="int8 runs on the CPU only"):
        resolve_precision("int8", "cuda")


def test_devices() -> None:
    assert resolve_device("cpu").type == "cpu"
    assert resolve_device("auto").type == ("cuda" if torch.cuda.is_available() else "cpu")
    if not torch.cuda.is_available():
        with pytest.raises(ConfigError, match="no CUDA device here"):
            resolve_device("cuda")


def test_the_summary_names_the_capability() -> None:
    line = CpuCapability("AVX2", False, False, 33.3, False, True).summary()
    assert line.startswith("CPU AVX2 (AMX no, AVX512_BF16 no") and "emulated" in line
