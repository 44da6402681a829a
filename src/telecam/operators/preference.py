"""Which views are good, from geometry: the families of views that reveal the error that matters now.

A 2-D view hides displacement along the axis that points into the screen. So:

- an error of *position* along a unit axis ``u`` is seen best from views perpendicular to
  ``u`` (the great circle ``v . u = 0``); of those the operator takes the ones at the mid
  elevation :data:`THETA_MID_DEG`, which also show the vertical gap;
- an error of *yaw* about ``z`` is seen best looking along ``z``, from above.

Where an edge of the cube is to be judged against something (the gap under a face, the
fingers against the edges), the views square to a face are the good ones: from them the
cube's faces project without shear, its edges run along the screen's axes, and no corner is
in the way; from a diagonal azimuth the top face looks like a rhombus and a right angle does
not look like one. The phases of :mod:`telecam.operators.scenario` give families of views
(``a`` the horizontal direction of the motion):

- ``lateral``: ``u = a`` (horizontal); its perpendicular circle crosses the region in two
  arcs at azimuth ``az(a) +- 90 deg`` (left or right of the error axis); on each, the mid
  elevation (the top of the region shows ``a`` as well but the gap foreshortened, so it is
  never the better choice): two modes, 180 deg apart in azimuth, of which the region (140 deg
  of azimuth) keeps one.
- ``approach``: ``u`` = ``a`` tilted down by the pitch ``beta``; its perpendicular circle
  crosses the mid elevation at two azimuths that close in towards ``az(a)`` as ``beta`` grows.
- ``descend``: ``u = z``; the perpendicular circle is the horizon, on which the views square
  to a face of the cube show the gap with no corner in the way: azimuth ``yaw + k * 90 deg``
  (4 modes, the cube's symmetry), as low as the region allows.
- ``rotate``: from above, as high as the region allows (theta 32 deg, 32 deg off the vertical, so the
  azimuth still matters), square to a face, where a turn of the fingers against the face's
  edges shows as a true angle: azimuth ``yaw + k * 90 deg`` again (4 modes).

Then the region: elevations are clamped into it (:data:`MARGIN_DEG` inside its edges); a
mode whose azimuth lies more than :data:`DROP_DEG` outside it is dropped (that side cannot be
seen from the arm), nearer ones are clamped. Modes are padded to :data:`MAX_MODES` per
situation with a ``valid`` mask.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from telecam.geometry.distance import angle_between
from telecam.geometry.region import FeasibleRegion
from telecam.geometry.spherical import directions_to_spherical, rad, spherical_to_directions, wrap_angle
from telecam.operators.scenario import APPROACH, CUBE_SYMMETRY, DESCEND, LATERAL, ROTATE
from telecam.operators.style import OperatorStyle

__all__ = [
    "DROP_DEG",
    "MARGIN_DEG",
    "MAX_MODES",
    "THETA_MID_DEG",
    "choice_probabilities",
    "face_views",
    "feasible_modes",
    "ideal_modes",
    "translation_views",
]

THETA_MID_DEG = 60.0
"""Zenith angle of the views that show a horizontal error and the vertical gap together."""
MARGIN_DEG = 2.0
"""Modes are placed this far inside the region's edges."""
DROP_DEG = 20.0
"""A mode whose azimuth is further than this outside the region is not reachable."""
HANDEDNESS_SCALE_DEG = 15.0
"""Azimuth difference over which the handedness bias grows to its full size."""
MAX_MODES = CUBE_SYMMETRY
"""Modes per situation, padded: the most any family has (the cube's four faces)."""

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def translation_views(azimuth: FloatArray, pitch: FloatArray, theta: FloatArray) -> tuple[FloatArray, BoolArray]:
    """Views ``(B, 2, 2)`` (theta, phi radians) perpendicular to the motion direction
    ``(cos p cos a, cos p sin a, -sin p)`` at zenith angle ``theta``, and which are valid
    ``(B, 2)``: where the perpendicular circle does not reach ``theta`` only its highest
    point is left.

    >>> v, ok = translation_views(np.zeros(1), np.zeros(1), np.radians([60.0]))
    >>> np.degrees(v[0]).round(3).tolist(), ok[0].tolist()
    ([[60.0, 90.0], [60.0, -90.0]], [True, True])
    """
    ca, sa, cp, sp = np.cos(azimuth), np.sin(azimuth), np.cos(pitch), np.sin(pitch)
    b = np.stack([-sa, ca, np.zeros_like(ca)], axis=-1)
    w = np.stack([sp * ca, sp * sa, cp], axis=-1)
    c = np.minimum(np.cos(theta) / np.maximum(cp, 1e-9), 1.0)
    s = np.sqrt(1.0 - c * c)[:, None, None]
    sign = np.array([1.0, -1.0])[None, :, None]
    dirs = sign * s * b[:, None, :] + c[:, None, None] * w[:, None, :]
    t, p, _ = directions_to_spherical(dirs)
    return np.stack([t, p], axis=-1), np.stack([np.ones_like(c, dtype=bool), c < 1.0], axis=-1)


