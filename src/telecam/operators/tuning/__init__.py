"""Tuning families: four simulated operators the model may be tuned on.

Each family is a different *kind* of rule for where an operator wants the camera when they
ask for a view (paper Secs. 3-4: see the depth along the approach and the gap between the
fingers and the object, keep the gripper from hiding it, weigh the task phase). They are
meant to differ in kind from the project's styles and frozen families. Records are telecam-sequence v1
(``docs/format.md``), built through :func:`telecam.data.record_attempt`.

Conventions: views are ``(theta, phi)`` in degrees about the target on world-aligned axes
(:mod:`telecam.geometry.spherical`: ``theta`` from +z, ``phi`` from +x towards +y), ``r``
metres; ``h`` is the gripper's height above the target (metres), ``x, y`` the target's world
position (metres). A rule gives weighted candidate views; each is clamped 1 deg inside the
feasible region (theta 30-80, phi -50-90) and its weight multiplied by ``exp(-moved / 15)``
(``moved``: the degrees of arc the clamp moved it); candidates within 8 deg
merge, those under 1 % are dropped, the rest normalised: ``meta["modes"]``, most probable
first. Every rule reads only the recorded state (:func:`modes_of` recomputes the modes from a
record read back from a file).

``wrist`` (noise 3.5 deg, success 86 %, 40 % place)
    Orientation rule. ``c`` = the gripper's yaw (its local x, the finger-closing axis). Looks
    *across* the closing axis, where both finger gaps show: candidates ``(theta_x, c + 90)``
    and ``(theta_x, c - 90)``, weight 1 each, with ``theta_x = clip(74 - 100 (h - 0.02), 52,
    74)`` (6 deg higher for place). Looks *along* it from high up, where a skew between the
    finger pads and the faces shows, with weight ``0.6 min(1, skew / 30)`` at ``(35, c)`` or
    ``(35, c + 180)`` (the one the clamp moves less); ``skew`` is the gripper's yaw relative to
    the target's faces folded into 0-45 deg. Half the scenes skew the gripper uniformly in
    +-45 deg, the rest by 8 deg (sd).
``courier`` (noise 4 deg, success 74 %, 50 % place)
    Route rule: the courier carries cubes between the table and a depot bin at world
    ``(-0.25, -0.30)``. ``rho`` = azimuth of the target seen from the depot. Looks side-on to
    that route, so the target and the way to the depot lie side by side: ``(theta, rho + 90)``
    and ``(theta, rho - 90)``, weight 1 each, ``theta = 55`` (pick) or 62 (place) plus
    ``12 clip((0.08 - h) / 0.06, 0, 1)``. Placing on a marker without symmetry (an arrow),
    also from behind the arrow, ``(55, marker yaw + 180)``, weight 1.2.
``halves`` (noise 3 deg, success 93 %, 40 % place)
    Table-half rule: looks from the outer side of the half the target is in, where the arm
    reaching in from the middle does not hide it. ``p = 1 / (1 + exp(-y / 0.02))``;
    ``(theta, 62)`` weight ``0.92 p``, ``(theta, -28)`` weight ``0.92 (1 - p)``, with ``theta =
    clip(48 + 40 (x - 0.05), 38, 62)`` (5 deg higher for place); a habitual front view
    ``(66, 15)`` weight 0.08.
``two_stage`` (noise 5 deg, success 58 %, 40 % place)
    Phase mixture: a far overview while the gripper is high or still moving fast, a close
    low check when it is low and slow. ``v`` = the gripper's net speed over the last 1.5 s of
    the history (m/s; 0 without two rows); ``p_far = 1 / (1 + exp(-z))``, ``z = (h - 0.10) /
    0.015 + (v - 0.05) / 0.02``. Overview ``(36, 20)`` at ``r = 0.68`` with weight ``p_far``;
    check ``(74, -20)`` (pick) or ``(74, 55)`` (place) at ``r = 0.52``, weight ``1 - p_far``.
    The other families keep ``r = 0.6``.

Scenes: targets at ``x`` in -0.15..0.25, ``y`` in -0.25..0.25; pick: a 5 cm cube (symmetry 4,
any yaw, centre at z 0.025); place: a marker at z 0 (symmetry 1, 60 %, or 4). The gripper
points down (yaw only), 2-25 cm above the target (at least 3.5 cm when placing), up to 4 cm
off it sideways, open 7-8.5 cm (pick) or 4.8-5.2 cm round a cube (place). Histories: empty
5 %, else 0.5-2.5 s at 10-90 Hz (intervals jittered 25 %, 0-8 % dropped), the gripper coming
to rest 0-0.6 s before the request after a 0.8-3.5 s minimum-jerk move (80 %), so most start
moving. Current view: uniform in the region's theta and phi, ``r`` 0.55-0.65 m (12 % of the
successes within 6 deg, sd, of a mode).

Flights (:mod:`telecam.operators.tuning.flight`): the operator picks a mode with its
probability (``meta["chosen"]``). A success ends at that mode plus the family's noise (sd per
axis) and ``r`` noise 1.2 cm, after a direct, corrected (the assist interrupted, once or twice),
overshooting or surveying flight (a nudge when within 12 deg), then a 0.15-0.9 s hold with
0.5-2 deg of decaying hand jitter. Failures (``success`` false) follow the paper's Assumption
2: ``outcome`` "early" (acted 25-70 % of the way), "sloppy" (18-35 deg off the mode), "lost"
(a random view 25 deg or more from every mode), or "hesitant"; no row comes within 10 deg of
any mode and the last is 15 deg or more from all. Rows are sampled at 10-90 Hz (jittered, 0-8 %
dropped), 3-300 per flight, every one inside the feasible region (r 0.505-0.695 m).

``meta``: ``operator``, ``family_version``, ``kind`` ("tuning"), ``modes`` ``[[theta_deg,
phi_deg, probability], ...]``, ``chosen``, ``outcome`` ("reached" on success), ``flight``,
``noise_deg``.

>>> from telecam.operators.tuning import FAMILIES, generate_one
>>> sorted(FAMILIES)
['courier', 'halves', 'two_stage', 'wrist']
>>> seq = generate_one("halves", seed=0, index=3)
>>> seq.id, seq.meta["operator"], seq.meta["family_version"]
('halves-0-3', 'halves', 1)
>>> abs(sum(p for _, _, p in seq.meta["modes"]) - 1.0) < 1e-3
True
>>> generate_one("halves", 0, 3).to_dict() == seq.to_dict()
True
"""

from telecam.operators.tuning.families import (
    FAMILIES,
    TUNING_VERSION,
    Family,
    generate,
    generate_one,
    get_family,
    modes_of,
)

__all__ = ["FAMILIES", "TUNING_VERSION", "Family", "generate", "generate_one", "get_family", "modes_of"]
