"""The solvers' model of the two arms: joint configurations, tool poses and collision tests.

:class:`ArmsModel` compiles :func:`telecam.sim.arms.mjcf.kinematic_mjcf` (the arms, their tools as
rigid blocks, the table top) and answers, for joint angles of both arms, where the gripper's TCP
and the camera are and whether anything touches: one arm the other, an arm itself (links that
are not neighbours), or an arm the table. Poses are ``(4, 4)`` homogeneous transforms in the
world frame, metres; joint angles ``(6,)`` rad per arm, base to flange.
"""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.spherical import Viewpoint
from telecam.sim.arms.layout import CAMERA_ARM, CAMERA_MOUNT_OFFSET, GRIPPER_ARM, GRIPPER_FLANGE_OFFSET, Mount
from telecam.sim.arms.mjcf import CAMERA_SITE, kinematic_mjcf
from telecam.sim.arms.ur import UR10E, UR16E, URArm
from telecam.sim.viewing import view_axes

__all__ = ["ARMS", "ArmName", "ArmsModel", "camera_pose", "tcp_pose"]

FloatArray = NDArray[np.float64]
ArmName = Literal["gripper", "camera"]
ARMS: dict[str, tuple[URArm, Mount]] = {"gripper": (UR16E, GRIPPER_ARM), "camera": (UR10E, CAMERA_ARM)}
"""Each arm's kinematics and mount, by its job."""


def _tool(offset: float) -> FloatArray:
    """A tool frame ``offset`` metres out along the flange's z, its z turned back towards the flange."""
    t = np.diag([1.0, -1.0, -1.0, 1.0])
    t[2, 3] = offset
    return t


FLANGE_TO_TCP = _tool(GRIPPER_FLANGE_OFFSET)
"""The gripper's TCP in the UR16e's flange frame, ``(4, 4)`` (TCP z up when the gripper points down)."""
FLANGE_TO_CAMERA = _tool(CAMERA_MOUNT_OFFSET)
"""The camera in the UR10e's flange frame, ``(4, 4)``, axes as MuJoCo's camera (x right, y up, z back)."""


def tcp_pose(position: ArrayLike, yaw: float) -> FloatArray:
    """The TCP pose ``(4, 4)`` of the gripper at ``position`` (3,) metres, turned ``yaw`` rad about
    world z, pointing down (the floating gripper's convention).

    >>> tcp_pose([0.1, 0.0, 1.0], 0.0)[:3, 3].tolist()
    [0.1, 0.0, 1.0]
    """
    t = np.eye(4)
    c, s = np.cos(yaw), np.sin(yaw)
    t[:3, :3] = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
    t[:3, 3] = np.asarray(position, dtype=np.float64)
    return t


def camera_pose(view: Viewpoint, centre: ArrayLike) -> FloatArray:
    """The camera's pose ``(4, 4)`` at ``view`` about ``centre`` (3,), looking at it with no roll
    (its axes are the viewing frame of :func:`telecam.sim.viewing.view_axes`)."""
    t = np.eye(4)
    t[:3, :3] = view_axes(view)
    t[:3, 3] = view.position(centre)
    return t


class ArmsModel:
    """The compiled kinematic model of both arms (see the module docstring)."""

    def __init__(self) -> None:
        self.model = mujoco.MjModel.from_xml_string(kinematic_mjcf())
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.qpos_index: dict[str, NDArray[np.intp]] = {}
        for name, (_, mount) in ARMS.items():
            ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j in mount.joints]
            self.qpos_index[name] = np.array([m.jnt_qposadr[i] for i in ids], dtype=np.intp)
        self.tcp_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tcp")
        self.camera_site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, CAMERA_SITE)

    @staticmethod
    def arm(name: str) -> tuple[URArm, Mount]:
        """The kinematics and the mount of arm ``name`` (``"gripper"`` or ``"camera"``)."""
        if name not in ARMS:
            raise UnknownChoiceError("arm", name, ARMS)
        return ARMS[name]

    def set(self, gripper: ArrayLike | None = None, camera: ArrayLike | None = None) -> None:
        """Put the arms at joint angles ``gripper`` / ``camera`` (6,) rad (``None``: as they are)."""
        for name, q in (("gripper", gripper), ("camera", camera)):
            if q is not None:
                q = np.asarray(q, dtype=np.float64)
                if q.shape != (6,) or not np.all(np.isfinite(q)):
                    raise ConfigError(f"{name} arm: joint angles must be 6 finite numbers, got {q}")
                self.data.qpos[self.qpos_index[name]] = q
        mujoco.mj_kinematics(self.model, self.data)

    def q(self, name: str) -> FloatArray:
        """Joint angles (6,) of arm ``name`` now, rad."""
        self.arm(name)
        return self.data.qpos[self.qpos_index[name]].copy()

    def site_pose(self, site: int) -> FloatArray:
        t = np.eye(4)
        t[:3, :3] = self.data.site_xmat[site].reshape(3, 3)
        t[:3, 3] = self.data.site_xpos[site]
        return t

    def contacts(self) -> list[tuple[str, str]]:
        """The pairs of geoms (names) that touch now (after :meth:`set`)."""
        mujoco.mj_collision(self.model, self.data)
        m, d = self.model, self.data
        names = []
        for i in range(d.ncon):
            g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
            names.append((m.geom(g1).name, m.geom(g2).name))
        return names

    def in_collision(self) -> bool:
        """Whether any two geoms of the model touch now (after :meth:`set`)."""
        mujoco.mj_collision(self.model, self.data)
        return bool(self.data.ncon > 0)

    def flange_target(self, name: str, tool_pose: ArrayLike) -> FloatArray:
        """The flange pose, in arm ``name``'s base frame ``(4, 4)``, that puts its tool (the TCP or
        the camera) at ``tool_pose`` ``(4, 4)`` (world)."""
        _, mount = self.arm(name)
        tool = FLANGE_TO_TCP if name == "gripper" else FLANGE_TO_CAMERA
        return np.linalg.inv(mount.to_world()) @ np.asarray(tool_pose, dtype=np.float64) @ np.linalg.inv(tool)
