"""The model commands' shared options: training, inputs, precision and device, each written once
and turned into the typed configs (``TrainConfig``, ``ModelConfig``) that validate them."""

from __future__ import annotations

import argparse
import os

from telecam.cli.fields import add_config_flags, config_kwargs
from telecam.errors import ConfigError
from telecam.model.config import ModelConfig
from telecam.model.features import ABLATIONS, DEFAULT_ABLATE, LAYOUTS
from telecam.model.precision import DEVICES, TRAIN_PRECISIONS
from telecam.training.config import TrainConfig

__all__ = [
    "cpu_summary", "cv_jobs", "device_name", "input_args", "model_config", "precision_arg", "precision_args",
    "train_args", "train_config",
]  # fmt: skip


def train_args(p: argparse.ArgumentParser) -> None:
    """``TrainConfig``'s flags (from its fields), ``--precision``/``--device``, ``--fp32``, ``--quiet``."""
    add_config_flags(p, TrainConfig)
    precision_args(p, TRAIN_PRECISIONS)
    p.add_argument("--fp32", action="store_true", help="the same as --precision fp32")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def input_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--features",
        choices=LAYOUTS,
        default="telecam",
        help="input layout: telecam's (default) or exactly the paper's state and candidates",
    )
    p.add_argument(
        "--ablate",
        nargs="*",
        choices=ABLATIONS,
        default=None,
        metavar="FEATURE",
        help=f"engineered features to leave out (telecam layout): {', '.join(ABLATIONS)}; "
        f"default {' '.join(DEFAULT_ABLATE) or 'none'}; --ablate alone: none, every feature in",
    )


def model_config(args: argparse.Namespace, variant: str = "contrastive-2s") -> ModelConfig:
    ablate = DEFAULT_ABLATE if args.ablate is None else tuple(args.ablate)
    return ModelConfig(variant=variant, features=args.features, ablate=ablate)


def precision_arg(p: argparse.ArgumentParser, precisions: tuple[str, ...], note: str = "") -> None:
    """``--precision`` (written once for every command that takes it)."""
    p.add_argument(
        "--precision",
        choices=precisions,
        default="auto",
        help=f"auto: bfloat16 where the CPU has it natively (AMX, AVX512_BF16), else float32{note}",
    )


def precision_args(p: argparse.ArgumentParser, precisions: tuple[str, ...]) -> None:
    """``--precision`` and ``--device``."""
    precision_arg(p, precisions)
    p.add_argument("--device", choices=DEVICES, default="auto", help="auto: CUDA when present, else the CPU")


def train_config(args: argparse.Namespace) -> TrainConfig:
    return TrainConfig(
        **config_kwargs(TrainConfig, args), lr_final=min(TrainConfig().lr_final, args.lr),
        precision=precision_of(args), device=args.device, progress=not args.quiet,
    )  # fmt: skip


def precision_of(args: argparse.Namespace) -> str:
    if args.fp32 and args.precision not in ("auto", "fp32"):
        raise ConfigError(f"--fp32 and --precision {args.precision} disagree; give one of them")
    return "fp32" if args.fp32 else str(args.precision)


def cv_jobs(jobs: int | None) -> int:

    if jobs is None:  # two one-thread trainings do more than one two-thread training (docs/model.md)
        threads = os.environ.get("OMP_NUM_THREADS", "")
        cores = int(threads) if threads.isdigit() and int(threads) > 0 else (os.cpu_count() or 1)
        return min(2, cores)
    if jobs < 1:
        raise ConfigError(f"--jobs must be >= 1, got {jobs}")
    return jobs


def device_name(device: str) -> str:
    """What ``--device`` resolves to here (``cpu``, ``cuda``)."""
    from telecam.model.precision import resolve_device

    return str(resolve_device(device))


def cpu_summary() -> str:
    """This CPU's capability in one line."""
    from telecam.model.precision import cpu_capability

    return cpu_capability().summary()
