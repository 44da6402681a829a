"""The two arms inside a compiled workplace of the ``"ur"`` rig: their joints, servos and camera.

:class:`ArmHandles` finds, by name, each arm's joint positions and servo inputs in a model built by
:func:`telecam.sim.scene.build_mjcf` with ``rig="ur"``, puts the arms at joint angles (positions
and servo targets together, so that nothing jumps when the physics starts) and points MuJoCo's
render camera through the camera on the UR10e's flange. Joint angles ``(6,)`` rad per arm.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError
from telecam.sim.arms.layout import CAMERA_ARM, GRIPPER_ARM
from telecam.sim.arms.mjcf import ARM_CAMERA

__all__ = ["ArmHandles"]


class ArmHandles:
    """Named handles of both arms in ``model`` (a ``"ur"`` rig's workplace)."""

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self.qpos: dict[str, NDArray[np.intp]] = {}
        self.dof: dict[str, NDArray[np.intp]] = {}
        self.ctrl: dict[str, NDArray[np.intp]] = {}
        for name, mount in (("gripper", GRIPPER_ARM), ("camera", CAMERA_ARM)):
            joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in mount.joints]
            acts = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, j) for j in mount.joints]
            if min(joints + acts) < 0:
                raise ConfigError("the model has no UR arms: build it with rig='ur'")
            self.qpos[name] = np.array([model.jnt_qposadr[j] for j in joints], dtype=np.intp)
            self.dof[name] = np.array([model.jnt_dofadr[j] for j in joints], dtype=np.intp)
            self.ctrl[name] = np.array(acts, dtype=np.intp)
        self.camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, ARM_CAMERA)
        shoulder = int(model.jnt_bodyid[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, CAMERA_ARM.joints[0])])
        self.camera_arm_geoms = [
            int(g) for g in range(model.ngeom) if _descends(model, int(model.geom_bodyid[g]), shoulder)
        ]
        """The geoms of the camera arm's moving links (the shoulder's body and all below it)."""

    def place(self, data: mujoco.MjData, gripper: ArrayLike | None = None, camera: ArrayLike | None = None) -> None:
        """Put the arms at ``gripper`` / ``camera`` joint angles at rest, servos holding them."""
        for name, q in (("gripper", gripper), ("camera", camera)):
            if q is not None:
                data.qpos[self.qpos[name]] = q
                data.qvel[self.dof[name]] = 0.0
                data.ctrl[self.ctrl[name]] = q
        mujoco.mj_forward(self.model, data)

    def command(self, data: mujoco.MjData, gripper: ArrayLike | None = None, camera: ArrayLike | None = None) -> None:
        """Set the servos' joint targets (the physics moves the arms there)."""
        for name, q in (("gripper", gripper), ("camera", camera)):
            if q is not None:
                data.ctrl[self.ctrl[name]] = q

    def q(self, data: mujoco.MjData, name: str) -> NDArray[np.float64]:
        """Joint angles (6,) of arm ``name`` (``"gripper"`` or ``"camera"``) now, rad."""
        return np.asarray(data.qpos[self.qpos[name]], dtype=np.float64).copy()

    def use_arm_camera(self, camera: mujoco.MjvCamera) -> None:
        """Render through the camera on the UR10e's flange."""
        camera.type = mujoco.mjtCamera.mjCAMERA_FIXED
        camera.fixedcamid = self.camera_id


def _descends(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    """Whether ``body`` is ``ancestor`` or lies below it in the kinematic tree."""
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return ancestor == 0
