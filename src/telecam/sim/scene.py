"""The workplace's MJCF, generated from :mod:`telecam.sim.constants` and a :class:`TaskSpec`.

No model file is read: :func:`build_mjcf` writes the whole scene (table, cubes, the place
target's X, the gripper and its actuators). Names that the simulator looks up are module
constants here (``RED_CUBE``, ``PAD_GEOMS``, ...).

The gripper's tool centre point (TCP, the point between the finger pads) is carried by three
slide joints along world x, y, z and a hinge about world z (the paper's 4 DoF), each driven by a
position actuator; gravity is compensated. Two finger slides, coupled by an equality, are driven
by one force-limited position actuator, so a grasp holds the cube by contact friction only.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.sim import constants as C
from telecam.sim.arms.layout import CAMERA_ARM, GRIPPER_ARM, GRIPPER_FLANGE_OFFSET
from telecam.sim.arms.mjcf import ARM_CAMERA, arm_actuators, arm_body, arm_excludes, camera_tool
from telecam.sim.arms.ur import UR10E, UR16E
from telecam.sim.tasks import Placement, TaskSpec

__all__ = [
    "ARM_ACTUATORS",
    "ARM_CAMERA",
    "ARM_JOINTS",
    "FINGER_ACTUATOR",
    "FINGER_JOINTS",
    "GRIPPER_BODY",
    "PAD_GEOMS",
    "RED_CUBE",
    "RIGS",
    "TARGET_MARK",
    "TCP_SITE",
    "build_mjcf",
    "cube_name",
    "support_index",
]

RIGS = ("floating", "ur")
"""What carries the gripper and the camera: the floating 4-DoF gripper and the ideal camera, or the two UR arms."""


def check_rig(rig: str) -> str:
    """``rig`` if it is one of :data:`RIGS`, else an :class:`~telecam.errors.UnknownChoiceError` naming them.

    >>> check_rig("arms")
    Traceback (most recent call last):
    ...
    telecam.errors.UnknownChoiceError: unknown rig 'arms'; choose one of: floating, ur
    """
    if rig not in RIGS:
        raise UnknownChoiceError("rig", rig, RIGS)
    return rig


RED_CUBE = "red_cube"
GRIPPER_BODY = "gripper"
ARM_JOINTS = ("gripper_x", "gripper_y", "gripper_z", "gripper_yaw")
ARM_ACTUATORS = ARM_JOINTS
FINGER_JOINTS = ("finger_left", "finger_right")
FINGER_ACTUATOR = "fingers"
PAD_GEOMS = ("pad_left", "pad_right")
TCP_SITE = "tcp"
TARGET_MARK = "target_mark"
"""Mocap body of the X marking a place target on the table (its pose is the target area's)."""
HIDDEN_GROUP = 3
"""Geom group that is never rendered (the floor that catches cubes falling off the table)."""
EXTENT_M = 1.5
"""The model's extent, metres (MuJoCo scales the clipping planes by it)."""


def cube_name(i: int) -> str:
    """Body (and geom) name of the ``i``-th wooden cube."""
    return f"cube_{i}"


def _f(values: float | Iterable[float]) -> str:
    if isinstance(values, int | float | np.floating):
        return f"{float(values):.6g}"
    return " ".join(f"{float(v):.6g}" for v in values)


def _quat_yaw(yaw: float) -> str:
    return _f((np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)))


def _contact(friction: Sequence[float]) -> str:
    return (
        f'condim="{C.CONTACT_CONDIM}" friction="{_f(friction)}" '
        f'solref="{_f(C.CONTACT_SOLREF)}" solimp="{_f(C.CONTACT_SOLIMP)}"'
    )


def _cube(name: str, p: Placement, rgba: Sequence[float], children: str = "") -> str:
    h = C.CUBE_HALF
    return (
        f'<body name="{name}" pos="{_f(p.centre)}" quat="{_quat_yaw(p.yaw)}"><freejoint name="{name}"/>'
        f'<geom name="{name}" type="box" size="{_f((h, h, h))}" mass="{_f(C.CUBE_MASS)}" rgba="{_f(rgba)}" '
        f"{_contact(C.CUBE_FRICTION)}/>{children}</body>"
    )


