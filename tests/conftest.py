"""Factory fixtures shared by the whole suite."""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from telecam.data import ControlSequence
from telecam.geometry import quat_from_yaw, spherical_to_directions

os.environ.setdefault("MUJOCO_GL", "egl")

IDENTITY = [1.0, 0.0, 0.0, 0.0]


def sequence_dict(**overrides: Any) -> dict[str, Any]:
    """A valid telecam-sequence v1 record as a JSON-ready dict; ``overrides`` replace top-level fields."""
    target = [0.1, -0.05, 0.025]
    views = spherical_to_directions(np.radians([60.0, 55.0, 50.0]), np.radians([0.0, 20.0, 40.0]))
    traj = [[t, *(np.asarray(target) + 0.6 * d).round(6).tolist()] for t, d in zip([0.0, 0.5, 1.0], views, strict=True)]
    rec: dict[str, Any] = {
        "format": "telecam-sequence",
        "version": 1,
        "id": "seq-0",
        "task": "pick",
        "success": True,
        "target": {"position": target, "quaternion": IDENTITY, "symmetry": 4},
        "gripper": {"position": [0.1, -0.05, 0.1], "quaternion": quat_from_yaw(0.2).tolist(), "opening": 0.085},
        "history": [[-1.0, 0.1, -0.05, 0.2, *IDENTITY], [-0.5, 0.1, -0.05, 0.15, *IDENTITY]],
        "trajectory": traj,
        "sources": ["manual", "manual", "manual"],
        "meta": {"operator": "test"},
    }
    rec.update(overrides)
    return rec


@pytest.fixture
def make_record() -> Callable[..., dict[str, Any]]:
    """Factory of valid record dicts; pass top-level fields to override."""
    return sequence_dict


@pytest.fixture
def make_sequence() -> Callable[..., ControlSequence]:
    """Factory of validated :class:`ControlSequence` objects."""

    def make(**overrides: Any) -> ControlSequence:
        return ControlSequence.from_dict(sequence_dict(**overrides))

    return make
