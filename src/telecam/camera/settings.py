"""The settings of the camera modes (degrees and seconds, as at the edges of the system).

The paper-faithful defaults: manual trackpad at 45 deg/s, no masking, no alternatives, no
shared autonomy. :data:`MODE_SETTINGS` lists which settings each mode takes; every mode also
takes the :class:`~telecam.camera.planner.PlannerConfig` fields (region, radius, speeds).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from telecam.errors import ConfigError
from telecam.geometry.spherical import Viewpoint, rad

__all__ = ["MODES", "MODE_NAMES", "MODE_SETTINGS", "OCCLUSION_PENALTY_RANGE", "OCCLUSION_VIEWS", "ModeConfig"]

OCCLUSION_VIEWS = 8
"""How many of a request's best views the occlusion penalty measures (about 3-5 ms each, two
320 x 180 segmentation frames, on a 2-core AMD EPYC)."""
OCCLUSION_PENALTY_RANGE = (0.0, 1.0)
"""The occlusion penalty's bounds: score lost per share of the target hidden (0: off)."""

MODES = ("manual", "random", "dynamic", "auto", "assist")
"""The camera modes: Manu-Cam, Rand-Cam, Dyna-Cam, Auto-Cam, Assist-Cam (paper Sec. 4.1, 4.3)."""
MODE_NAMES = {
    "manual": "Manu-Cam",
    "random": "Rand-Cam",
    "dynamic": "Dyna-Cam",
    "auto": "Auto-Cam",
    "assist": "Assist-Cam",
}
"""The paper's name of each mode, for figures, tables and the study pages."""


@dataclass(frozen=True)
class ModeConfig:
    """Settings of the camera modes.

    ``manual_speed_deg_s``: angular speed of the view under full trackpad input (manual, assist).
    ``mask_during_move``: show black frames while an automatic move is under way (Study 1; random,
    auto, assist). ``alternatives``: beyond the paper, how many mutually distinct top views to offer
    for :meth:`next_alternative` (auto, assist; 0 = off). ``min_separation_deg``: their least
    angular distance. ``candidates``: how many top views to ask the model for when alternatives or
    shared autonomy are on. ``shared_autonomy``: beyond the paper, a manual nudge during an assist
    move picks the best candidate in that direction instead of stopping (assist).
    ``nudge_cone_deg``: half-angle of "in that direction". ``nudge_min_deg``: the least step a
    nudge may choose. ``takeover_s``: input held this long hands the camera to the operator even
    with shared autonomy. ``dynamic_view``: Dyna-Cam's fixed viewpoint about the gripper (``None``:
    drawn uniformly from the region at each reset). ``occlusion_penalty``: beyond the paper, a
    request's first :data:`OCCLUSION_VIEWS` views lose this much score per share of the target they
    would hide (Rakita et al. 2019 avoid occlusion explicitly; auto, assist; 0 = off), measured by the
    workplace (:attr:`~telecam.camera.context.CameraContext.visibility`).
    """

    manual_speed_deg_s: float = 45.0
    mask_during_move: bool = False
    alternatives: int = 0
    min_separation_deg: float = 20.0
    candidates: int = 64
    shared_autonomy: bool = False
    nudge_cone_deg: float = 45.0
    nudge_min_deg: float = 10.0
    takeover_s: float = 0.5
    dynamic_view: Viewpoint | None = None
    occlusion_penalty: float = 0.0

    def __post_init__(self) -> None:
        def number(name: str, lo: float, hi: float, *, open_lo: bool = False) -> None:
            v = getattr(self, name)
            ok = not isinstance(v, bool) and isinstance(v, int | float) and bool(np.isfinite(v))
            if not ok or v > hi or v < lo or (open_lo and v == lo):
                bound = f"{'(' if open_lo else '['}{lo:g}, {hi:g}]"
                raise ConfigError(f"camera mode: {name} must be a number in {bound}, got {v!r}")

        number("manual_speed_deg_s", 0.0, 1000.0, open_lo=True)
        number("min_separation_deg", 0.0, 180.0)
        number("nudge_cone_deg", 0.0, 180.0, open_lo=True)
        number("nudge_min_deg", 0.0, 180.0)
        number("takeover_s", 0.0, 60.0)
        number("occlusion_penalty", *OCCLUSION_PENALTY_RANGE)
        for name in ("mask_during_move", "shared_autonomy"):
            if not isinstance(getattr(self, name), bool):
                raise ConfigError(f"camera mode: {name} must be true or false, got {getattr(self, name)!r}")
        for name, lo in (("alternatives", 0), ("candidates", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | np.integer) or v < lo:
                raise ConfigError(f"camera mode: {name} must be an integer >= {lo}, got {v!r}")
        if self.candidates < self.alternatives:
            n, k = self.candidates, self.alternatives
            raise ConfigError(f"camera mode: candidates ({n}) must be >= alternatives ({k})")
        if self.dynamic_view is not None and not isinstance(self.dynamic_view, Viewpoint):
            raise ConfigError(f"camera mode: dynamic_view must be a Viewpoint or None, got {self.dynamic_view!r}")

    @property
    def manual_speed(self) -> float:
        """Manual angular speed, rad/s."""
        return float(rad(self.manual_speed_deg_s))

    @property
    def top_k(self) -> int:
        """How many views to ask the model for."""
        k = self.candidates if (self.alternatives > 0 or self.shared_autonomy) else 1
        return max(k, OCCLUSION_VIEWS) if self.occlusion_penalty > 0 else k


MODE_SETTINGS: dict[str, frozenset[str]] = {
    "manual": frozenset({"manual_speed_deg_s"}),
    "random": frozenset({"mask_during_move"}),
    "dynamic": frozenset({"dynamic_view"}),
    "auto": frozenset({"mask_during_move", "alternatives", "min_separation_deg", "candidates", "occlusion_penalty"}),
    "assist": frozenset(
        {
            "mask_during_move",
            "alternatives",
            "min_separation_deg",
            "candidates",
            "manual_speed_deg_s",
            "shared_autonomy",
            "nudge_cone_deg",
            "nudge_min_deg",
            "takeover_s",
            "occlusion_penalty",
        }
    ),
}
"""The :class:`ModeConfig` fields each mode takes."""