def _mark(pos: Sequence[float], yaw: float) -> str:
    """An X of two thin visual bars centred at ``pos``, turned by ``yaw`` (rad)."""
    size = _f((C.MARK_HALF_LENGTH, C.MARK_HALF_WIDTH, 0.0004))
    bars = "".join(
        f'<geom type="box" pos="{_f(pos)}" quat="{_quat_yaw(yaw + a)}" size="{size}" rgba="{_f(C.MARK_COLOUR)}" '
        f'contype="0" conaffinity="0" group="1"/>'
        for a in (np.pi / 4, -np.pi / 4)
    )
    return bars


def _table() -> str:
    hx, hy = C.TABLE_HALF_SIZE
    t = C.TABLE_THICKNESS
    top = (
        f'<geom name="table" type="box" pos="0 0 {_f(C.TABLE_TOP_Z - t / 2)}" size="{_f((hx, hy, t / 2))}" '
        f'rgba="{_f(C.TABLE_COLOUR)}" {_contact(C.TABLE_FRICTION)}/>'
    )
    leg_h = (C.TABLE_TOP_Z - t) / 2
    w = C.TABLE_LEG_HALF_WIDTH
    legs = "".join(
        f'<geom type="box" pos="{_f((sx * (hx - w), sy * (hy - w), leg_h))}" size="{_f((w, w, leg_h))}" '
        f'rgba="{_f(C.TABLE_COLOUR)}" contype="0" conaffinity="0"/>'
        for sx in (-1, 1)
        for sy in (-1, 1)
    )
    return top + legs


def _finger(side: str, sign: int) -> str:
    """A finger on the ``sign`` side of the TCP along local y, sliding outwards when opening."""
    px, py, pz = C.PAD_HALF_SIZE
    fx, fy, fz = C.FINGER_HALF_SIZE
    finger_z = -C.FINGER_TIP_BELOW_TCP + fz
    return (
        f'<body name="finger_{side}" gravcomp="1">'
        f'<joint name="finger_{side}" type="slide" axis="0 {sign} 0" range="0 {_f(C.FINGER_TRAVEL)}" '
        f'armature="0.01" damping="2"/>'
        f'<geom name="finger_{side}" type="box" pos="0 {_f(sign * (2 * py + fy))} {_f(finger_z)}" '
        f'size="{_f((fx, fy, fz))}" mass="{_f(C.FINGER_MASS)}" rgba="{_f(C.GRIPPER_COLOUR)}" '
        f"{_contact(C.CUBE_FRICTION)}/>"
        f'<geom name="pad_{side}" type="box" pos="0 {_f(sign * py)} 0" size="{_f((px, py, pz))}" mass="0.005" '
        f'rgba="{_f(C.PAD_COLOUR)}" {_contact(C.PAD_FRICTION)}/>'
        f"</body>"
    )


def _gripper() -> str:
    """The floating gripper: the gripper's body carried by three slides and a hinge about z."""
    lo, hi = C.WORKSPACE_LOW, C.WORKSPACE_HIGH
    axes = ("1 0 0", "0 1 0", "0 0 1")
    slides = "".join(
        f'<joint name="{j}" type="slide" axis="{a}" range="{_f((lo[i], hi[i]))}" armature="{_f(C.ARM_ARMATURE)}"/>'
        for i, (j, a) in enumerate(zip(ARM_JOINTS[:3], axes, strict=True))
    )
    yaw = f'<joint name="{ARM_JOINTS[3]}" type="hinge" axis="0 0 1" limited="false" armature="{_f(C.ARM_ARMATURE)}"/>'
    return f'<body name="{GRIPPER_BODY}" gravcomp="1">{slides}{yaw}{_gripper_parts()}</body>'


