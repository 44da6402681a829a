"""The model the station serves out of the box: telecam's own pipeline on simulated demonstrations.

At the first ``telecam serve`` without ``--model``, :func:`ensure_default_model` does what
the two commands :func:`reproduce_command` prints do (``telecam generate`` of 400 simulated
demonstrations, then ``telecam train`` on them, both seeded) into a cache folder,
``$XDG_CACHE_HOME/telecam/default-model`` (``~/.cache/telecam/default-model``), and reuses it
after. The demonstrations stay beside the checkpoint: the online trainer learns from them
besides the station's own records.
"""

from __future__ import annotations

import json
import os
import shlex
from collections.abc import Callable
from pathlib import Path
from typing import Any

from telecam.errors import ConfigError

__all__ = [
    "DEFAULT_RECIPE",
    "DEMONSTRATIONS_FILE",
    "default_model_dir",
    "ensure_default_model",
    "recipe_commands",
    "reproduce_command",
]

DEFAULT_RECIPE = {"n": 400, "seed": 0, "style": "steady", "variant": "contrastive-2s"}
"""How the default model is made: ``n`` demonstrations of ``style`` from ``seed``, then ``variant``
trained with ``telecam train``'s default settings and the same ``seed``."""
DEMONSTRATIONS_FILE = "demonstrations.jsonl"
RECIPE_FILE = "recipe.json"


def default_model_dir() -> Path:
    """``$XDG_CACHE_HOME/telecam/default-model``, or ``~/.cache/telecam/default-model``."""
    cache = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache) / "telecam" / "default-model"


def recipe_commands(folder: str | Path, recipe: dict[str, object] | None = None) -> list[list[str]]:
    """The ``telecam`` argument lists that make the default model in ``folder``.

    >>> recipe_commands("m")[0]
    ['generate', '--n', '400', '--seed', '0', '--style', 'steady', '--out', 'm/demonstrations.jsonl']
    """
    r = {**DEFAULT_RECIPE, **(recipe or {})}
    folder = Path(folder)
    data = str(folder / DEMONSTRATIONS_FILE)
    train = ["train", "--data", data, "--variant", str(r["variant"]), "--seed", str(r["seed"])]
    generate = ["generate", "--n", str(r["n"]), "--seed", str(r["seed"]), "--style", str(r["style"]), "--out", data]
    return [generate, [*train, "--no-choose-layout", "--out", str(folder)]]


def reproduce_command(folder: str | Path, recipe: dict[str, object] | None = None) -> str:
    """The shell command that makes the default model in ``folder``.

    >>> reproduce_command("m").split(" && ")[1]
    'telecam train --data m/demonstrations.jsonl --variant contrastive-2s --seed 0 --no-choose-layout --out m'
    """
    return " && ".join(shlex.join(["telecam", *c]) for c in recipe_commands(folder, recipe))


def _ready(folder: Path, recipe: dict[str, object]) -> bool:
    try:
        done = json.loads((folder / RECIPE_FILE).read_text())
    except (OSError, ValueError):
        return False
    return done == recipe and (folder / "model.safetensors").is_file() and (folder / DEMONSTRATIONS_FILE).is_file()


