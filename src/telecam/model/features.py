"""The model's inputs: the state and the candidates in the target's canonical local frame.

All inputs but the ``world`` ones are expressed in the target frame chosen by
:func:`telecam.geometry.symmetry.canonical_frame` (the equivalent frame in which the
current view's azimuth lies in ``[-pi/n, pi/n)``), so a prediction needs one pass and states that
differ by a turn of a symmetric target share their target-frame inputs. Scales make every feature O(1).

State features (``STATE_DIM``): current view direction (3), radius offset (1); gripper
position relative to the target (3, per ``POSITION_SCALE_M``); the horizontal offset from
gripper to target as a direction (2, see below) and a distance (1, per ``OFFSET_SCALE_M``) — the
error the operator is correcting, given the scale it has near the target; gripper yaw
relative to the frame as ``sin 2psi, cos 2psi`` (the parallel gripper is the same after a
half turn) and ``sin m psi, cos m psi`` with ``m = lcm(2, n)`` (the yaw error to a target of
symmetry ``n``: zero when the fingers are square to a face) (4); opening (1); task one-hot (2);
the target's world x, y (2, see ``world`` below).
Motion features (``history_steps x 4``): the gripper's displacement from its current pose at
``history_steps`` times evenly spread over the last ``history_s`` seconds, in the frame (3,
per ``MOTION_SCALE_M``), and its yaw change (1, radians).
Candidate features (``CANDIDATE_DIM``): direction (3), its cosine to the current view (1), the
cosine of its horizontal direction to the horizontal offset (1), its world horizontal direction
(2, see ``world``), the side it lies on (``sines``, features v6): the sine of the azimuth from
the current view's and from the offset's horizontal direction to its own, times that direction's
length (2); how it lies to the fingers' closing axis (``axis``, v6): ``cos 2a, sin 2a`` with ``a``
the azimuth from the gripper's yaw to the candidate's (+1 along the axis, -1 across it) (2); and — the last
``MOTION_CANDIDATE_DIM``, derived from the history, so the networks without motion drop them —
the cosine and (``sines``) the sine of its horizontal direction to the horizontal heading of the
last motion (2). Every relation between a candidate and a direction the state defines is given
as these pairs, whatever the frame: a view square to the axis of an error or a motion shows it
best, and which side of it an operator prefers is the sine's sign.

The ``paper`` layout (:data:`LAYOUTS`) is exactly the paper's inputs, as a baseline for what the
engineered ones add: the state is the current view (3 + radius 1), the gripper's position (3)
and orientation (the first two columns of its rotation, 6) in the same canonical frame, and E's
motion; a candidate is its direction (3). :data:`ABLATIONS` names each engineered feature of the
``telecam`` layout, so that a model can be trained without it (docs/model.md, the ablation):
``canonical`` (the target's own frame instead of the canonical one), ``yaw`` (the plain
orientation of the paper instead of the symmetric yaw features), ``cosines`` (the offset and
heading cosines of the candidates, and with them their sines), ``sines`` and ``axis`` (features
v6, above), ``size_weighting`` (unit directions), ``task``, ``opening`` and ``world`` (features
v4): where things are in the *world*, which the target's frame hides: the
target's position on the table (x, y per ``WORKSPACE_SCALE_M``, in the state) and each
candidate's world horizontal direction (2). The feasible region, the arms' bases and the
operator's seat are fixed in the world, so which side of a symmetric cube is reachable or
preferred is not a function of the target-frame inputs alone.

The two directions (offset and heading) are unit vectors times how plain they are,
``min(1, size / scale)`` with ``OFFSET_SCALE_M`` and ``HEADING_SCALE_M``: the direction of a
millimetre of offset or of hand tremor is noise, and a unit vector would present it as sure
(and jump as the size crosses zero); both are zero for no offset or no motion, and so are the
cosines computed from them. The default model (:data:`DEFAULT_ABLATE`) leaves this weighting, the
``world`` features and v6's ``sines`` and ``axis`` out: they did not pass the ablation's rule
where they were measured on the frozen operator families (docs/model.md); :func:`encode_state`
itself computes what its ``ablate`` says (by default everything).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from telecam.data.state import ManipulationState
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.rotations import quat_to_matrix, quat_to_yaw
from telecam.geometry.spherical import DEFAULT_RADIUS_M, wrap_angle
from telecam.geometry.symmetry import canonical_frame

__all__ = [
    "ABLATIONS",
    "CANDIDATE_DIM",
    "DEFAULT_ABLATE",
    "FEATURES_VERSION",
    "LAYOUTS",
    "MOTION_CANDIDATE_DIM",
    "STATE_DIM",
    "EncodedState",
    "encode_candidates",
    "encode_state",
    "input_dims",
    "motion_dim",
]

FEATURES_VERSION = 6
"""The layout of the inputs below; bump it whenever they change (checkpoints record it)."""
STATE_DIM = 19
CANDIDATE_DIM = 13
MOTION_CANDIDATE_DIM = 2
LAYOUTS = ("telecam", "paper")
ABLATIONS = ("canonical", "yaw", "cosines", "sines", "axis", "size_weighting", "task", "opening", "world")
DEFAULT_ABLATE: tuple[str, ...] = ("axis", "sines", "size_weighting", "world")
"""The engineered features the default model leaves out (features v6): those that failed the
ablation's rule on the frozen operator families (docs/model.md, "Input layouts and the
ablation"): a feature stays only if it helps on them on average and costs none of them more
than 1 deg of mean error."""
PAPER_STATE_DIM = 13
"""view 3, radius 1, gripper position 3, its plain orientation 6."""
PLAIN_ORIENTATION_DIM = 6
POSITION_SCALE_M = 0.05
OFFSET_SCALE_M = 0.02
MOTION_SCALE_M = 0.05
HEADING_SCALE_M = 0.02
RADIUS_SCALE_M = 0.1
OPENING_SCALE_M = 0.085
TASK_INDEX = {"pick": 0, "place": 1}
WORKSPACE_SCALE_M = 0.2
"""The target's world x, y are given per this (the table's reach is about +-0.2 m)."""

F32 = NDArray[np.float32]


def motion_dim(history_steps: int) -> int:
    """Width of the motion features for ``history_steps`` resampled poses."""
    return 4 * history_steps


def check_inputs(layout: str, ablate: tuple[str, ...]) -> None:
    """A clear error for an unknown layout or ablation (ablations apply to ``telecam`` only)."""
    if layout not in LAYOUTS:
        raise UnknownChoiceError("input layout", layout, LAYOUTS)
    for a in ablate:
        if a not in ABLATIONS:
            raise UnknownChoiceError("ablation", a, ABLATIONS)
    if ablate and layout != "telecam":
        raise ConfigError(f"--ablate applies to the telecam inputs only, not to --features {layout}")


def input_dims(layout: str = "telecam", ablate: tuple[str, ...] = ()) -> tuple[int, int, int]:
    """``(state, candidate, motion_candidate)`` widths of a layout with ``ablate`` removed.

    >>> input_dims(), input_dims("paper"), input_dims(ablate=("yaw",))
    ((19, 13, 2), (13, 3, 0), (21, 13, 2))
    """
    check_inputs(layout, ablate)
    if layout == "paper":
        return PAPER_STATE_DIM, 3, 0
    return STATE_DIM + (PLAIN_ORIENTATION_DIM - 4 if "yaw" in ablate else 0), CANDIDATE_DIM, MOTION_CANDIDATE_DIM


@dataclass(frozen=True, eq=False)
class EncodedState:
    """One state's inputs. ``frame``: local-to-world rotation ``(3, 3)``; ``state`` ``(STATE_DIM,)``;
    ``motion`` ``(4 * history_steps,)``; ``view`` the current view's local unit direction ``(3,)``;
    ``offset`` the horizontal direction ``(2,)`` from the gripper to the target, local; ``heading`` the
    horizontal direction ``(2,)`` of the gripper's motion over the history; both of length
    ``min(1, size / scale)`` (see the module docstring)."""

    frame: NDArray[np.float64]
    state: F32
    motion: F32
    view: NDArray[np.float64]
    offset: NDArray[np.float64]
    heading: NDArray[np.float64]
    layout: str = "telecam"
    world: bool = True
    axis: NDArray[np.float64] | None = None
    """The gripper's closing axis, horizontal, local ``(cos psi, sin psi)``; None without ``axis``."""
    sines: bool = True