def _gripper_parts() -> str:
    """The gripper's TCP site, palm, wrist and fingers, in its body's frame (origin at the TCP)."""
    finger_top = -C.FINGER_TIP_BELOW_TCP + 2 * C.FINGER_HALF_SIZE[2]
    palm_z = finger_top + C.PALM_HALF_SIZE[2]
    wrist_z = finger_top + 2 * C.PALM_HALF_SIZE[2] + C.WRIST_HALF_LENGTH
    return (
        f'<site name="{TCP_SITE}" size="0.003" rgba="1 1 0 0"/>'
        f'<geom name="palm" type="box" pos="0 0 {_f(palm_z)}" size="{_f(C.PALM_HALF_SIZE)}" '
        f'mass="{_f(C.GRIPPER_MASS)}" rgba="{_f(C.GRIPPER_COLOUR)}" {_contact(C.CUBE_FRICTION)}/>'
        f'<geom name="wrist" type="cylinder" pos="0 0 {_f(wrist_z)}" '
        f'size="{_f((C.WRIST_RADIUS, C.WRIST_HALF_LENGTH))}" mass="0.1" rgba="{_f(C.GRIPPER_COLOUR)}" '
        f'contype="0" conaffinity="0"/>'
        f"{_finger('left', 1)}{_finger('right', -1)}"
    )


def _two_arms(width: int, height: int) -> str:
    """The UR16e with the gripper on its flange and the UR10e with the camera on its flange."""
    gripper = (
        f'<body name="{GRIPPER_BODY}" pos="0 0 {_f(GRIPPER_FLANGE_OFFSET)}" quat="0 1 0 0" gravcomp="1">'
        f"{_gripper_parts()}</body>"
    )
    return arm_body(UR16E, GRIPPER_ARM, gripper) + arm_body(UR10E, CAMERA_ARM, camera_tool(width, height))


def _two_arm_actuators_and_excludes() -> tuple[str, str]:
    return arm_actuators(GRIPPER_ARM) + arm_actuators(CAMERA_ARM), arm_excludes(GRIPPER_ARM) + arm_excludes(CAMERA_ARM)


def _actuators() -> str:
    lo, hi = C.WORKSPACE_LOW, C.WORKSPACE_HIGH
    out = [
        f'<position name="{a}" joint="{a}" kp="{_f(C.ARM_KP)}" kv="{_f(C.ARM_KV)}" ctrlrange="{_f((lo[i], hi[i]))}" '
        f'forcerange="{_f((-C.ARM_FORCE_N, C.ARM_FORCE_N))}"/>'
        for i, a in enumerate(ARM_ACTUATORS[:3])
    ]
    out.append(
        f'<position name="{ARM_ACTUATORS[3]}" joint="{ARM_JOINTS[3]}" kp="{_f(C.YAW_KP)}" kv="{_f(C.YAW_KV)}" '
        f'ctrllimited="false" forcerange="{_f((-C.YAW_TORQUE_NM, C.YAW_TORQUE_NM))}"/>'
    )
    return "".join(out) + _finger_actuator()


def _finger_actuator() -> str:
    return (
        f'<position name="{FINGER_ACTUATOR}" joint="{FINGER_JOINTS[0]}" kp="{_f(C.FINGER_KP)}" kv="{_f(C.FINGER_KV)}" '
        f'ctrlrange="0 {_f(C.FINGER_TRAVEL)}" forcerange="{_f((-C.GRIP_FORCE_N, C.GRIP_FORCE_N))}"/>'
    )


def support_index(spec: TaskSpec) -> int | None:
    """Index of the wooden cube that carries the place target, or ``None`` (target on the table)."""
    t = spec.target
    if t is None or t.level == 0:
        return None
    for i, c in enumerate(spec.cubes):
        if c.level == t.level - 1 and np.hypot(c.x - t.x, c.y - t.y) < 1e-6:
            return i
    raise ConfigError(f"task {spec.name!r}: no cube carries the place target at level {t.level}")