def ensure_default_model(
    folder: str | Path | None = None,
    *,
    recipe: dict[str, object] | None = None,
    say: Callable[[str], None] = print,
    extra_train_args: tuple[str, ...] = (),
) -> Path:
    """The default model's folder, made first if it is missing (once; 10-30 s on a 2-core CPU,
    with its progress said epoch by epoch).

    ``recipe`` overrides fields of :data:`DEFAULT_RECIPE` (tests use a tiny one);
    ``extra_train_args``: ``("--epochs", "N")`` caps the epochs (tests use 1). It runs the
    library calls that :func:`reproduce_command`'s two commands run.
    """
    from telecam.data.jsonl import write_sequences
    from telecam.model.checkpoint import save_checkpoint
    from telecam.model.config import ModelConfig
    from telecam.model.features import FEATURES_VERSION
    from telecam.model.precision import describe, resolve_device
    from telecam.operators import OPERATORS_VERSION
    from telecam.operators.catalogue import iter_operator
    from telecam.training.config import TrainConfig
    from telecam.training.dataset import TrainingSet
    from telecam.training.loop import train_model

    target = Path(folder) if folder is not None else default_model_dir()
    # the feature layout, the operators' model and the model's and training's defaults are part of
    # the recipe: a cache made by an older telecam is remade
    train_defaults = {k: v for k, v in TrainConfig().to_json().items() if k != "progress"}
    full = {
        **DEFAULT_RECIPE, **(recipe or {}), "train_args": list(extra_train_args),
        "features": FEATURES_VERSION, "operators": OPERATORS_VERSION,
        "model_defaults": ModelConfig().to_json(), "train_defaults": train_defaults,
    }  # fmt: skip
    if _ready(target, full):
        return target
    r = {**DEFAULT_RECIPE, **(recipe or {})}
    # the default model's operator is the project's own `steady` style, whose layout is known (no
    # world features, docs/model.md): no choice to make (two more trainings on the recorded requests)
    overrides = {"choose_layout": False, **_train_overrides(extra_train_args)}
    tcfg = TrainConfig(seed=int(str(r["seed"])), progress=False, **overrides)
    device = str(resolve_device(tcfg.device))
    say(f"making the default model in {target} (once; {describe(tcfg.precision, device, training=True)}):")
    say(f"  {reproduce_command(target, recipe)}{' ' + shlex.join(extra_train_args) if extra_train_args else ''}")
    # made in place; recipe.json, written last, marks the folder complete (an interrupted run is redone)
    target.mkdir(parents=True, exist_ok=True)
    for name in (RECIPE_FILE, DEMONSTRATIONS_FILE, "model.safetensors", "config.json"):
        (target / name).unlink(missing_ok=True)
    data = target / DEMONSTRATIONS_FILE
    n = write_sequences(data, iter_operator(str(r["style"]), int(str(r["n"])), int(str(r["seed"]))))
    say(f"  wrote {n} demonstrations of {r['style']!r}; training {r['variant']} (at most {tcfg.epochs} epochs):")
    from telecam.data.jsonl import read_sequences

    seqs = read_sequences(data).sequences
    mcfg = ModelConfig(variant=str(r["variant"]))
    result = train_model(TrainingSet.build(seqs, mcfg, along=tcfg.along), mcfg, tcfg, on_epoch=_progress(say))
    info = {"train": tcfg.to_json(), "sequences": len(seqs), "data": str(data), "version": 0,
            "training": result.info(), "recipe": reproduce_command(target, recipe)}  # fmt: skip
    save_checkpoint(target, result.network, mcfg, info)
    say(f"  done in {result.seconds:.1f} s: epoch {result.best_epoch} kept of {len(result.curve)} run")
    (target / RECIPE_FILE).write_text(json.dumps(full, indent=2) + "\n")
    return target


def _train_overrides(args: tuple[str, ...]) -> dict[str, Any]:
    """``("--epochs", "N")`` as ``{"epochs": N}``; anything else is refused."""
    if not args:
        return {}
    if len(args) == 2 and args[0] == "--epochs" and args[1].isdigit():
        return {"epochs": int(args[1])}
    raise ConfigError(f"default model: extra training arguments must be ('--epochs', N), got {args!r}")


def _progress(say: Callable[[str], None]) -> Callable[[Any, int], None]:
    """Say each epoch's held-out error and the time left if every epoch were run (early
    stopping usually ends sooner)."""

    last = [0.0]  # when the previous epoch ended, seconds

    def on_epoch(record: Any, epochs: int) -> None:
        left = (record.seconds - last[0]) * (epochs - record.epoch)  # at the last epoch's pace
        last[0] = record.seconds
        err = "" if record.val_error_deg != record.val_error_deg else f", held-out error {record.val_error_deg:.1f} deg"
        what = "epoch" if record.run == "train" else "again on every sequence: epoch"
        say(f"  {what} {record.epoch}/{epochs}: {record.seconds:.1f} s{err}; at most {left:.0f} s left")

    return on_epoch
