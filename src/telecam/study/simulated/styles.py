"""Participant styles: how one simulated participant differs from another (seeded).

A style holds a participant's habits, none of the geometry: how well they read the scene
from the screen (``skill``), how exactly they align before the final action (``care``),
how many view changes and how many seconds they invest in one sub-task (patience), how fast
and how steadily they move the gripper, how hard they push the trackpad, how fast they react,
which good views they prefer (the view habits of :class:`telecam.operators.style.OperatorStyle`)
and how far they trust the assistive camera (``trust``).

:data:`ARCHETYPES` are named starting points; :func:`draw_participants` draws a seeded
population from them, each participant's continuous parameters jittered around its archetype.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields, replace
from types import MappingProxyType

import numpy as np

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.operators.style import OperatorStyle

__all__ = ["ARCHETYPES", "Participant", "ParticipantStyle", "draw_participants"]

_RANGES: dict[str, tuple[float, float]] = {
    "skill": (0.3, 3.0),
    "depth_ratio": (0.0, 1.0),
    "care": (0.3, 3.0),
    "patience_views": (0, 10),
    "patience_s": (5.0, 300.0),
    "speed_m_s": (0.02, 0.25),
    "gain_per_s": (0.5, 10.0),
    "motor_noise": (0.0, 0.5),
    "trackpad_gain": (0.1, 1.0),
    "reaction_s": (0.05, 2.0),
    "trust": (0.0, 1.0),
    "temperature_deg": (0.5, 180.0),
    "handedness": (-5.0, 5.0),
    "elevation_offset_deg": (-20.0, 20.0),
    "view_noise_deg": (0.0, 30.0),
}
"""Valid range of every numeric field of :class:`ParticipantStyle`."""

JITTER = 0.15
"""Log-normal spread of a drawn participant's continuous parameters around its archetype."""
TRUST_JITTER = 0.12
"""Normal spread of a drawn participant's trust (absolute, clipped into [0, 1])."""


@dataclass(frozen=True)
class ParticipantStyle:
    """One participant's habits (lengths in metres, angles in degrees, times in seconds).

    - ``skill``: multiplies every perception noise (1 typical, lower reads the screen better).
    - ``depth_ratio``: spread of the misjudged depth as a fraction of the depth seen.
    - ``care``: multiplies the alignment tolerances (lower aligns more exactly before acting).
    - ``patience_views``: most view changes (requests or manual flights) in one sub-task.
    - ``patience_s``: seconds in one sub-task after which "good enough" will do.
    - ``speed_m_s``, ``gain_per_s``: top gripper speed and the proportional gain of corrections.
    - ``motor_noise``: relative error of executed gripper commands.
    - ``trackpad_gain``: how far the trackpad is pushed, in ``(0, 1]`` of full speed.
    - ``reaction_s``: time to take in a new view, or to decide.
    - ``trust``: acceptance of the assistive camera, in ``[0, 1]`` (below 0.1: never asks it).
    - ``temperature_deg``, ``handedness``, ``elevation_offset_deg``, ``view_noise_deg``: the
      view habits, as in :class:`telecam.operators.style.OperatorStyle`.
    """

    name: str
    skill: float = 1.0
    depth_ratio: float = 0.3
    care: float = 1.0
    patience_views: int = 3
    patience_s: float = 40.0
    speed_m_s: float = 0.08
    gain_per_s: float = 2.5
    motor_noise: float = 0.1
    trackpad_gain: float = 0.9
    reaction_s: float = 0.3
    trust: float = 0.6
    temperature_deg: float = 20.0
    handedness: float = 0.0
    elevation_offset_deg: float = 0.0
    view_noise_deg: float = 3.0
    description: str = ""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.replace("-", "_").isidentifier():
            raise ConfigError(f"participant style name must be a plain word, got {self.name!r}")
        for name, (lo, hi) in _RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ConfigError(f"participant style {self.name!r}: {name} must be a finite number, got {value!r}")
            if not lo <= value <= hi:
                raise ConfigError(f"participant style {self.name!r}: {name} must be in [{lo:g}, {hi:g}], got {value!r}")
        if not isinstance(self.patience_views, int):
            raise ConfigError(f"participant style {self.name!r}: patience_views must be an integer")

    @property
    def uses_assist(self) -> bool:
        """Whether this participant asks the assistive camera at all (else flies by hand)."""
        return self.trust >= 0.1

    def operator_style(self) -> OperatorStyle:
        """The view habits as an :class:`OperatorStyle`, for :mod:`telecam.operators.preference`."""
        return OperatorStyle(
            name=self.name.replace("-", "_"),
            noise_deg=self.view_noise_deg,
            temperature_deg=self.temperature_deg,
            handedness=self.handedness,
            elevation_offset_deg=self.elevation_offset_deg,
        )