def build_mjcf(
    spec: TaskSpec, width: int = C.DEFAULT_WIDTH, height: int = C.DEFAULT_HEIGHT, rig: str = "floating"
) -> str:
    """MJCF text of the workplace for ``spec``, with an offscreen buffer of ``width`` x ``height`` pixels.

    ``rig``: ``"floating"`` (the gripper on three slides and a hinge, the default) or ``"ur"`` (the
    paper's two arms: the gripper on the UR16e's flange, the camera :data:`ARM_CAMERA` on the UR10e's,
    see :mod:`telecam.sim.arms`).

    >>> from telecam.sim.tasks import task_spec
    >>> "red_cube" in build_mjcf(task_spec("pick"), 160, 90)
    True
    """
    check_rig(rig)
    if not (16 <= width <= 8192 and 16 <= height <= 8192):
        raise ConfigError(f"render size must be 16..8192 pixels each, got {width}x{height}")
    support = support_index(spec)
    cubes = []
    for i, c in enumerate(spec.cubes):
        mark = _mark((0.0, 0.0, C.CUBE_HALF + 0.0004), 0.0) if support == i else ""
        cubes.append(_cube(cube_name(i), c, C.WOOD[i % len(C.WOOD)], mark))
    table_mark = ""
    if spec.target is not None and support is None:
        t = spec.target
        table_mark = (
            f'<body name="{TARGET_MARK}" mocap="true" pos="{_f((t.x, t.y, C.TABLE_TOP_Z))}" quat="{_quat_yaw(t.yaw)}">'
            f"{_mark((0.0, 0.0, 0.0004), 0.0)}</body>"
        )
    option = (
        f'<option timestep="{_f(C.TIMESTEP_S)}" gravity="{_f(C.GRAVITY)}" integrator="implicitfast" '
        f'cone="elliptic" impratio="10"/>'
    )
    visual = (
        f'<visual><quality offsamples="0" shadowsize="0"/>'
        f'<global offwidth="{width}" offheight="{height}" fovy="{_f(C.FOVY_DEG)}"/>'
        f'<map znear="{_f(C.CAMERA_ZNEAR_M / EXTENT_M)}" zfar="{_f(C.CAMERA_ZFAR_M / EXTENT_M)}"/>'
        f'<headlight active="0"/></visual>'
    )
    light = (
        f'<light name="sun" directional="true" pos="0 0 3" dir="{_f(C.LIGHT_DIRECTION)}" ambient="{_f(C.AMBIENT)}" '
        f'diffuse="{_f(C.DIFFUSE)}" specular="0.1 0.1 0.1" castshadow="false"/>'
    )
    coupling = (
        f'<equality><joint joint1="{FINGER_JOINTS[1]}" joint2="{FINGER_JOINTS[0]}" polycoef="0 1 0 0 0" '
        f'solref="0.004 1"/></equality>'
    )
    if rig == "floating":
        actuators, excludes = _actuators(), ""
    else:
        arm_actuators, excludes = _two_arm_actuators_and_excludes()
        actuators = arm_actuators + _finger_actuator()
    return f"""<mujoco model="telecam-{spec.name}">
<compiler angle="radian" autolimits="true"/>
{option}
<statistic center="0 0 {_f(C.TABLE_TOP_Z)}" extent="{_f(EXTENT_M)}"/>
{visual}
<worldbody>
{light}
<geom name="floor" type="plane" size="3 3 0.1" group="{HIDDEN_GROUP}"/>
{_table()}{table_mark}
{_cube(RED_CUBE, spec.red, C.RED)}
{"".join(cubes)}
{_gripper() if rig == "floating" else _two_arms(width, height)}
</worldbody>
<contact><exclude body1="finger_left" body2="finger_right"/>{excludes}</contact>
{coupling}
<actuator>{actuators}</actuator>
</mujoco>
"""
