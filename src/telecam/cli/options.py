"""The model commands' shared options: training, inputs, precision and device, each written once
and turned into the typed configs (``TrainConfig``, ``ModelConfig``) that validate them."""

from __future__ import annotations

import argparse
import os

from telecam.errors import ConfigError
from telecam.model.config import ModelConfig
from telecam.model.features import ABLATIONS, DEFAULT_ABLATE, LAYOUTS
from telecam.model.precision import DEVICES, TRAIN_PRECISIONS
from telecam.training.config import SELECTIONS, TrainConfig

__all__ = [
    "cpu_summary", "cv_jobs", "device_name", "input_args", "model_config", "precision_arg", "precision_args",
    "train_args", "train_config",
]  # fmt: skip


def train_args(p: argparse.ArgumentParser) -> None:
    d = TrainConfig()
    p.add_argument("--epochs", type=int, default=d.epochs, help=f"most epochs (default {d.epochs})")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--batch-size", type=int, default=d.batch_size, help="sequences per step")
    p.add_argument("--candidates", type=int, default=d.candidates, help="sampled candidates per sequence and step")
    p.add_argument("--lr", type=float, default=d.lr)
    p.add_argument("--weight-decay", type=float, default=d.weight_decay, help="Adam's weight decay")
    p.add_argument(
        "--validation",
        type=float,
        default=d.validation,
        help=f"share of the training sequences held out to pick the epoch (default {d.validation}; 0: none)",
    )
    p.add_argument(
        "--patience",
        type=int,
        default=d.patience,
        help=f"stop after this many epochs without a better held-out measure (default {d.patience}; 0: never)",
    )
    p.add_argument("--select", choices=SELECTIONS, default=d.select, help="held-out measure that picks the epoch")
    p.add_argument(
        "--along",
        type=int,
        default=d.along,
        help=f"requests along each flight added to the training data (default {d.along}; 0: the recorded ones alone)",
    )
    p.add_argument(
        "--refit",
        action=argparse.BooleanOptionalAction,
        default=d.refit,
        help="after choosing the epoch, train again on every sequence for that long "
        f"(default {'on' if d.refit else 'off'}: keep the chosen epoch's weights)",
    )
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
        epochs=args.epochs, batch_size=args.batch_size, candidates=args.candidates, lr=args.lr,
        lr_final=min(TrainConfig().lr_final, args.lr), weight_decay=args.weight_decay, validation=args.validation,
        patience=args.patience, select=args.select, refit=args.refit, along=args.along, seed=args.seed,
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