@dataclass(frozen=True)
class Participant:
    """One simulated participant: an id (``"P01"``) and a style."""

    id: str
    style: ParticipantStyle

    def __post_init__(self) -> None:
        if not isinstance(self.id, str) or not self.id:
            raise ConfigError(f"participant id must be a non-empty string, got {self.id!r}")
        if not isinstance(self.style, ParticipantStyle):
            raise ConfigError(f"participant {self.id}: style must be a ParticipantStyle, got {self.style!r}")


ARCHETYPES: Mapping[str, ParticipantStyle] = MappingProxyType(
    {
        s.name: s
        for s in (
            ParticipantStyle(
                "expert", skill=0.7, care=0.8, patience_views=4, speed_m_s=0.10, gain_per_s=3.0,
                motor_noise=0.06, reaction_s=0.25, trust=0.8, temperature_deg=15.0,
                description="reads the screen well, aligns exactly, moves fast",
            ),
            ParticipantStyle(
                "careful", skill=1.0, care=0.7, patience_views=5, patience_s=60.0, speed_m_s=0.06,
                reaction_s=0.4, trust=0.65, elevation_offset_deg=5.0,
                description="takes the time: more views, tighter alignment, slow moves",
            ),
            ParticipantStyle(
                "quick", skill=1.0, care=1.4, patience_views=2, patience_s=25.0, speed_m_s=0.12,
                gain_per_s=3.5, reaction_s=0.2, trust=0.75, handedness=1.0,
                description="impatient: few views, acts on a rough alignment",
            ),
            ParticipantStyle(
                "novice", skill=1.5, depth_ratio=0.4, care=1.1, patience_views=3, speed_m_s=0.07,
                motor_noise=0.2, trackpad_gain=0.75, reaction_s=0.5, trust=0.55, temperature_deg=30.0,
                elevation_offset_deg=-6.0, view_noise_deg=6.0,
                description="new to telemanipulation: noisy reading of the scene and of the hand",
            ),
            ParticipantStyle(
                "skeptic", skill=0.9, care=0.9, patience_views=4, speed_m_s=0.09, reaction_s=0.3, trust=0.2,
                handedness=-1.5, elevation_offset_deg=8.0,
                description="prefers to fly the camera by hand; overrides the assistive camera",
            ),
        )
    }
)  # fmt: skip
"""The shipped archetypes by name."""

_JITTERED = (
    "skill", "care", "patience_s", "speed_m_s", "gain_per_s", "motor_noise", "reaction_s",
    "temperature_deg", "view_noise_deg",
)  # fmt: skip


def _clip(name: str, value: float) -> float:
    lo, hi = _RANGES[name]
    return float(min(max(value, lo), hi))


def draw_participants(
    n: int, rng: np.random.Generator, archetypes: Mapping[str, ParticipantStyle] | None = None
) -> tuple[Participant, ...]:
    """``n`` participants ``P01..``, archetypes balanced (each used ``n // k`` or one more time,
    in a seeded order), continuous parameters jittered log-normally by :data:`JITTER`, trust by
    :data:`TRUST_JITTER`, the patience in views by at most one.

    >>> ps = draw_participants(5, np.random.default_rng(0))
    >>> sorted(p.style.name.split("-")[0] for p in ps) == sorted(ARCHETYPES)
    True
    >>> ps == draw_participants(5, np.random.default_rng(0))
    True
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
        raise ConfigError(f"participants: need an integer >= 1, got {n!r}")
    pool = dict(archetypes if archetypes is not None else ARCHETYPES)
    if not pool:
        raise ConfigError("participants: no archetypes to draw from")
    names = sorted(pool)
    order = [names[i % len(names)] for i in range(int(n))]
    order = [order[i] for i in rng.permutation(len(order))]
    out = []
    for i, name in enumerate(order):
        base = pool[name]
        changes: dict[str, float | int | str] = {
            f: _clip(f, getattr(base, f) * float(np.exp(rng.normal(0.0, JITTER)))) for f in _JITTERED
        }
        changes["trust"] = _clip("trust", base.trust + float(rng.normal(0.0, TRUST_JITTER)))
        changes["patience_views"] = int(min(max(base.patience_views + int(rng.integers(-1, 2)), 0), 10))
        changes["name"] = f"{name}-{i + 1:02d}"
        out.append(Participant(f"P{i + 1:02d}", replace(base, **changes)))  # type: ignore[arg-type]
    return tuple(out)


def get_archetype(name: str) -> ParticipantStyle:
    """The archetype ``name``.

    >>> get_archetype("expert").skill
    0.7
    """
    try:
        return ARCHETYPES[name]
    except KeyError:
        raise UnknownChoiceError("participant archetype", name, ARCHETYPES) from None


STYLE_FIELDS = tuple(f.name for f in fields(ParticipantStyle))
"""The fields of a style, in order (for tables)."""
