"""Build a camera controller by mode name, with flat keyword settings.

>>> cam = make_controller("manual", manual_speed_deg_s=60.0)
>>> cam.name, cam.config.manual_speed_deg_s
('manual', 60.0)
>>> make_controller("orbit")
Traceback (most recent call last):
...
telecam.errors.UnknownChoiceError: unknown camera mode 'orbit'; choose one of: assist, auto, dynamic, manual, random
"""

from __future__ import annotations

from dataclasses import fields
from typing import Any

import numpy as np

from telecam.camera.auto import AssistCamera, AutoCamera
from telecam.camera.modes import CameraController, DynamicCamera, ManualCamera, RandomCamera
from telecam.camera.planner import PathPlanner, PlannerConfig
from telecam.camera.settings import MODE_SETTINGS, MODES, ModeConfig
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.model.api import Predictor

__all__ = ["PLANNER_SETTINGS", "make_controller"]

PLANNER_SETTINGS = frozenset(f.name for f in fields(PlannerConfig))
"""Settings every mode takes, passed on to :class:`~telecam.camera.planner.PlannerConfig`."""


def make_controller(
    name: str,
    *,
    predictor: Predictor | None = None,
    rng: np.random.Generator | int | None = None,
    **settings: Any,
) -> CameraController:
    """The controller of mode ``name`` (one of :data:`~telecam.camera.settings.MODES`).

    ``predictor`` is needed by ``auto`` and ``assist``; ``rng`` (a ``numpy`` Generator or an int
    seed) by ``random`` and ``dynamic``; modes that do not use them ignore them, so a caller may
    pass both to any mode. ``settings`` are fields of :class:`~telecam.camera.settings.ModeConfig`
    that the mode takes (:data:`~telecam.camera.settings.MODE_SETTINGS`) and of
    :class:`~telecam.camera.planner.PlannerConfig`; anything else is a
    :class:`~telecam.errors.ConfigError`.
    """
    if name not in MODES:
        raise UnknownChoiceError("camera mode", name, MODES)
    allowed = MODE_SETTINGS[name] | PLANNER_SETTINGS
    unknown = sorted(set(settings) - allowed)
    if unknown:
        raise ConfigError(f"camera mode {name!r}: unknown setting {unknown[0]!r}; valid: {', '.join(sorted(allowed))}")
    planner = PathPlanner(PlannerConfig(**{k: v for k, v in settings.items() if k in PLANNER_SETTINGS}))
    config = ModeConfig(**{k: v for k, v in settings.items() if k not in PLANNER_SETTINGS})
    if name == "manual":
        return ManualCamera(planner, config)
    if name in ("random", "dynamic"):
        if rng is None:
            raise ConfigError(f"camera mode {name!r} needs rng= (a numpy Generator or an int seed)")
        gen = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        return RandomCamera(gen, planner, config) if name == "random" else DynamicCamera(gen, planner, config)
    if predictor is None:
        raise ConfigError(f"camera mode {name!r} needs predictor= (a telecam.model.api.Predictor)")
    return AutoCamera(predictor, planner, config) if name == "auto" else AssistCamera(predictor, planner, config)
