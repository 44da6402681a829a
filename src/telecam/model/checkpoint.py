"""Checkpoints: ``model.safetensors`` (weights, no pickle: loading runs no code) plus ``config.json``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch
from safetensors import SafetensorError
from safetensors.torch import load_file, save_file
from torch import nn

from telecam.errors import ConfigError
from telecam.model.config import ModelConfig
from telecam.model.features import FEATURES_VERSION
from telecam.model.network import build_network

__all__ = ["CONFIG_FILE", "WEIGHTS_FILE", "load_checkpoint", "save_checkpoint"]

WEIGHTS_FILE = "model.safetensors"
CONFIG_FILE = "config.json"
CHECKPOINT_FORMAT = "telecam-checkpoint"


def save_checkpoint(
    out: str | Path, network: nn.Module, config: ModelConfig, info: dict[str, Any] | None = None
) -> Path:
    """Write ``network``'s weights and ``config`` (plus free ``info``) into the folder ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().to("cpu", torch.float32).contiguous().clone() for k, v in network.state_dict().items()}
    save_file(state, str(out / WEIGHTS_FILE))
    doc = {
        "format": CHECKPOINT_FORMAT,
        "version": 1,
        "features": FEATURES_VERSION,
        "model": config.to_json(),
        "info": info or {},
    }
    (out / CONFIG_FILE).write_text(json.dumps(doc, indent=2) + "\n")
    return out


def load_checkpoint(path: str | Path) -> tuple[nn.Module, ModelConfig, dict[str, Any]]:
    """The network (in eval mode), its config and the saved info from a checkpoint folder."""
    path = Path(path)
    cfg_file, weights = path / CONFIG_FILE, path / WEIGHTS_FILE
    if not cfg_file.is_file() or not weights.is_file():
        raise ConfigError(f"{path}: not a telecam checkpoint (need {CONFIG_FILE} and {WEIGHTS_FILE})")
    try:
        doc = json.loads(cfg_file.read_text())
    except json.JSONDecodeError as e:
        raise ConfigError(f"{cfg_file}: not valid JSON ({e.msg})") from None
    if not isinstance(doc, dict) or doc.get("format") != CHECKPOINT_FORMAT:
        raise ConfigError(f"{cfg_file}: not a {CHECKPOINT_FORMAT} config")
    features = doc.get("features", 1)
    if features != FEATURES_VERSION:
        raise ConfigError(
            f"{cfg_file}: trained on input features v{features}, this telecam computes v{FEATURES_VERSION}; "
            "train the model again"
        )
    config = ModelConfig.from_json(doc["model"])
    network = build_network(config)
    try:
        network.load_state_dict(load_file(str(weights)))
    except (SafetensorError, RuntimeError) as e:
        raise ConfigError(f"{weights}: weights do not fit the config ({str(e).splitlines()[0]})") from None
    network.eval()
    return network, config, dict(doc.get("info", {}))
