"""Pure-numpy geometry: viewpoints, the feasible region, candidates, frames, symmetry."""

from telecam.geometry.candidates import DEFAULT_CANDIDATES, CandidateSet, fibonacci_sphere
from telecam.geometry.distance import angle_between, angle_to_path
from telecam.geometry.region import DEFAULT_REGION, RADIUS_TOLERANCE_M, FeasibleRegion
from telecam.geometry.rotations import quat_from_yaw, quat_multiply, quat_to_matrix, quat_to_yaw, rot_z
from telecam.geometry.spherical import (
    DEFAULT_RADIUS_M,
    Viewpoint,
    deg,
    directions_to_spherical,
    rad,
    spherical_to_directions,
    unit,
    wrap_angle,
)
from telecam.geometry.symmetry import canonical_frame, equivalent_frames

__all__ = [
    "DEFAULT_CANDIDATES",
    "DEFAULT_RADIUS_M",
    "DEFAULT_REGION",
    "RADIUS_TOLERANCE_M",
    "CandidateSet",
    "FeasibleRegion",
    "Viewpoint",
    "angle_between",
    "angle_to_path",
    "canonical_frame",
    "deg",
    "directions_to_spherical",
    "equivalent_frames",
    "fibonacci_sphere",
    "quat_from_yaw",
    "quat_multiply",
    "quat_to_matrix",
    "quat_to_yaw",
    "rad",
    "rot_z",
    "spherical_to_directions",
    "unit",
    "wrap_angle",
]