def _plain_orientation(frame: NDArray[np.float64], quaternion: NDArray[np.float64]) -> list[float]:
    """The gripper's rotation in ``frame``, its first two columns (continuous, 6 numbers)."""
    local = frame.T @ quat_to_matrix(quaternion)
    return [float(x) for x in local[:, :2].T.ravel()]


def encode_state(
    s: ManipulationState, history_s: float, history_steps: int, layout: str = "telecam", ablate: tuple[str, ...] = ()
) -> EncodedState:
    """The model inputs for one state (see the module docstring for the layout and ``ablate``).

    Scalars are handled as Python floats: this runs once per prediction, where numpy's
    per-call cost on 3-vectors would dominate.
    """
    offset = s.view_offset
    if "canonical" in ablate:
        frame = quat_to_matrix(s.target.quaternion)
    else:
        frame = canonical_frame(s.target.quaternion, s.target.symmetry, offset)
    (vx, vy, vz), (gx, gy, gz) = (np.stack([offset, s.gripper.position - s.target.position]) @ frame).tolist()
    radius = math.sqrt(vx * vx + vy * vy + vz * vz)
    view = [vx / radius, vy / radius, vz / radius] if radius > 0 else [0.0, 0.0, 0.0]
    horizontal = math.hypot(gx, gy)
    motion = _motion(s, frame, history_s, history_steps)
    pose = [(radius - DEFAULT_RADIUS_M) / RADIUS_SCALE_M, gx / POSITION_SCALE_M, gy / POSITION_SCALE_M,
            gz / POSITION_SCALE_M]  # fmt: skip
    if layout == "paper":
        state = [*view, *pose, *_plain_orientation(frame, s.gripper.quaternion)]
        zero = np.zeros(2)
        return EncodedState(frame, np.array(state, dtype=np.float32), motion, np.array(view), zero, zero, layout)
    # the direction of a vanishing offset is noise: its length is min(1, horizontal / OFFSET_SCALE_M)
    unit_only = "size_weighting" in ablate
    scale_g = max(horizontal, 1e-12 if unit_only else OFFSET_SCALE_M)
    towards = [-gx / scale_g, -gy / scale_g]
    psi = float(quat_to_yaw(s.gripper.quaternion)) - math.atan2(frame[1, 0], frame[0, 0])
    if "yaw" in ablate:
        yaw = _plain_orientation(frame, s.gripper.quaternion)
    else:
        m = math.lcm(2, int(s.target.symmetry))
        yaw = [math.sin(2 * psi), math.cos(2 * psi), math.sin(m * psi), math.cos(m * psi)]
    task = [0.0, 0.0]
    if "task" not in ablate:
        task[TASK_INDEX[s.task]] = 1.0
    opening = 0.0 if "opening" in ablate else s.gripper.opening / OPENING_SCALE_M
    world = "world" not in ablate
    tx, ty = (float(s.target.position[0]), float(s.target.position[1])) if world else (0.0, 0.0)
    table = [tx / WORKSPACE_SCALE_M, ty / WORKSPACE_SCALE_M]
    state = [*view, *pose, *towards, horizontal / OFFSET_SCALE_M, *yaw, opening, *task, *table]
    mx, my = -float(motion[0]), -float(motion[1])  # minus the oldest displacement: where the gripper went
    norm = math.hypot(mx, my)
    # length min(1, distance / HEADING_SCALE_M)
    scale = max(norm, 1e-12 if unit_only else HEADING_SCALE_M / MOTION_SCALE_M)
    heading = [mx / scale, my / scale]
    if "cosines" in ablate:
        towards_c, heading_c = np.zeros(2), np.zeros(2)
    else:
        towards_c, heading_c = np.array(towards), np.array(heading)
    axis = None if "axis" in ablate else np.array([math.cos(psi), math.sin(psi)])
    return EncodedState(
        frame, np.array(state, dtype=np.float32), motion, np.array(view), towards_c, heading_c, world=world,
        axis=axis, sines="sines" not in ablate,
    )  # fmt: skip


