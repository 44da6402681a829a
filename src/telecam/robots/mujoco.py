"""The MuJoCo backend: a simulated pair of arms driven as the controller drives the real ones.

:class:`MujocoRobot` wraps the physics of a ``"ur"`` rig (:class:`telecam.sim.arms.rig.URRig`,
its scene, its joint servos and their gains) and drives it by servo commands only: each
:meth:`~MujocoRobot.servo` sets both arms' joint targets and runs the physics for one period;
the rig's own inverse kinematics is never asked. It answers like a robot: joint states on its
own clock, a stop that holds the arms where they are. :class:`SimVideo` is its
:class:`~telecam.robots.interface.VideoSource`: the camera on its UR10e's flange.
With it the bridge (:mod:`telecam.robots.bridge`) runs end to end with no hardware.
"""

from __future__ import annotations

import mujoco
import numpy as np
from numpy.typing import NDArray

from telecam.errors import RobotError
from telecam.robots.interface import ARMS, Frame, RobotState, ServoTargets
from telecam.robots.limits import UR_LIMITS
from telecam.sim import constants as C
from telecam.sim.arms.rig import URRig
from telecam.sim.render import FrameRenderer
from telecam.sim.tasks import task_spec

__all__ = ["MujocoRobot", "SimVideo"]


class MujocoRobot:
    """Both arms in a MuJoCo scene of ``task`` (see the module docstring); ``width`` x ``height``
    the largest frame its camera renders. One servo period is one physics step (500 Hz)."""

    name = "mujoco"
    rate_hz = 1.0 / C.TIMESTEP_S

    def __init__(self, task: str = "top-place", *, width: int = 320, height: int = 180) -> None:
        self.rig = URRig(task_spec(task), width, height)
        self.rig.lay_out(task_spec(task))
        self.limits = UR_LIMITS
        self._stopped: str | None = None

    def state(self) -> RobotState:
        d, arms = self.rig.data, self.rig.arms
        q = {a: arms.q(d, a) for a in ARMS}
        qd = {a: np.asarray(d.qvel[arms.dof[a]], dtype=np.float64).copy() for a in ARMS}
        return RobotState(float(d.time), q, qd)

    def servo(self, targets: ServoTargets) -> None:
        if self._stopped is not None:
            raise RobotError(f"robot: the arms were stopped ({self._stopped}); move them to a start posture first")
        self.rig.arms.command(self.rig.data, targets.gripper, targets.camera)
        mujoco.mj_step(self.rig.model, self.rig.data)

    def move_to(self, targets: ServoTargets) -> None:
        """A simulated arm is put there at once, at rest (after a stop, too)."""
        self.rig.arms.place(self.rig.data, targets.gripper, targets.camera)
        self._stopped = None

    def stop(self, reason: str) -> None:
        """The servos hold the joints where they are; servo commands are refused till :meth:`move_to`."""
        d = self.rig.data
        self.rig.arms.command(d, self.rig.arms.q(d, "gripper"), self.rig.arms.q(d, "camera"))
        self._stopped = reason

    def close(self) -> None:
        self.stop("closed")


class SimVideo:
    """Frames ``width`` x ``height`` from the camera on ``robot``'s UR10e flange, stamped with its clock."""

    def __init__(self, robot: MujocoRobot, width: int, height: int) -> None:
        self.robot = robot
        self.width, self.height = int(width), int(height)
        self._camera = mujoco.MjvCamera()
        robot.rig.arms.use_arm_camera(self._camera)
        self._renderer: FrameRenderer | None = None

    def read(self) -> Frame:
        if self._renderer is None:  # made in the thread that reads (a GL context is the thread's)
            self._renderer = FrameRenderer(self.robot.rig.model)
        data = self.robot.rig.data
        image: NDArray[np.uint8] = self._renderer.render(data, self._camera, self.width, self.height)
        return Frame(image, float(data.time))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
