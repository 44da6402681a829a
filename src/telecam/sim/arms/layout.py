"""Where the two arms stand and what they carry: named constants of the two-arm workplace.

The paper's text gives no coordinates for the arms (Fig. 1 and 2(a) show them; Sec. 3.3 names
them), so the placement follows its geometry: the camera arm (UR10e) stands beyond the table's
``+x`` edge on the bisector of the feasible region (``phi = 20`` deg, the middle of
``[-50, 90]`` deg, the region the paper bounds "due to the mechanical limit of the camera robot
arm"); the gripper arm (UR16e) stands opposite, beyond the ``-x`` edge, facing the operator's
view. Both bases sit on pedestals level with the table top. World frame z up, metres, radians.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError
from telecam.geometry.rotations import rot_z
from telecam.sim import constants as C

__all__ = [
    "CAMERA_ARM",
    "CAMERA_MOUNT_OFFSET",
    "CONTROL_DT",
    "GRIPPER_ARM",
    "GRIPPER_FLANGE_OFFSET",
    "JOINT_NAMES",
    "Mount",
]

JOINT_NAMES: Final = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")
"""The six joints of a UR arm, base to flange (joint names are ``<prefix>_<name>``)."""
CONTROL_DT: Final = 0.01
"""The inverse kinematics' control period, seconds (100 Hz; joint targets between ticks are held)."""
GRIPPER_FLANGE_OFFSET: Final = (
    -C.FINGER_TIP_BELOW_TCP + 2 * C.FINGER_HALF_SIZE[2] + 2 * C.PALM_HALF_SIZE[2] + 2 * C.WRIST_HALF_LENGTH
)
"""Distance from the UR16e's flange to the gripper's TCP along the flange's z axis, metres (the top
of the gripper's wrist is bolted to the flange)."""
CAMERA_MOUNT_OFFSET: Final = 0.04
"""Distance from the UR10e's flange to the camera's optical centre along the flange's z, metres."""
CAMERA_BODY_HALF_SIZE: Final = (0.045, 0.0125, 0.0125)
"""Half extents of the camera's housing (a RealSense D435 is 90 x 25 x 25 mm), metres."""
PEDESTAL_RADIUS: Final = 0.11
"""Radius of the column each arm stands on, metres (it reaches from the floor to the base)."""
JOINT_KP: Final = (8000.0, 8000.0, 6000.0, 1500.0, 1500.0, 800.0)
"""Position gains of the joint servos, N m/rad (base to flange)."""
JOINT_KV: Final = (400.0, 400.0, 250.0, 40.0, 40.0, 20.0)
"""Velocity gains of the joint servos, N m s/rad."""
JOINT_ARMATURE: Final = (2.0, 2.0, 1.0, 0.3, 0.3, 0.2)
"""Reflected rotor inertia of the joints (harmonic drives), kg m^2."""
JOINT_TORQUE_NM: Final = (330.0, 330.0, 150.0, 56.0, 56.0, 56.0)
"""Largest joint torques, N m (the UR10e's published figures; the UR16e's are the same sizes)."""


@dataclass(frozen=True)
class Mount:
    """An arm's base: ``prefix`` of its names, ``position`` ``(x, y, z)`` of the base frame's origin
    (the bottom of the base, metres, world frame), ``yaw`` of its x axis about world z (rad)."""

    prefix: str
    position: tuple[float, float, float]
    yaw: float

    def __post_init__(self) -> None:
        if not self.prefix.isidentifier():
            raise ConfigError(f"arm prefix must be an identifier, got {self.prefix!r}")
        if len(self.position) != 3 or not all(np.isfinite(v) for v in (*self.position, self.yaw)):
            raise ConfigError(f"arm mount {self.prefix!r}: position must be 3 finite numbers and yaw finite")

    def to_world(self) -> NDArray[np.float64]:
        """The base frame in the world, ``(4, 4)``."""
        t = np.eye(4)
        t[:3, :3] = rot_z(self.yaw)
        t[:3, 3] = self.position
        return t

    def joint(self, i: int) -> str:
        """Name of joint ``i`` (0..5) of this arm."""
        return f"{self.prefix}_{JOINT_NAMES[i]}"

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(self.joint(i) for i in range(6))


_CAMERA_PHI = np.radians(20.0)
_CAMERA_DISTANCE = 1.0
GRIPPER_ARM: Final = Mount("ur16e", (-0.52, 0.0, C.TABLE_TOP_Z), np.pi)
"""The UR16e stands beyond the table's ``-x`` edge; its base x axis points away from the table (at
``shoulder_pan = 0`` a UR arm stretches along its base's ``-x``: over the table)."""
CAMERA_ARM: Final = Mount(
    "ur10e",
    (round(_CAMERA_DISTANCE * np.cos(_CAMERA_PHI), 4), round(_CAMERA_DISTANCE * np.sin(_CAMERA_PHI), 4), C.TABLE_TOP_Z),
    float(_CAMERA_PHI),
)
"""The UR10e stands 1.0 m from the table's centre at ``phi = 20`` deg, beyond the ``+x`` edge (closer, the
camera's poses 0.6 m from a target fold the arm tight against itself)."""