def _motion(s: ManipulationState, frame: NDArray[np.float64], history_s: float, steps: int) -> F32:
    h = s.history
    if len(h) == 0:
        return np.zeros(4 * steps, dtype=np.float32)
    # the history, then the current pose at t = 0: rows [t, x, y, z, yaw]
    ends_at_zero = h[-1, 0] >= 0.0  # the history already ends at t = 0
    rows = np.empty((len(h) + (0 if ends_at_zero else 1), 5))
    rows[: len(h), :4] = h[:, :4]
    rows[: len(h), 4] = quat_to_yaw(h[:, 4:8])
    if not ends_at_zero:
        rows[-1, 0], rows[-1, 1:4], rows[-1, 4] = 0.0, s.gripper.position, quat_to_yaw(s.gripper.quaternion)
    if len(rows) < 2:
        return np.zeros(4 * steps, dtype=np.float32)
    # unwrap the yaw (steps of more than pi are taken the short way round) and make it relative
    rows[1:, 4] = rows[0, 4] + np.cumsum(wrap_angle(np.diff(rows[:, 4])))
    rows[:, 1:] -= rows[-1, 1:]
    # piecewise-linear resampling of all four channels at once, at times oldest first, excluding t = 0
    times = -history_s + history_s * np.arange(steps) / steps
    j = np.clip(np.searchsorted(rows[:, 0], times, side="right"), 1, len(rows) - 1)
    t0, t1 = rows[j - 1, 0], rows[j, 0]
    w = np.clip((times - t0) / np.where(t1 > t0, t1 - t0, 1.0), 0.0, 1.0)[:, None]
    v = rows[j - 1, 1:] * (1 - w) + rows[j, 1:] * w
    v[times < rows[0, 0]] = rows[0, 1:]
    out = np.empty((steps, 4), dtype=np.float32)
    out[:, :3] = v[:, :3] @ frame / MOTION_SCALE_M  # rows: frame.T @ (p - p0)
    out[:, 3] = v[:, 3]
    return out.ravel()


