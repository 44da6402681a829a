"""The tuning families' parameters, and the generator of their records.

Each record depends only on ``(name, seed, index)``: its generator is
``np.random.default_rng([TUNING_VERSION, crc32(name), seed, index])``. The rule (a function
of the recorded state, :mod:`telecam.operators.tuning.rules`) gives the modes; the operator
picks one with its probability; a success ends at that mode plus ``noise_deg`` (sd, per axis,
degrees) of noise, a failure at a view that is none of the modes
(:mod:`telecam.operators.tuning.flight`).
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from telecam.data.record import ControlSequence
from telecam.data.state import ManipulationState, record_attempt
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import deg, directions_to_spherical
from telecam.operators.tuning.flight import FAIL_END_DEG, View, clamp_row, plan_failure, plan_success, record_rows
from telecam.operators.tuning.rules import RULES, Mode, finish, view_angle
from telecam.operators.tuning.scene import sample_camera, sample_scene

__all__ = ["FAMILIES", "TUNING_VERSION", "Family", "generate", "generate_one", "get_family", "modes_of"]

TUNING_VERSION = 1
"""Version of the tuning families as a whole (part of every record's seed)."""


@dataclass(frozen=True)
class Family:
    """One tuning family: its rule is ``RULES[name]``.

    ``noise_deg``: sd (degrees, per axis) of the final view about the chosen mode.
    ``success_rate``: probability that the final action succeeds. ``place_fraction``: share of
    place tasks. ``flights`` / ``failures``: ``(kind, weight)`` of successful flights and of
    failure outcomes. ``omega_deg_s``: range of the camera's angular speed (deg/s).
    ``skew_wide``, ``low_fraction``: scene options (:func:`~telecam.operators.tuning.scene.sample_scene`).
    ``near_fraction``: share of successes whose current view is already near a mode.
    """

    name: str
    summary: str
    version: int
    noise_deg: float
    success_rate: float
    place_fraction: float
    flights: tuple[tuple[str, float], ...]
    failures: tuple[tuple[str, float], ...]
    omega_deg_s: tuple[float, float]
    skew_wide: float = 0.3
    low_fraction: float = 0.55
    near_fraction: float = 0.12

    def modes(self, state: ManipulationState) -> list[Mode]:
        """The modes ``(theta_deg, phi_deg, probability, radius_m)`` in ``state``, most probable first."""
        return finish(RULES[self.name](state))


FAMILIES: dict[str, Family] = {
    f.name: f
    for f in (
        Family(
            "wrist",
            "looks across the finger-closing axis (lower when the gripper is low), "
            "or high along it when the fingers are skewed to the faces",
            1, 3.5, 0.86, 0.4,
            (("direct", 0.45), ("corrected", 0.2), ("overshoot", 0.2), ("survey", 0.15)),
            (("early", 0.5), ("sloppy", 0.5)),
            (30.0, 70.0), skew_wide=0.5,
        ),
        Family(
            "courier",
            "side-on to the route between the target and its depot bin (lower when the gripper is close); "
            "behind a marker's arrow",
            1, 4.0, 0.74, 0.5,
            (("direct", 0.3), ("corrected", 0.35), ("overshoot", 0.1), ("survey", 0.25)),
            (("early", 0.3), ("sloppy", 0.3), ("lost", 0.4)),
            (25.0, 60.0),
        ),
        Family(
            "halves",
            "views from the outer side of the table half (+y or -y) the target is in, "
            "higher for far targets; a rare front view",
            1, 3.0, 0.93, 0.4,
            (("direct", 0.55), ("corrected", 0.2), ("overshoot", 0.15), ("survey", 0.1)),
            (("sloppy", 0.7), ("early", 0.3)),
            (35.0, 80.0),
        ),
        Family(
            "two_stage",
            "a far overview while the gripper is high or moving fast, "
            "a close low check from a fixed side per task when low and slow",
            1, 5.0, 0.58, 0.4,
            (("direct", 0.35), ("corrected", 0.25), ("overshoot", 0.15), ("survey", 0.25)),
            (("early", 0.5), ("sloppy", 0.25), ("lost", 0.25)),
            (25.0, 65.0), low_fraction=0.5,
        ),
    )
}  # fmt: skip
"""The tuning families by name."""


def get_family(name: str) -> Family:
    """The family called ``name``; an unknown name is an error listing the choices."""
    if name not in FAMILIES:
        raise UnknownChoiceError("tuning family", name, FAMILIES)
    return FAMILIES[name]


def _count(what: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise ConfigError(f"{what} must be an integer >= 0, got {value!r}")
    return int(value)


def _pick(rng: np.random.Generator, modes: list[Mode]) -> int:
    p = np.array([m[2] for m in modes], dtype=np.float64)
    return int(rng.choice(len(modes), p=p / p.sum()))


def _view(state: ManipulationState) -> View:
    t, p, r = directions_to_spherical(state.view_offset)
    return float(deg(t)), float(deg(p)), float(r)


def _weighted(rng: np.random.Generator, options: tuple[tuple[str, float], ...]) -> str:
    w = np.array([x for _, x in options], dtype=np.float64)
    return options[int(rng.choice(len(options), p=w / w.sum()))][0]


def modes_of(seq: ControlSequence) -> list[tuple[float, float, float]]:
    """The modes ``(theta_deg, phi_deg, probability)`` that ``seq``'s family sees in its
    recorded state (``meta["operator"]`` names the family); equal to ``meta["modes"]``."""
    fam = get_family(str(seq.meta.get("operator")))
    return [(m[0], m[1], m[2]) for m in fam.modes(ManipulationState.of(seq))]


def generate_one(name: str, seed: int, index: int) -> ControlSequence:
    """Record ``index`` of family ``name`` for ``seed`` (a function of the three alone)."""
    fam = get_family(name)
    seed, index = _count("seed", seed), _count("index", index)
    rng = np.random.default_rng([TUNING_VERSION, zlib.crc32(name.encode()), seed, index])
    task: Literal["pick", "place"] = "place" if rng.random() < fam.place_fraction else "pick"
    success = bool(rng.random() < fam.success_rate)
    target, gripper, history = sample_scene(rng, task, skew_wide=fam.skew_wide, low_fraction=fam.low_fraction)
    near = None
    if success and rng.random() < fam.near_fraction:
        first = fam.modes(sample_camera(rng, task, target, gripper, history))
        m = first[_pick(rng, first)]
        near = (m[0], m[1])
    for _ in range(40):
        state = sample_camera(rng, task, target, gripper, history, near)
        modes = fam.modes(state)
        cam = _view(state)
        if success or min(view_angle(cam, m) for m in modes) >= FAIL_END_DEG:
            break
    views = [(m[0], m[1], m[3]) for m in modes]
    chosen = _pick(rng, modes)
    rate, p_drop = float(rng.uniform(10.0, 90.0)), float(rng.uniform(0.0, 0.08))
    if success:
        m = modes[chosen]
        noise = rng.normal(0.0, fam.noise_deg, 2)
        final = clamp_row([m[0] + noise[0], m[1] + noise[1], m[3] + rng.normal(0.0, 0.012)])
        others = [v for i, v in enumerate(views) if i != chosen]
        plan, flight = plan_success(rng, cam, final, others, fam.flights, fam.omega_deg_s)
        outcome = "reached"
    else:
        wanted, found = _weighted(rng, fam.failures), None
        for attempt in range(60):
            outcome = wanted if attempt < 30 else "lost"
            found = plan_failure(rng, cam, views[chosen], views, outcome, fam.omega_deg_s)
            if found is not None:
                break
        if found is None:
            outcome = "hesitant"
            found = plan_failure(rng, cam, views[chosen], views, outcome, fam.omega_deg_s)
        if found is None:  # pragma: no cover - a hesitant failure always has a plan
            raise RuntimeError(f"tuning family {name!r}: no failed flight planned (seed {seed}, index {index})")
        plan, flight = found, outcome
    rows, sources = record_rows(rng, plan, state.target.position, rate, p_drop)
    rows[0, 1:] = state.camera
    meta = {
        "operator": name,
        "family_version": fam.version,
        "kind": "tuning",
        "modes": [[m[0], m[1], m[2]] for m in modes],
        "chosen": chosen,
        "outcome": outcome,
        "flight": flight,
        "noise_deg": fam.noise_deg,
    }
    return record_attempt(state, rows, success=success, id=f"{name}-{seed}-{index}", sources=sources, meta=meta)


def generate(name: str, n: int, seed: int) -> list[ControlSequence]:
    """Records ``0 .. n - 1`` of family ``name`` for ``seed``."""
    get_family(name)
    n, seed = _count("n", n), _count("seed", seed)
    return [generate_one(name, seed, i) for i in range(n)]