def face_views(cube_yaw: FloatArray, theta: float) -> FloatArray:
    """The views ``(B, 4, 2)`` (theta, phi radians) square to the four side faces of cubes with
    yaw ``cube_yaw`` ``(B,)`` (radians), at zenith angle ``theta``.

    >>> np.degrees(face_views(np.radians([10.0]), np.radians(78.0))[0]).round(3).tolist()
    [[78.0, 10.0], [78.0, 100.0], [78.0, -170.0], [78.0, -80.0]]
    """
    views = np.empty((cube_yaw.shape[0], CUBE_SYMMETRY, 2))
    views[..., 0] = theta
    views[..., 1] = wrap_angle(cube_yaw[:, None] + np.arange(CUBE_SYMMETRY) * (2.0 * np.pi / CUBE_SYMMETRY))
    return views


def ideal_modes(
    phase: NDArray[np.int64],
    cube_yaw: FloatArray,
    azimuth: FloatArray,
    pitch: FloatArray,
    current_phi: FloatArray,
    elevation_offset: float,
    region: FeasibleRegion,
) -> tuple[FloatArray, BoolArray]:
    """The families of good views ``(B, MAX_MODES, 2)`` (theta, phi radians) and their mask
    ``(B, MAX_MODES)``, before the region's azimuth limits; elevations already clamped.

    All inputs ``(B,)`` radians (``elevation_offset``, the style's, a scalar). ``current_phi``
    (the current view's azimuth) does not change the families; it stays in the signature so
    that callers (:mod:`telecam.study`) need not change. Which mode is taken, given the
    current view, is for :func:`choice_probabilities`.

    >>> from telecam.geometry.region import DEFAULT_REGION
    >>> m, ok = ideal_modes(np.array([0]), np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), 0.0, DEFAULT_REGION)
    >>> np.degrees(m[0]).round(3).tolist(), ok[0].tolist()
    ([[78.0, 0.0], [78.0, 90.0], [78.0, 180.0], [78.0, -90.0]], [True, True, True, True])
    """
    del current_phi  # see the docstring
    n = phase.shape[0]
    t0, t1, _, _ = region.bounds_rad
    m = float(rad(MARGIN_DEG))
    modes = np.zeros((n, MAX_MODES, 2))
    valid = np.zeros((n, MAX_MODES), dtype=bool)
    side, side_ok = translation_views(azimuth, pitch, np.full(n, rad(THETA_MID_DEG) + elevation_offset))
    moving = (phase == LATERAL) | (phase == APPROACH)
    modes[moving, :2] = side[moving]
    valid[moving, :2] = side_ok[moving]
    for code, theta in ((DESCEND, t1 - m), (ROTATE, t0 + m)):
        square = phase == code
        modes[square] = face_views(cube_yaw[square], theta)
        valid[square] = True
    modes[..., 0] = np.clip(modes[..., 0], t0 + m, t1 - m)
    modes[..., 1] = wrap_angle(modes[..., 1])
    return modes, valid


