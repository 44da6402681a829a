"""The physics of the two-arm workplace: :class:`telecam.sim.rig.Rig` with the UR arms.

The gripper's target ``(x, y, z, yaw)`` moves exactly as on the floating rig (commanded rates,
the workspace box, the 2 cm leash to the TCP); every control tick (:data:`CONTROL_DT`) the
inverse kinematics (:class:`telecam.sim.arms.ik.DualArmIK`) turns it, and the camera's target
pose, into joint targets for both arms' servos (with a velocity feed-forward that cancels the
servos' lag). A camera placed *at once* (no duration) jumps there: the closed-form solution
nearest to the camera arm's joints, if one is free of collisions (else the arm flies there
under the IK). Units: metres, seconds, radians; poses ``(4, 4)`` in the world.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.geometry.spherical import Viewpoint
from telecam.sim import constants as C
from telecam.sim.arms.handles import ArmHandles
from telecam.sim.arms.ik import DualArmIK
from telecam.sim.arms.layout import CONTROL_DT, JOINT_KP, JOINT_KV
from telecam.sim.arms.model import ArmsModel, camera_pose, tcp_pose
from telecam.sim.arms.reach import DEFAULT_RADII, ArmReach, feasible_solutions, start_postures, wrap_near
from telecam.sim.rig import Rig
from telecam.sim.tasks import TaskSpec

__all__ = ["URRig"]

FloatArray = NDArray[np.float64]
_LEAD = np.array(JOINT_KV) / np.array(JOINT_KP)
"""Feed-forward lead (s) that cancels the joint servos' tracking lag at constant speed."""


class URRig(Rig):
    """The two-arm workplace's physics for ``spec`` (see the module docstring); its camera's reach is
    tested at ``radii`` (metres: the feasible region's band)."""

    rig = "ur"

    def __init__(
        self,
        spec: TaskSpec,
        width: int = C.DEFAULT_WIDTH,
        height: int = C.DEFAULT_HEIGHT,
        radii: tuple[float, ...] = DEFAULT_RADII,
    ) -> None:
        super().__init__(spec, width, height)  # compiles the "ur" scene; lays nothing out yet
        self.arms = ArmHandles(self.model)
        self.solver = ArmsModel()
        self.ik = DualArmIK(self.solver)
        self._period = max(1, round(CONTROL_DT / C.TIMESTEP_S))
        self._camera_target: FloatArray | None = None
        self._last_tick = -1
        self._targets = {"gripper": np.zeros(6), "camera": np.zeros(6)}
        self._speeds = {"gripper": np.zeros(6), "camera": np.zeros(6)}
        self._reach = ArmReach(lambda: self.arms.q(self.data, "gripper"), radii)

    @property
    def camera_carrier_geoms(self) -> list[int]:
        """The geoms of the camera arm's moving links (from its shoulder on), which move with the camera."""
        return self.arms.camera_arm_geoms

    @property
    def reach(self) -> ArmReach:
        """The camera arm's reach, against the gripper arm where it is now (:class:`ArmReach`)."""
        return self._reach

    # -- hooks of Rig -------------------------------------------------------------------------------
    def _place_arm(self, spec: TaskSpec) -> None:
        self._set_both(*start_postures(self.solver, spec.gripper, spec.view, spec.red.centre))
        self._camera_target = None
        self._last_tick = -1

    def _tcp_now(self) -> FloatArray:
        return np.asarray(self.data.site_xpos[self._tcp], dtype=np.float64)

    def _drive(self, rate: FloatArray | None = None) -> None:
        """Every control tick: the IK turns the TCP's and the camera's targets into joint targets."""
        if self.steps % self._period != 0 or self.steps == self._last_tick:
            return
        self._last_tick = self.steps
        x, y, z, yaw = self._arm
        self.ik.set_targets(tcp_pose((x, y, z), yaw), self._camera_target)
        step = self.ik.step()
        for name, q in (("gripper", step.gripper), ("camera", step.camera)):
            self._speeds[name] = (q - self._targets[name]) / CONTROL_DT
            self._targets[name] = q
        self.arms.command(
            self.data,
            self._targets["gripper"] + _LEAD * self._speeds["gripper"],
            self._targets["camera"] + _LEAD * self._speeds["camera"],
        )

    # -- the camera ---------------------------------------------------------------------------------
    def aim_camera(self, view: Viewpoint, centre: ArrayLike, *, at_once: bool) -> bool:
        """Send the camera to ``view`` about ``centre`` (3,); ``at_once``: jump there. Returns whether
        the camera arm has a collision-free solution for that pose."""
        pose = camera_pose(view, centre)
        self._camera_target = pose
        self.solver.set(gripper=self.arms.q(self.data, "gripper"), camera=self.arms.q(self.data, "camera"))
        sols = feasible_solutions(self.solver, "camera", pose)
        if len(sols) == 0:
            return False
        if at_once:
            now = self.arms.q(self.data, "camera")
            best = sols[int(np.argmin(np.abs(np.angle(np.exp(1j * (sols - now)))).sum(axis=1)))]
            arm, _ = self.solver.arm("camera")
            near = wrap_near(best, arm.lower, arm.upper, near=now)  # the same posture, no whole turns, in range
            self._set_both(self.arms.q(self.data, "gripper"), best if near is None else near, keep_gripper=True)
        return True

    def camera_position(self) -> FloatArray:
        """Where the camera on the flange is now, ``(3,)``."""
        return np.asarray(self.data.cam_xpos[self.arms.camera_id], dtype=np.float64).copy()

    def _set_both(self, qg: ArrayLike, qc: ArrayLike, *, keep_gripper: bool = False) -> None:
        qg, qc = np.asarray(qg, dtype=np.float64), np.asarray(qc, dtype=np.float64)
        if keep_gripper:
            self.arms.place(self.data, camera=qc)
        else:
            self.arms.place(self.data, qg, qc)
        self._targets = {"gripper": qg.copy(), "camera": qc.copy()}
        self._speeds = {"gripper": np.zeros(6), "camera": np.zeros(6)}
        self.ik.reset(self._targets["gripper"], qc)
