"""The model's life in service: the serving model and its weight swaps, the online trainer and
its supervisor, and the default model the station serves out of the box (made by the library's
own calls, never by the CLI). See ``docs/station.md`` ("Learning online").

The names below are imported on first use (torch is heavy).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from telecam._lazy import lazy_exports

if TYPE_CHECKING:
    from telecam.lifecycle.default_model import default_model_dir, ensure_default_model, reproduce_command
    from telecam.lifecycle.serving import ServingModel, VersionedPredictor, load_predictor
    from telecam.lifecycle.supervisor import OnlineTrainer
    from telecam.lifecycle.trainer import TrainerSettings, latest_checkpoint

_WHERE = {
    "default_model_dir": "default_model",
    "ensure_default_model": "default_model",
    "reproduce_command": "default_model",
    "ServingModel": "serving",
    "VersionedPredictor": "serving",
    "load_predictor": "serving",
    "OnlineTrainer": "supervisor",
    "TrainerSettings": "trainer",
    "latest_checkpoint": "trainer",
}

__all__ = [
    "OnlineTrainer",
    "ServingModel",
    "TrainerSettings",
    "VersionedPredictor",
    "default_model_dir",
    "ensure_default_model",
    "latest_checkpoint",
    "load_predictor",
    "reproduce_command",
]


__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
