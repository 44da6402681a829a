"""Regularisation in training: the weights' moving average and the noise on the inputs."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest
import torch
from torch.optim.optimizer import register_optimizer_step_post_hook

import telecam.training.loop as loop
from telecam.errors import ConfigError
from telecam.model.config import ModelConfig
from telecam.model.network import ViewpointScorer
from telecam.operators import generate
from telecam.training.config import TrainConfig
from telecam.training.dataset import TrainingSet
from telecam.training.loop import train_model
from telecam.training.selection import validation_measures, validation_split

SMALL = ModelConfig(hidden=(32, 32, 32), motion_hidden=16, motion_dim=8)
QUICK = TrainConfig(epochs=2, batch_size=16, progress=False, precision="fp32", choose_layout=False)


@pytest.fixture(scope="module")
def data() -> TrainingSet:
    return TrainingSet.build(generate(40, seed=2, style="steady"), SMALL, along=0)


def _weights(net: torch.nn.Module) -> list[torch.Tensor]:
    return [p.detach().clone() for p in net.parameters()]


def test_the_kept_weights_are_the_moving_average_of_every_steps(data: TrainingSet) -> None:
    """With ``ema`` d the network returned is ``a_1 = w_1``, ``a_t = d a_(t-1) + (1 - d) w_t`` over
    the weights ``w_t`` after each optimiser step, which the average does not change."""
    steps: list[list[torch.Tensor]] = []
    handle = register_optimizer_step_post_hook(
        lambda opt, *_: steps.append([p.detach().clone() for g in opt.param_groups for p in g["params"]])
    )
    try:
        averaged = train_model(data, SMALL, replace(QUICK, ema=0.9)).network
    finally:
        handle.remove()
    plain = train_model(data, SMALL, QUICK).network
    assert len(steps) == 2 * int(np.ceil(len(data) / QUICK.batch_size))
    assert all(torch.equal(a, b) for a, b in zip(steps[-1], _weights(plain), strict=True))  # the same run
    expect = steps[0]
    for w in steps[1:]:
        expect = [0.9 * a + 0.1 * b for a, b in zip(expect, w, strict=True)]
    got = _weights(averaged)
    assert all(torch.allclose(a, b, atol=1e-6) for a, b in zip(got, expect, strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(got, steps[-1], strict=True))


def test_input_noise_has_its_size_is_seeded_and_is_for_training_only(
    data: TrainingSet, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen: list[torch.Tensor] = []
    build = loop.build_network

    def recording(config: ModelConfig) -> torch.nn.Module:
        net = build(config)
        assert isinstance(net, ViewpointScorer)
        net.register_forward_pre_hook(lambda m, args: seen.append(args[0].detach().clone()) if m.training else None)
        return net

    monkeypatch.setattr(loop, "build_network", recording)
    noisy = replace(QUICK, input_noise=0.1, epochs=1)
    first = train_model(data, SMALL, noisy).network
    shown = torch.cat(seen)
    # each state the network saw is one of the data's plus noise of that size
    nearest = torch.cdist(shown, data.state).argmin(1)
    residual = shown - data.state[nearest]
    assert float(residual.std()) == pytest.approx(0.1, rel=0.1)
    again = train_model(data, SMALL, noisy).network
    assert all(torch.equal(a, b) for a, b in zip(_weights(first), _weights(again), strict=True))
    clean = train_model(data, SMALL, replace(noisy, input_noise=0.0)).network
    assert not all(torch.equal(a, b) for a, b in zip(_weights(first), _weights(clean), strict=True))


def test_the_held_out_measures_see_the_inputs_without_noise(data: TrainingSet) -> None:
    """The curve's held-out error of the kept epoch is the returned network's on the clean split."""
    cfg = replace(QUICK, input_noise=0.5, epochs=3, validation=0.2, patience=0)
    result = train_model(data, SMALL, cfg)
    _, held = validation_split(data.task.numpy(), data.success.numpy(), cfg.validation, cfg.seed)
    clean = validation_measures(result.network, data.subset(torch.from_numpy(held)))
    kept = result.curve[result.best_epoch - 1]
    assert (kept.val_loss, kept.val_error_deg) == pytest.approx(clean, rel=1e-6)


@pytest.mark.parametrize(("field", "value", "message"), [
    ("ema", 1.0, "ema must be a decay per step in [0, 1), got 1.0"),
    ("ema", float("nan"), "ema must be a decay per step"),
    ("input_noise", -0.1, "input_noise must be a standard deviation >= 0, got -0.1"),
])  # fmt: skip
def test_bad_regularisation_settings_say_what_is_wrong(field: str, value: float, message: str) -> None:
    with pytest.raises(ConfigError, match=re.escape(message)):
        TrainConfig(**{field: value})
