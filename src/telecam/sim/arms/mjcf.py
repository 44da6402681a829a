"""MJCF of a UR arm from its DH parameters, and the two-arm kinematic model the solvers use.

A body per DH link: body ``i`` sits at the origin of DH frame ``i - 1`` and turns about its own
z (joint ``i``); its child is at ``(a_i, 0, d_i)`` turned by ``alpha_i`` about x, so that the
model's flange frame is the DH chain's frame 6 exactly (tested against
:func:`telecam.sim.arms.ur.flange_pose`). The links are capsules of about the real arm's size,
beside the DH lines where the real shells are (see :class:`telecam.sim.arms.ur.URArm`); no mesh
is read. The geoms are named ``<prefix>_<link>`` so that collision pairs can name them.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from telecam.sim import constants as C
from telecam.sim.arms.layout import (
    CAMERA_ARM,
    CAMERA_BODY_HALF_SIZE,
    CAMERA_MOUNT_OFFSET,
    GRIPPER_ARM,
    GRIPPER_FLANGE_OFFSET,
    JOINT_ARMATURE,
    JOINT_KP,
    JOINT_KV,
    JOINT_TORQUE_NM,
    PEDESTAL_RADIUS,
    Mount,
)
from telecam.sim.arms.ur import UR10E, UR16E, URArm

__all__ = [
    "ARM_CAMERA",
    "CAMERA_SITE",
    "LINKS",
    "arm_actuators",
    "arm_body",
    "arm_excludes",
    "camera_tool",
    "kinematic_mjcf",
    "link_geoms",
]

LINKS = ("base", "shoulder", "shoulder_joint", "upper_arm", "elbow", "forearm", "wrist_1", "wrist_2", "wrist_3")
"""The capsules of one arm, base to flange (geom names ``<prefix>_<link>``)."""
ARM_CAMERA = "arm_camera"
"""The MuJoCo camera on the camera arm's flange: the operator's view in the two-arm workplace."""
CAMERA_SITE = "camera_site"
"""Site at the camera's optical centre, axes as MuJoCo's camera (x right, y up, z back)."""
ARM_COLOUR = (0.62, 0.65, 0.70, 1.0)
JOINT_COLOUR = (0.20, 0.35, 0.60, 1.0)
PEDESTAL_GAP = 0.02
"""The pedestal's top is this far (metres) below the base frame's origin (the base's plate)."""
_LINK_MASS = (4.0, 7.4, 0.0, 10.5, 0.0, 4.3, 2.2, 2.0, 0.9)
"""Masses of the links' capsules, kg (about the UR16e's; the arms are gravity compensated)."""


def _f(values: float | Iterable[float]) -> str:
    if isinstance(values, int | float | np.floating):
        return f"{float(values):.10g}"
    return " ".join(f"{float(v):.10g}" for v in values)


PHYSICS_CONTACT = 'contype="2" conaffinity="1"'
"""Contact bits of the arms in the physics: they touch the cubes and the table, not each other
(keeping the arms apart is the inverse kinematics' job)."""
SOLVER_CONTACT = 'contype="1" conaffinity="1"'
"""Contact bits of every geom in the solvers' model: every pair may be tested."""


def _capsule(
    name: str, a: Iterable[float], b: Iterable[float], radius: float, mass: float, rgba: Iterable[float]
) -> str:
    return (
        f'<geom name="{name}" type="capsule" fromto="{_f([*a, *b])}" size="{_f(radius)}" mass="{_f(max(mass, 0.1))}" '
        f'rgba="{_f(rgba)}" {PHYSICS_CONTACT}/>'
    )


def _child(arm: URArm, i: int) -> str:
    """Placement of DH frame ``i + 1``'s body in body ``i`` (0-based link of joint ``i``)."""
    quat = (np.cos(arm.alpha[i] / 2), np.sin(arm.alpha[i] / 2), 0.0, 0.0)
    return f'pos="{_f((arm.a[i], 0.0, arm.d[i]))}" quat="{_f(quat)}"'


def link_geoms(prefix: str) -> tuple[str, ...]:
    """The geom names of an arm's links."""
    return tuple(f"{prefix}_{link}" for link in LINKS)


def arm_body(arm: URArm, mount: Mount, tool: str, *, pedestal: bool = True) -> str:
    """The body tree of ``arm`` on ``mount`` with ``tool`` (MJCF text placed in the flange body,
    whose z axis points out of the flange)."""
    n = [f"{mount.prefix}_{link}" for link in LINKS]
    big, ua, fa, wr = arm.big_radius, arm.upper_arm_radius, arm.forearm_radius, arm.wrist_radius
    so, fo = arm.shoulder_offset, arm.forearm_offset
    d1, a2, a3, d4, d5, d6 = arm.d[0], arm.a[1], arm.a[2], arm.d[3], arm.d[4], arm.d[5]
    m = _LINK_MASS
    links = [
        _capsule(n[1], (0, 0, 0.06), (0, 0, d1), big, m[1], JOINT_COLOUR),
        _capsule(n[2], (0, 0, 0), (0, 0, so), big, m[2], JOINT_COLOUR)
        + _capsule(n[3], (0, 0, so), (a2, 0, so), ua, m[3], ARM_COLOUR),
        _capsule(n[4], (0, 0, so), (0, 0, fo), ua, m[4], JOINT_COLOUR)
        + _capsule(n[5], (0, 0, fo), (a3, 0, fo), fa, m[5], ARM_COLOUR),
        _capsule(n[6], (0, 0, fo), (0, 0, d4), wr, m[6], JOINT_COLOUR),
        _capsule(n[7], (0, 0, -0.02), (0, 0, d5 - wr), wr, m[7], JOINT_COLOUR),
        _capsule(n[8], (0, 0, -0.03), (0, 0, d6 - 0.045), wr, m[8], JOINT_COLOUR),
    ]
    inner = f'<body name="{mount.prefix}_flange" {_child(arm, 5)}>{tool}</body>'
    for i in reversed(range(6)):
        joint = (
            f'<joint name="{mount.joint(i)}" type="hinge" axis="0 0 1" range="{_f((arm.lower[i], arm.upper[i]))}" '
            f'armature="{_f(JOINT_ARMATURE[i])}" damping="1"/>'
        )
        placement = 'pos="0 0 0"' if i == 0 else _child(arm, i - 1)
        inner = f'<body name="{mount.prefix}_link{i + 1}" {placement} gravcomp="1">{joint}{links[i]}{inner}</body>'
    yaw = (np.cos(mount.yaw / 2), 0.0, 0.0, np.sin(mount.yaw / 2))
    column = ""
    if pedestal:
        z = mount.position[2] - PEDESTAL_GAP
        column = (
            f'<geom name="{mount.prefix}_pedestal" type="cylinder" pos="{_f((*mount.position[:2], z / 2))}" '
            f'size="{_f((PEDESTAL_RADIUS, z / 2))}" rgba="0.3 0.3 0.32 1" {PHYSICS_CONTACT}/>'
        )
    base = _capsule(n[0], (0, 0, 0.0), (0, 0, 0.005), 0.09, _LINK_MASS[0], ARM_COLOUR)
    return f'{column}<body name="{mount.prefix}_base" pos="{_f(mount.position)}" quat="{_f(yaw)}">{base}{inner}</body>'


def arm_actuators(mount: Mount) -> str:
    """Position servos on the six joints of the arm on ``mount`` (named as the joints)."""
    return "".join(
        f'<position name="{j}" joint="{j}" kp="{_f(JOINT_KP[i])}" kv="{_f(JOINT_KV[i])}" ctrllimited="false" '
        f'forcerange="{_f((-JOINT_TORQUE_NM[i], JOINT_TORQUE_NM[i]))}"/>'
        for i, j in enumerate(mount.joints)
    )


def arm_excludes(mount: Mount) -> str:
    """Contact exclusions of the arm on ``mount``: its base is welded to the world, so MuJoCo's
    parent-child filter does not keep it from its first two links."""
    p = mount.prefix
    return "".join(f'<exclude body1="{p}_base" body2="{p}_link{i}"/>' for i in (1, 2))


def camera_tool(width: int = C.DEFAULT_WIDTH, height: int = C.DEFAULT_HEIGHT) -> str:
    """The camera on the camera arm's flange: a housing, :data:`ARM_CAMERA` and :data:`CAMERA_SITE`.

    The camera looks along the flange's z (MuJoCo cameras look along their -z)."""
    hz = CAMERA_BODY_HALF_SIZE[2]
    return (
        f'<body name="camera_mount" pos="0 0 {_f(CAMERA_MOUNT_OFFSET)}" quat="0 1 0 0">'
        f'<camera name="{ARM_CAMERA}" fovy="{_f(C.FOVY_DEG)}" resolution="{width} {height}"/>'
        f'<site name="{CAMERA_SITE}" size="0.005" rgba="0 1 0 0"/>'
        f'<geom name="camera_body" type="box" pos="0 0 {_f(hz + 0.002)}" size="{_f(CAMERA_BODY_HALF_SIZE)}" '
        f'mass="0.1" rgba="0.1 0.1 0.1 1" {PHYSICS_CONTACT}/>'
        f'<geom name="camera_bracket" type="capsule" fromto="0 0 {_f(2 * hz)} 0 0 {_f(CAMERA_MOUNT_OFFSET)}" '
        f'size="0.02" mass="0.1" rgba="0.1 0.1 0.1 1" contype="0" conaffinity="0"/>'
        f"</body>"
    )


def rigid_gripper_tool() -> str:
    """The gripper as one rigid block (fingers open) with the TCP site ``tcp``: the solvers' model of it."""
    half = (C.PALM_HALF_SIZE[0], C.PALM_HALF_SIZE[1], GRIPPER_FLANGE_OFFSET / 2 - 0.01)
    return (
        f'<body name="gripper" pos="0 0 {_f(GRIPPER_FLANGE_OFFSET)}" quat="0 1 0 0">'
        f'<site name="tcp" size="0.003"/>'
        f'<geom name="gripper_block" type="box" pos="0 0 {_f(GRIPPER_FLANGE_OFFSET / 2 - 0.01)}" '
        f'size="{_f(half)}" mass="1" rgba="0.15 0.15 0.17 1" {PHYSICS_CONTACT}/></body>'
    )


def kinematic_mjcf() -> str:
    """The two arms, their tools as rigid blocks and the table top: the model of the inverse
    kinematics and the reachability test (no cubes, no fingers, no actuators).

    >>> import mujoco
    >>> mujoco.MjModel.from_xml_string(kinematic_mjcf()).nq
    12
    """
    hx, hy = C.TABLE_HALF_SIZE
    t = C.TABLE_THICKNESS
    table = (
        f'<geom name="table" type="box" pos="0 0 {_f(C.TABLE_TOP_Z - t / 2)}" size="{_f((hx, hy, t / 2))}" '
        f"{SOLVER_CONTACT}/>"
    )
    floor = f'<geom name="floor" type="plane" size="3 3 0.1" {SOLVER_CONTACT}/>'
    arms = arm_body(UR16E, GRIPPER_ARM, rigid_gripper_tool()) + arm_body(UR10E, CAMERA_ARM, camera_tool())
    return (
        f'<mujoco model="telecam-arms"><compiler angle="radian" autolimits="true"/>'
        f"<worldbody>{floor}{table}{arms.replace(PHYSICS_CONTACT, SOLVER_CONTACT)}</worldbody>"
        f"<contact>{arm_excludes(GRIPPER_ARM)}{arm_excludes(CAMERA_ARM)}</contact></mujoco>"
    )