def feasible_modes(modes: FloatArray, valid: BoolArray, region: FeasibleRegion) -> tuple[FloatArray, BoolArray]:
    """Modes the arm can reach: azimuths at most :data:`DROP_DEG` outside the region are
    clamped into it (:data:`MARGIN_DEG` inside), the others dropped from the mask (the nearest
    is kept where none would be left).

    >>> from telecam.geometry.region import DEFAULT_REGION
    >>> modes = np.radians([[[60.0, 105.0], [60.0, -60.0], [60.0, 180.0]]])
    >>> m, ok = feasible_modes(modes, np.ones((1, 3), bool), DEFAULT_REGION)
    >>> np.degrees(m[0, ok[0]]).round(3).tolist()
    [[60.0, 88.0], [60.0, -48.0]]
    """
    _, _, p0, p1 = region.bounds_rad
    m = float(rad(MARGIN_DEG))
    phi = wrap_angle(modes[..., 1])
    inside = (phi >= p0) & (phi <= p1)
    to_lo, to_hi = np.abs(wrap_angle(phi - p0)), np.abs(wrap_angle(phi - p1))
    outside = np.where(inside, 0.0, np.minimum(to_lo, to_hi))
    outside = np.where(valid, outside, np.inf)
    keep = outside <= rad(DROP_DEG)
    nearest = outside == outside.min(axis=1, keepdims=True)
    keep |= ~keep.any(axis=1, keepdims=True) & nearest & valid
    clamped = np.where(inside, phi, np.where(to_lo <= to_hi, p0, p1))
    out = modes.copy()
    out[..., 1] = np.clip(clamped, p0 + m, p1 - m)
    return out, keep


def mode_distances(modes: FloatArray, current: FloatArray) -> FloatArray:
    """Angles (radians) ``(B, M)`` from the current views ``(B, 2)`` to the modes ``(B, M, 2)``."""
    dirs = spherical_to_directions(modes[..., 0], modes[..., 1])
    cur = spherical_to_directions(current[:, 0], current[:, 1])
    return angle_between(dirs, cur[:, None, :])


def choice_probabilities(
    modes: FloatArray, valid: BoolArray, current: FloatArray, distances: FloatArray, style: OperatorStyle
) -> FloatArray:
    """Probability ``(B, M)`` that the operator takes each mode (0 where not ``valid``).

    ``softmax(-d / T + h * tanh(dphi / 15 deg))`` over the valid modes: ``d`` the angle
    (degrees) from the current view (``distances``, radians, from :func:`mode_distances`),
    ``T`` the style's temperature, ``h`` its handedness, ``dphi`` the azimuth from the current one.

    >>> from telecam.operators.style import STYLES
    >>> modes, cur = np.radians([[[60.0, 0.0], [60.0, 80.0]]]), np.array([[np.radians(60), 0.1]])
    >>> p = choice_probabilities(modes, np.ones((1, 2), bool), cur, mode_distances(modes, cur), STYLES["steady"])
    >>> bool(p[0, 0] > 0.8), round(float(p.sum()), 6)
    (True, 1.0)
    """
    dphi = np.degrees(wrap_angle(modes[..., 1] - current[:, 1:2]))
    logits = -np.degrees(distances) / style.temperature_deg + style.handedness * np.tanh(dphi / HANDEDNESS_SCALE_DEG)
    logits = np.where(valid, logits, -np.inf)
    e = np.exp(logits - logits.max(axis=1, keepdims=True))
    return np.asarray(e / e.sum(axis=1, keepdims=True), dtype=np.float64)
