"""Frozen operator families: simulated demonstrations written blind to how the model is built.

These families were written from the paper's account of what operators want from a view
(Secs. 3-4: depth along the approach, the gap between gripper and object, not being hidden by
the gripper, the cost of moving the camera) by someone who never saw the model, so that they
measure the method and not the fit. **They are frozen: nobody tunes the model on them, and
nobody tunes them after seeing a model's result.** Any change to what :func:`generate` writes
for the same arguments bumps :data:`FROZEN_VERSION`.

Each record's ``meta`` holds ``operator`` (the family), ``family_version``, ``modes``
(``[[theta_deg, phi_deg, probability], ...]``, the views the operator chose among in that
situation, most probable first), ``chosen`` (the index of the mode it went for) and ``outcome``
("reached", or for a failure "early"/"sloppy"). The final view of a successful attempt is the
chosen mode plus the family's noise, so the angle between the most probable mode and the final
view is an honest ceiling for any predictor.

Common to all: 5 cm cubes (pick, symmetry 4, any yaw) and place markers (symmetry 1 or 4) at
x, y in [-0.2, 0.2] m on the table; the gripper 2-20 cm above the target, approaching from any
azimuth, horizontally or mostly downward, yaw-only quaternion, opening 0.046-0.085 m; 2 s of
gripper history that never starts at rest, irregular intervals (0.6-1.4 periods, some dropped
samples); the current view uniform in the arm's reach at 0.54-0.66 m; every view inside the
feasible region (theta 30-80 deg, phi -50-90 deg, r 0.6 +- 0.1 m); 3-300 trajectory rows.

Families (angles in degrees):

``broadside``
    Wants depth along the approach: looks at the gripper's displacement over the last 1 s from
    the side, at +-90 of its azimuth, low (theta = 78 - 80/m * gripper height, at least 66). Of
    the two sides, those within 20 of the arm's reach count; one clamped to the limit is weighted
    down (e-fold per 8 beyond), and each by the turn from the current view (e-fold per 40). A
    mostly downward approach leaves only the vertical depth: it drops to theta 76 at its current
    azimuth. With probability 0.15 it takes a raised broadside (theta 50, same side) instead.
    Depends on the history, gripper height and current view. Noise 4.5 per axis, hover tremor
    1.2; 88 % success; history 30-90 Hz, the gripper still moving at the request;
    trajectory 15-40 Hz, 15 % overshoots, r 0.57.
``square_face``
    Wants to see the finger/face gaps (pick) or the held cube's edges against the marker
    (place): looks square onto a face, azimuth = target yaw + k * 360/symmetry (a marker without
    symmetry: its four sides, the front twice as likely). Faces within 15 of reach count, weighted
    by the turn (e-fold per 45); a face within 45 of the gripper's azimuth (gripper > 3 cm off
    centre) is hidden by the gripper and arm (weight x0.15). Theta 54 for pick, 62 once the
    fingers are under 6.5 cm apart, 44 for place. Noise 4; **60 % success**; long flights with
    corrections (60 % overshoot by 8-25 and come back, 30 % first head for a wrong view) at
    40-90 Hz (up to 300 rows); history 10-30 Hz, the gripper at rest at the request.
``economy``
    Minimises camera motion: the nearest view (2 inside the band edge) in an acceptable set:
    theta 38-56 while the gripper is over 9 cm above the target, 64-78 below it; azimuth more
    than 50 from the side the arm reaches in from (where the gripper was 2 s ago), else to the
    nearer edge of that arc (+3). With probability 0.3 it overcorrects to a comfortable view
    instead: the band's middle and, if it had to leave the arm's side, 20 farther from it. Never
    high or overhead. It asks only when its preferred view is more than 5 from the current one
    (other situations are redrawn with a new current view). Noise 4; 92 % success; short
    flights at 4-12 Hz (3 to about 30 rows); history 40-90 Hz, the gripper still moving.
``anchored``
    A fixed vantage: looks from the direction of its seat at (0.5, 0.3, 0.55) m, so the
    azimuth and elevation follow the target's position on the table; far (r 0.67) and high
    (theta about 31-58; place 8 higher). When the gripper is below 6 cm it drops to a side check
    at theta 72 (same azimuth) with probability 0.3, otherwise 0.08. Noise 4.5; 80 % success;
    70 % of flights start with an assistant's proposal ("auto" rows, 12-30 off the final view)
    that it corrects manually; trajectory 10-30 Hz; history 10-25 Hz, 3 % empty.

A failed attempt (``success`` false) either acted early (final view 30-80 % of the way from the
current view to the mode) or settled sloppily (three times the noise); its final view means less.

>>> recs = generate("economy", 2, seed=0)
>>> [r.meta["operator"] for r in recs]
['economy', 'economy']
"""

from telecam.operators.frozen.families import FAMILIES, FROZEN_VERSION, Family
from telecam.operators.frozen.generate import generate, generate_one

__all__ = ["FAMILIES", "FROZEN_VERSION", "Family", "generate", "generate_one"]
