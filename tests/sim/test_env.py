"""The Gymnasium environment: registration, the checker, random-action smoke runs."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import telecam  # registers telecam/PickPlace-v0
from telecam.errors import CommandError
from telecam.sim import TASKS
from telecam.sim.env import PHASES, PickPlaceEnv

W, H = 160, 90


def test_registered_and_made_by_id() -> None:
    env = gymnasium.make(
        "telecam/PickPlace-v0", task="top-place", render_mode="rgb_array", render_width=W, render_height=H
    )
    try:
        assert isinstance(env.unwrapped, PickPlaceEnv)
        env.reset(seed=0)
        frame = env.render()
        assert isinstance(frame, np.ndarray) and frame.shape == (90, 160, 3) and frame.dtype == np.uint8
    finally:
        env.close()


def test_reimporting_the_registration_is_harmless() -> None:
    telecam._register_environments()
    assert "telecam/PickPlace-v0" in gymnasium.registry


@pytest.mark.parametrize("task", ["top-place", "pick"])
def test_passes_the_gymnasium_env_checker(task: str) -> None:
    env = gymnasium.make("telecam/PickPlace-v0", task=task, render_mode="rgb_array", render_width=W, render_height=H)
    try:
        check_env(env.unwrapped, skip_render_check=False)
    finally:
        env.close()


@pytest.mark.parametrize("task", TASKS)
def test_random_actions_smoke(task: str) -> None:
    env = PickPlaceEnv(task, render_mode="rgb_array", randomize=True, random_view=True, render_width=W, render_height=H)
    env.action_space.seed(1)
    rng = np.random.default_rng(2)
    obs, _ = env.reset(seed=3)
    episodes = 0
    try:
        for _ in range(250):
            action = env.action_space.sample()
            if rng.random() < 0.8:  # fewer final actions than uniform: longer episodes
                action[0] = rng.uniform(-1.0, 1.0 / 3.0)
            obs, reward, terminated, truncated, info = env.step(action)
            assert env.observation_space.contains(obs)
            assert all(np.all(np.isfinite(v)) for k, v in obs.items() if k != "phase")
            assert 0.0 <= reward <= 1.0
            trial = info["trial"]
            assert 0.0 <= trial["camera_time"] <= trial["task_time"]
            assert trial["iou"] is None or 0.0 <= trial["iou"] <= 1.0
            v = env.workplace.camera_view
            assert bool(env.workplace.region.contains(v.theta, v.phi))
            frame = env.render()
            assert frame is not None and frame.shape == (90, 160, 3) and frame.dtype == np.uint8
            if terminated or truncated:
                assert terminated == (PHASES[obs["phase"]] == "done")
                episodes += 1
                obs, _ = env.reset()
    finally:
        env.close()
    assert episodes >= 1


def test_final_step_rewards_the_iou_and_bad_actions_are_rejected() -> None:
    env = PickPlaceEnv("top-place", render_width=W, render_height=H)
    try:
        env.reset(seed=0)
        with pytest.raises(CommandError):
            env.step(np.array([np.nan, 0, 0, 0, 0], dtype=np.float32))
        with pytest.raises(CommandError):
            env.step(np.zeros(4, dtype=np.float32))
        _, reward, terminated, _, info = env.step(np.array([1.0, 0, 0, 0, 0], dtype=np.float32))  # pick in the air
        assert terminated and reward == 0.0 and info["action"] == "pick" and not info["action_success"]
    finally:
        env.close()
