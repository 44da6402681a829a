"""The physics of one task: the compiled MuJoCo scene, its clock, the arm's controller, named handles.

:class:`Rig` knows nothing of phases, cameras or attempts (that is
:class:`telecam.sim.workplace.Workplace`); it lays out a :class:`TaskSpec`, advances time while
the arm's target moves at a commanded rate, records the gripper's pose history and reads the
poses of the bodies. Units: metres, seconds, radians, quaternions ``(w, x, y, z)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError
from telecam.geometry.reach import ViewReach
from telecam.geometry.rotations import quat_from_yaw, quat_to_matrix, quat_to_yaw
from telecam.sim import constants as C
from telecam.sim.history import PoseHistory
from telecam.sim.scene import (
    ARM_ACTUATORS,
    ARM_JOINTS,
    FINGER_ACTUATOR,
    FINGER_JOINTS,
    GRIPPER_BODY,
    PAD_GEOMS,
    RED_CUBE,
    TARGET_MARK,
    TCP_SITE,
    build_mjcf,
    cube_name,
    support_index,
)
from telecam.sim.tasks import TaskSpec

__all__ = ["Rig", "TargetArea"]

FloatArray = NDArray[np.float64]
SETTLE_STEPS = 100
"""Physics steps run by a layout, before time 0, so that the cubes rest on their supports."""
_LEAD = np.array([C.ARM_KV / C.ARM_KP] * 3 + [C.YAW_KV / C.YAW_KP])
"""Feed-forward lead (s) that cancels the tracking lag of the PD actuators at constant speed."""


@dataclass(frozen=True, eq=False)
class TargetArea:
    """The square a placed cube must cover: ``centre`` (3,) of a cube resting on it, its
    ``quaternion`` (4,) and the height ``surface_z`` of its support, metres."""

    centre: FloatArray
    quaternion: FloatArray
    surface_z: float

    @property
    def yaw(self) -> float:
        """Its rotation about world z, radians."""
        return float(quat_to_yaw(self.quaternion))


class Rig:
    """Model, data and named handles of the workplace for ``spec``'s task.

    The offscreen buffer is ``width`` x ``height`` pixels (the largest frame it can render).
    """

    rig = "floating"
    """The rig of the scene (see :data:`telecam.sim.scene.RIGS`); subclasses carry the others."""

    def __init__(self, spec: TaskSpec, width: int = C.DEFAULT_WIDTH, height: int = C.DEFAULT_HEIGHT) -> None:
        self.model = mujoco.MjModel.from_xml_string(build_mjcf(spec, width, height, self.rig))
        self.data = mujoco.MjData(self.model)
        m = self.model

        def jid(name: str) -> int:
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

        def bid(name: str) -> int:
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)

        self.n_cubes = len(spec.cubes)
        if self.rig == "floating":
            self._arm_qpos = np.array([m.jnt_qposadr[jid(j)] for j in ARM_JOINTS])
            self._arm_ctrl = np.array([mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a) for a in ARM_ACTUATORS])
        self._finger_qpos = np.array([m.jnt_qposadr[jid(j)] for j in FINGER_JOINTS])
        self._finger_ctrl = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, FINGER_ACTUATOR)
        self._gripper = bid(GRIPPER_BODY)
        self._tcp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, TCP_SITE)
        self.red = bid(RED_CUBE)
        self._red_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, RED_CUBE)
        self._pads = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in PAD_GEOMS}
        self.cubes = [bid(cube_name(i)) for i in range(self.n_cubes)]
        support = support_index(spec)
        self._support = self.cubes[support] if support is not None else None
        mark = bid(TARGET_MARK) if spec.target is not None and support is None else -1
        self._mark = int(m.body_mocapid[mark]) if mark >= 0 else None
        self.place_body = self._support if self._support is not None else (mark if mark >= 0 else None)
        """The body that shows the place target (the cube that carries it, or the mark), or ``None``."""
        self._free_qpos = {b: m.jnt_qposadr[m.body_jntadr[b]] for b in [self.red, *self.cubes]}
        period = round(1.0 / (C.HISTORY_RATE_HZ * C.TIMESTEP_S))
        self._history = PoseHistory(C.HISTORY_LEN, period, C.TIMESTEP_S)
        self.steps = 0
        """Physics steps since the layout."""
        self._asked = 0.0
        self._arm = np.zeros(4)

    # -- layout -------------------------------------------------------------------------------
    @property
    def camera_carrier_geoms(self) -> list[int]:
        """The geoms that move with the camera (its arm's): none on the floating rig."""
        return []

    @property
    def reach(self) -> ViewReach | None:
        """The camera's reach beyond the feasible region's bounds: ``None``, since the floating
        rig's ideal camera takes every view of the region (the arms' rig has one)."""
        return None

    def lay_out(self, spec: TaskSpec) -> None:
        """Reset the physics to ``spec``'s initial state (cubes, target mark, gripper open at rest)
        and the clock to 0, after ``SETTLE_STEPS`` steps that let the cubes settle."""
        if len(spec.cubes) != self.n_cubes:
            raise ConfigError(f"a rig of {self.n_cubes} cubes cannot lay out {spec.name!r} with {len(spec.cubes)}")
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        for body, p in zip([self.red, *self.cubes], [spec.red, *spec.cubes], strict=True):
            adr = self._free_qpos[body]
            d.qpos[adr : adr + 3] = p.centre
            d.qpos[adr + 3 : adr + 7] = quat_from_yaw(p.yaw)
        if self._mark is not None and spec.target is not None:
            d.mocap_pos[self._mark] = [spec.target.x, spec.target.y, spec.target.surface_z]
            d.mocap_quat[self._mark] = quat_from_yaw(spec.target.yaw)
        d.qpos[self._finger_qpos] = C.FINGER_TRAVEL
        self._arm = np.asarray(spec.gripper, dtype=np.float64)
        self._place_arm(spec)
        self._drive()
        self.set_fingers(open_=True)
        mujoco.mj_forward(m, d)
        for _ in range(SETTLE_STEPS):
            mujoco.mj_step(m, d)
        self.steps = 0
        self._asked = 0.0
        self._history.reset(0, self.gripper_pose7())

    @property
    def time(self) -> float:
        """Simulated seconds since the layout."""
        return self.steps * C.TIMESTEP_S

    def history(self) -> FloatArray:
        """The gripper's recent poses, ``(HISTORY_LEN, 8)`` rows ``[t, x, y, z, qw, qx, qy, qz]``,
        ``t`` seconds before now at ``HISTORY_RATE_HZ``, the last row now (``t = 0``)."""
        return self._history.window(self.steps, self.gripper_pose7())

    # -- control --------------------------------------------------------------------------------
    def advance(self, dt: float, rate: FloatArray | None = None) -> int:
        """Simulate ``dt`` seconds; returns the physics steps taken (at least one).

        Durations that are not whole steps are rounded so that the clock keeps up with the sum of
        the durations asked for: 30 calls of 1/30 s take exactly one second (17 or 16 steps each).

        The arm's target ``(x, y, z, yaw)`` moves at ``rate`` ``(vx, vy, vz, yaw_rate)`` (world
        frame, m/s and rad/s; ``None``: it holds still), kept in the workspace box and within
        ``MAX_TRACKING_ERROR`` of the TCP, so that a blocked gripper does not wind up.
        """
        low, high = np.array(C.WORKSPACE_LOW), np.array(C.WORKSPACE_HIGH)
        self._asked = max(self._asked + dt, self.time)
        n = max(1, round(self._asked / C.TIMESTEP_S) - self.steps)
        for _ in range(n):
            if rate is not None:
                now = self._tcp_now()
                arm = self._arm + rate * C.TIMESTEP_S
                arm[:3] = np.clip(arm[:3], now - C.MAX_TRACKING_ERROR, now + C.MAX_TRACKING_ERROR)
                arm[:3] = np.clip(arm[:3], low, high)
                self._arm = arm
            self._drive(rate)
            mujoco.mj_step(self.model, self.data)
            self.steps += 1
            if self._history.due(self.steps):
                self._history.record(self.steps, self.gripper_pose7())
        self._drive()
        return n

    def _place_arm(self, spec: TaskSpec) -> None:
        """Put the gripper at ``spec``'s start pose (before the settling steps)."""
        self.data.qpos[self._arm_qpos] = spec.gripper

    def _tcp_now(self) -> FloatArray:
        """The TCP's position now, ``(3,)`` (the floating rig's slides are the TCP's coordinates)."""
        return self.data.qpos[self._arm_qpos[:3]]

    def _drive(self, rate: FloatArray | None = None) -> None:
        """Set the arm actuators to the target, led by ``rate`` to cancel the PD's tracking lag."""
        self.data.ctrl[self._arm_ctrl] = self._arm if rate is None else self._arm + _LEAD * rate

    def set_fingers(self, *, open_: bool) -> None:
        """Command the fingers fully open or closed (the grip force is the actuator's limit)."""
        self.command_opening(C.GRIPPER_STROKE if open_ else 0.0)

    def command_opening(self, opening: float) -> None:
        """Command the distance between the finger pads, metres in ``[0, GRIPPER_STROKE]`` (a held
        cube slips out of a gap wider than itself)."""
        if not 0.0 <= opening <= C.GRIPPER_STROKE:
            raise ConfigError(f"finger opening must be in [0, {C.GRIPPER_STROKE}] m, got {opening!r}")
        self.data.ctrl[self._finger_ctrl] = opening / 2

    def finger_target(self) -> float:
        """The commanded distance between the finger pads, metres (:meth:`command_opening`)."""
        return float(2.0 * self.data.ctrl[self._finger_ctrl])

    # -- reading ---------------------------------------------------------------------------------
    def gripper_pose(self) -> tuple[FloatArray, FloatArray]:
        """TCP position ``(3,)`` and orientation ``(4,)`` (a pure yaw) in the world."""
        return self.data.site_xpos[self._tcp].copy(), self.data.xquat[self._gripper].copy()

    def gripper_pose7(self) -> FloatArray:
        """``[x, y, z, qw, qx, qy, qz]`` of the TCP."""
        return np.concatenate([self.data.site_xpos[self._tcp], self.data.xquat[self._gripper]])

    def opening(self) -> float:
        """Distance between the finger pads, metres (0 closed on nothing, ``GRIPPER_STROKE`` open)."""
        return float(max(0.0, self.data.qpos[self._finger_qpos].sum()))

    def body_pose(self, body: int) -> tuple[FloatArray, FloatArray]:
        """Position ``(3,)`` and quaternion ``(4,)`` of ``body``."""
        return self.data.xpos[body].copy(), self.data.xquat[body].copy()

    def target_area(self) -> TargetArea | None:
        """The place target now (it moves with the cube that carries it), or ``None`` (pick task)."""
        if self._support is not None:
            pos, quat = self.body_pose(self._support)
            up = quat_to_matrix(quat)[:, 2]
            return TargetArea(pos + up * C.CUBE_SIZE, quat, float(pos[2] + C.CUBE_HALF))
        if self._mark is not None:
            base = self.data.mocap_pos[self._mark].copy()
            quat = self.data.mocap_quat[self._mark].copy()
            return TargetArea(base + np.array([0.0, 0.0, C.CUBE_HALF]), quat, float(base[2]))
        return None

    def pads_touch_red(self) -> bool:
        """Whether both finger pads are in contact with the red cube."""
        d = self.data
        touching = set()
        for i in range(d.ncon):
            g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
            if self._red_geom in (g1, g2):
                touching.update({g1, g2} & self._pads)
        return touching == self._pads

    def red_in_gripper_frame(self) -> FloatArray:
        """The red cube's centre in the TCP's frame ``(3,)``, metres (x, y: across and along the fingers)."""
        pos, quat = self.gripper_pose()
        return quat_to_matrix(quat).T @ (self.data.xpos[self.red] - pos)
