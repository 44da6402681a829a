"""The frozen view rules: what each family's operator wants to see, as options with probabilities.

A rule maps the manipulation state (only what the model is given) to the operator's modes,
:class:`~telecam.operators.frozen.views.Mode`: the centres of the views it chooses among and
how likely it picks each. Angles in the parameters are degrees, lengths metres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from telecam.data import ManipulationState
from telecam.geometry.spherical import wrap_angle
from telecam.operators.frozen import cues
from telecam.operators.frozen.views import MARGIN, Mode, View, clamp_view, move_angle, normalise, outside_by

__all__ = ["Anchored", "Broadside", "Economy", "Rule", "SquareFace"]

DEG = math.pi / 180.0


class Rule(Protocol):
    """A view rule: ``modes(state)`` is a non-empty list of modes, most probable first."""

    def modes(self, state: ManipulationState) -> list[Mode]: ...


def _reachable(
    phi: float, theta: float, r: float, cur: View, reach_deg: float, clamp_deg: float, move_deg: float
) -> tuple[View, float] | None:
    """A wanted azimuth as an option: dropped when more than ``reach_deg`` beyond the arm's
    limits, otherwise clamped inside them and weighted down by how far it had to give way and by
    how far the camera would have to turn from ``cur``."""
    out = outside_by(phi)
    if out > reach_deg * DEG:
        return None
    view = clamp_view(theta, phi, r)
    weight = math.exp(-out / (clamp_deg * DEG)) * math.exp(-move_angle(cur, view) / (move_deg * DEG))
    return view, weight


@dataclass(frozen=True)
class Broadside:
    """Depth along the approach: look at the gripper's recent motion from the side (at right
    angles to it, low), where the remaining distance to the target shows as a gap on screen.

    The motion is the gripper's displacement over the last ``window_s`` seconds. When it is
    mostly downward (horizontal share below ``horizontal_share``) the depth axis is vertical:
    the operator only drops to ``vertical_theta_deg`` at its current azimuth. Otherwise the two
    sides at +-90 deg of the motion are the options, weighted by the turn from the current view.
    Elevation: ``theta = top_theta_deg - theta_per_m * height``, at least ``min_theta_deg``;
    with ``p_raised`` the operator takes a raised broadside at ``raised_theta_deg`` instead
    (the table plane in view), on the same side.
    """

    window_s: float = 1.0
    horizontal_share: float = 0.5
    top_theta_deg: float = 78.0
    theta_per_m: float = 80.0
    min_theta_deg: float = 66.0
    vertical_theta_deg: float = 76.0
    raised_theta_deg: float = 50.0
    p_raised: float = 0.15
    radius_m: float = 0.57
    reach_deg: float = 20.0
    clamp_deg: float = 8.0
    move_deg: float = 40.0

    def modes(self, state: ManipulationState) -> list[Mode]:
        cur = cues.current_view(state)
        u = cues.approach(state, self.window_s)
        size = float(np.linalg.norm(u))
        flat = float(np.hypot(u[0], u[1]))
        if size < 0.01 or flat < self.horizontal_share * size:
            return [Mode(clamp_view(self.vertical_theta_deg * DEG, cur.phi, self.radius_m), 1.0)]
        h = cues.gripper_height(state)
        theta = max(self.min_theta_deg, self.top_theta_deg - self.theta_per_m * h) * DEG
        alpha = math.atan2(u[1], u[0])
        sides = [float(wrap_angle(alpha + s * math.pi / 2)) for s in (1.0, -1.0)]
        options = [
            o
            for o in (
                _reachable(p, theta, self.radius_m, cur, self.reach_deg, self.clamp_deg, self.move_deg) for p in sides
            )
            if o is not None
        ]
        if not options:  # both sides beyond reach: as near the nearer side as the arm goes
            nearer = min(sides, key=outside_by)
            options = [(clamp_view(theta, nearer, self.radius_m), 1.0)]
        raised = [(clamp_view(self.raised_theta_deg * DEG, v.phi, v.r), w * self.p_raised) for v, w in options]
        return normalise([(v, w * (1.0 - self.p_raised)) for v, w in options] + raised)


@dataclass(frozen=True)
class SquareFace:
    """Alignment with the target's faces: look square onto a side face of the cube (pick: the
    gaps between fingers and faces; place: the held cube's edges against the marker's).

    Options are the face normals ``yaw + k * 360 / symmetry`` (a marker without symmetry has
    four sides, its front ``k = 0`` weighted ``front_weight``), within the arm's reach, weighted
    by the turn from the current view; a face on the gripper's side (within ``occlusion_deg``
    of its azimuth, gripper more than 3 cm off centre) is hidden by the gripper and the arm and
    weighted ``occluded_weight``. Elevation: ``pick_theta_deg``, or ``pinch_theta_deg`` once
    the fingers are closer than ``pinch_opening_m``; ``place_theta_deg`` for place.
    """

    pick_theta_deg: float = 54.0
    pinch_theta_deg: float = 62.0
    pinch_opening_m: float = 0.065
    place_theta_deg: float = 44.0
    radius_m: float = 0.6
    reach_deg: float = 15.0
    clamp_deg: float = 8.0
    move_deg: float = 45.0
    occlusion_deg: float = 45.0
    occluded_weight: float = 0.15
    front_weight: float = 2.0

    def modes(self, state: ManipulationState) -> list[Mode]:
        cur = cues.current_view(state)
        if state.task == "place":
            theta = self.place_theta_deg
        else:
            theta = self.pinch_theta_deg if state.gripper.opening < self.pinch_opening_m else self.pick_theta_deg
        n = int(state.target.symmetry)
        sides = 4 if n == 1 else n
        yaw = cues.target_yaw(state)
        side = cues.gripper_side(state)
        options: list[tuple[View, float]] = []
        for k in range(sides):
            phi = float(wrap_angle(yaw + 2 * math.pi * k / sides))
            o = _reachable(phi, theta * DEG, self.radius_m, cur, self.reach_deg, self.clamp_deg, self.move_deg)
            if o is None:
                continue
            view, w = o
            if side is not None and abs(float(wrap_angle(phi - side))) < self.occlusion_deg * DEG:
                w *= self.occluded_weight
            if n == 1 and k == 0:
                w *= self.front_weight
            options.append((view, w))
        if not options:  # no face within reach: the reachable azimuth nearest any face
            phis = [float(wrap_angle(yaw + 2 * math.pi * k / sides)) for k in range(sides)]
            options = [(clamp_view(theta * DEG, min(phis, key=outside_by), self.radius_m), 1.0)]
        return normalise(options)


@dataclass(frozen=True)
class Economy:
    """The cost of moving the camera: the smallest turn from the current view into an acceptable
    set, which depends on the gripper's height and the arm's side.

    Acceptable elevations: ``high_band_deg`` while the gripper is above ``high_gripper_m``
    (gripper and target both in frame), ``low_band_deg`` below (the vertical gap shows).
    Acceptable azimuths: farther than ``arm_arc_deg`` from the side the arm reaches in from
    (where the gripper was at the start of its history). The main mode is the nearest
    acceptable view, ``inner_deg`` inside the band's edge; with ``p_comfort`` the operator
    instead overcorrects to a comfortable view: the middle of the band, and, when it had to
    leave the arm's side, ``comfort_deg`` farther from it (within reach).
    """

    high_gripper_m: float = 0.09
    high_band_deg: tuple[float, float] = (38.0, 56.0)
    low_band_deg: tuple[float, float] = (64.0, 78.0)
    inner_deg: float = 2.0
    arm_arc_deg: float = 50.0
    clearance_deg: float = 3.0
    p_comfort: float = 0.3
    comfort_deg: float = 20.0

    def modes(self, state: ManipulationState) -> list[Mode]:
        cur = cues.current_view(state)
        high = cues.gripper_height(state) > self.high_gripper_m
        lo, hi = self.high_band_deg if high else self.low_band_deg
        theta = float(np.clip(cur.theta, (lo + self.inner_deg) * DEG, (hi - self.inner_deg) * DEG))
        phi = clamp_view(cur.theta, cur.phi, cur.r).phi
        comfort_phi = phi
        arm = cues.arm_side(state)
        if arm is not None and abs(float(wrap_angle(phi - arm))) < self.arm_arc_deg * DEG:
            edge = (self.arm_arc_deg + self.clearance_deg) * DEG
            sides = [(float(wrap_angle(arm + s * edge)), s) for s in (1.0, -1.0)]
            inside = [(e, s) for e, s in sides if clamp_view(theta, e, cur.r).phi == e]
            pool = inside or [(clamp_view(theta, e, cur.r).phi, s) for e, s in sides]
            phi, away = min(pool, key=lambda es: abs(float(wrap_angle(es[0] - cur.phi))))
            comfort_phi = phi + away * self.comfort_deg * DEG
        near = clamp_view(theta, phi, cur.r, margin=0.0)
        comfort = clamp_view(0.5 * (lo + hi) * DEG, comfort_phi, cur.r)
        return normalise([(near, 1.0 - self.p_comfort), (comfort, self.p_comfort)])


@dataclass(frozen=True)
class Anchored:
    """A fixed vantage: the operator keeps looking from the direction of its own seat ``seat_m``
    (a world point above the table's far corner), so the view follows the target's position on
    the table, from a far, high camera (``radius_m``); place tasks ``place_lift_deg`` higher.

    With the gripper low (below ``low_gripper_m``) the operator drops to a side check at
    ``check_theta_deg`` (same azimuth) with ``p_check_low``, otherwise with ``p_check_high``.
    """

    seat_m: tuple[float, float, float] = (0.5, 0.3, 0.55)
    radius_m: float = 0.67
    place_lift_deg: float = 8.0
    check_theta_deg: float = 72.0
    low_gripper_m: float = 0.06
    p_check_low: float = 0.3
    p_check_high: float = 0.08

    def modes(self, state: ManipulationState) -> list[Mode]:
        d = np.asarray(self.seat_m) - state.target.position
        phi = math.atan2(d[1], d[0])
        theta = math.atan2(math.hypot(d[0], d[1]), d[2])
        if state.task == "place":
            theta -= self.place_lift_deg * DEG
        seat = clamp_view(theta, phi, self.radius_m, margin=MARGIN)
        check = clamp_view(self.check_theta_deg * DEG, phi, self.radius_m)
        p = self.p_check_low if cues.gripper_height(state) < self.low_gripper_m else self.p_check_high
        return normalise([(seat, 1.0 - p), (check, p)])