def encode_candidates(enc: EncodedState, directions: NDArray[np.float64]) -> F32:
    """Candidate features ``(N, CANDIDATE_DIM)`` (the ``paper`` layout: ``(N, 3)``) for world
    directions ``(N, 3)`` given a state's encoding."""
    local = directions @ enc.frame  # rows: frame.T @ d
    if enc.layout == "paper":
        return local.astype(np.float32)
    out = np.zeros((len(directions), CANDIDATE_DIM), dtype=np.float32)
    out[:, :3] = local
    out[:, 3] = local @ enc.view
    flat = np.maximum(np.hypot(local[:, 0], local[:, 1]), 1e-9)
    cx, cy = local[:, 0] / flat, local[:, 1] / flat  # the candidate's horizontal unit direction
    out[:, 4] = cx * enc.offset[0] + cy * enc.offset[1]
    if enc.world:
        out[:, 5:7] = directions[:, :2]  # the world's horizontal direction
    if enc.sines:  # the side: sin of the azimuth from the reference to the candidate, times its length
        out[:, 7] = enc.view[0] * cy - enc.view[1] * cx
        out[:, 8] = enc.offset[0] * cy - enc.offset[1] * cx
    if enc.axis is not None:  # along (+1) or across (-1) the fingers' closing axis, and which way round
        along = cx * enc.axis[0] + cy * enc.axis[1]
        across = enc.axis[0] * cy - enc.axis[1] * cx
        out[:, 9] = along * along - across * across
        out[:, 10] = 2.0 * along * across
    out[:, 11] = cx * enc.heading[0] + cy * enc.heading[1]
    if enc.sines:
        out[:, 12] = enc.heading[0] * cy - enc.heading[1] * cx
    return out
