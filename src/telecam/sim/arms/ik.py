"""Differential inverse kinematics of both arms at the control rate, with ``mink``.

Each tick (:data:`~telecam.sim.arms.layout.CONTROL_DT`) one quadratic program over the twelve
joints of both arms moves the gripper's TCP towards its commanded pose and the camera towards
its path's pose, within the joints' position limits and speed limits (the UR figures of
:mod:`telecam.sim.arms.ur`) and keeping every collision pair apart (``mink``'s collision
avoidance limit: the other arm, the table and the floor, the arm's own base and upper arm).
The result is the joint targets of the servos. Poses are ``(4, 4)`` world transforms, metres.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass

import mink
import numpy as np
import qpsolvers
from numpy.typing import ArrayLike, NDArray

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.sim.arms.layout import CONTROL_DT
from telecam.sim.arms.mjcf import CAMERA_SITE
from telecam.sim.arms.model import ArmsModel

log = logging.getLogger("telecam.sim.arms")

__all__ = ["COLLISION_PAIRS", "DualArmIK", "IKGains", "IKStep"]

FloatArray = NDArray[np.float64]


def _geoms(prefix: str, links: Sequence[str]) -> list[str]:
    return [f"{prefix}_{link}" for link in links]


_GRIPPER_MOVING = [
    *_geoms("ur16e", ("upper_arm", "elbow", "forearm", "wrist_1", "wrist_2", "wrist_3")),
    "gripper_block",
]
_CAMERA_MOVING = [*_geoms("ur10e", ("upper_arm", "elbow", "forearm", "wrist_1", "wrist_2", "wrist_3")), "camera_body"]
COLLISION_PAIRS: tuple[tuple[list[str], list[str]], ...] = (
    (_GRIPPER_MOVING, _CAMERA_MOVING),
    (_GRIPPER_MOVING, ["table", "floor", "ur10e_pedestal"]),
    (_CAMERA_MOVING, ["table", "floor", "ur16e_pedestal"]),
    (_GRIPPER_MOVING[3:], _geoms("ur16e", ("pedestal", "shoulder", "shoulder_joint", "upper_arm"))),
    (_CAMERA_MOVING[3:], _geoms("ur10e", ("pedestal", "shoulder", "shoulder_joint", "upper_arm"))),
)
"""Geom groups kept apart: the arms from each other; every moving link and the tools from the
table, the floor and the other pedestal; each arm's wrists and tool from its own pedestal, base and
upper arm."""


@dataclass(frozen=True)
class IKGains:
    """Weights of the tasks and settings of the limits (SI units)."""

    position_cost: float = 1.0
    """Weight of the tools' position error, 1/m."""
    orientation_cost: float = 0.3
    """Weight of the tools' orientation error, 1/rad."""
    gripper_priority: float = 10.0
    """Factor on the gripper's costs over the camera's: where both cannot be met (the camera's path
    runs into the gripper arm), the camera gives way."""
    posture_cost: float = 1e-3
    """Weight pulling the joints towards the home posture, 1/rad (resolves singularities)."""
    damping: float = 1e-4
    """Levenberg-Marquardt damping of the program."""
    min_distance: float = 0.01
    """Clearance kept between every collision pair, metres."""
    detection_distance: float = 0.08
    """Distance at which a collision pair's constraint becomes active, metres."""
    collision_gain: float = 0.5
    """Share of the distance left above ``min_distance`` that a pair may close in one tick."""

    def __post_init__(self) -> None:
        values = (self.position_cost, self.orientation_cost, self.gripper_priority, self.posture_cost, self.damping)
        if not all(np.isfinite(v) and v >= 0 for v in values):
            raise ConfigError(f"IK costs and damping must be finite and >= 0, got {values}")
        if not 0 < self.collision_gain <= 1:
            raise ConfigError(f"IK: collision_gain must be in (0, 1], got {self.collision_gain}")
        if not 0 <= self.min_distance < self.detection_distance:
            raise ConfigError("IK: need 0 <= min_distance < detection_distance")


@dataclass(frozen=True, eq=False)
class IKStep:
    """One tick's answer: joint targets ``gripper`` and ``camera`` (6,) rad, and the tools' remaining
    position errors, metres, after the step (``nan`` where no target was given)."""

    gripper: FloatArray
    camera: FloatArray
    gripper_error: float
    camera_error: float


class DualArmIK:
    """The two arms' differential IK (see the module docstring); ``dt`` seconds per tick."""

    def __init__(
        self,
        model: ArmsModel | None = None,
        *,
        dt: float = CONTROL_DT,
        gains: IKGains | None = None,
        solver: str = "daqp",
    ) -> None:
        if not dt > 0:
            raise ConfigError(f"IK tick must be > 0 s, got {dt}")
        if solver not in qpsolvers.available_solvers:
            raise UnknownChoiceError("QP solver", solver, qpsolvers.available_solvers)
        self.arms = model if model is not None else ArmsModel()
        self.dt = float(dt)
        self.gains = gains if gains is not None else IKGains()
        self.solver = solver
        m = self.arms.model
        g = self.gains
        self.configuration = mink.Configuration(m)
        p = g.gripper_priority
        self.gripper_task = mink.FrameTask(
            "tcp", "site", position_cost=p * g.position_cost, orientation_cost=p * g.orientation_cost
        )
        self.camera_task = mink.FrameTask(
            CAMERA_SITE, "site", position_cost=g.position_cost, orientation_cost=g.orientation_cost
        )
        self.posture_task = mink.PostureTask(m, cost=g.posture_cost)
        speeds = {}
        for name in ("gripper", "camera"):
            arm, mount = self.arms.arm(name)
            speeds.update({j: arm.max_speed[i] for i, j in enumerate(mount.joints)})
        self.limits = [
            mink.ConfigurationLimit(m),
            mink.VelocityLimit(m, speeds),
            mink.CollisionAvoidanceLimit(
                m,
                [(list(a), list(b)) for a, b in COLLISION_PAIRS],
                # mink 1.3 bounds the step dq by gain * (d - d_min) / dt, a speed where the other limits
                # bound a displacement; gain * dt makes it the displacement bound gain * (d - d_min)
                gain=g.collision_gain * self.dt,
                minimum_distance_from_collisions=g.min_distance,
                collision_detection_distance=g.detection_distance,
            ),
        ]
        self._gripper_on = self._camera_on = False
        self.relaxed = 0
        """Ticks whose program had no solution with every limit (:meth:`_relaxed`)."""

    def reset(self, gripper: ArrayLike, camera: ArrayLike) -> None:
        """Start from joint angles ``gripper`` and ``camera`` (6,) rad; they become the home posture
        and both tools' targets hold where they are."""
        self.arms.set(gripper=gripper, camera=camera)
        self.configuration.update(self.arms.data.qpos.copy())
        self.posture_task.set_target(self.configuration.q.copy())
        self.gripper_task.set_target_from_configuration(self.configuration)
        self.camera_task.set_target_from_configuration(self.configuration)

    def set_targets(self, tcp: ArrayLike | None = None, camera: ArrayLike | None = None) -> None:
        """Command the TCP's pose and/or the camera's pose ``(4, 4)`` (``None``: keep the last)."""
        for pose, task in ((tcp, self.gripper_task), (camera, self.camera_task)):
            if pose is not None:
                t = np.asarray(pose, dtype=np.float64)
                if t.shape != (4, 4) or not np.all(np.isfinite(t)):
                    raise ConfigError(f"an IK target must be a finite (4, 4) pose, got shape {t.shape}")
                task.set_target(mink.SE3.from_matrix(t))

    def step(self) -> IKStep:
        """One tick: solve, integrate ``dt``, return the joint targets. A program with no solution
        (the limits contradict each other) is solved again with less (:meth:`_relaxed`)."""
        c = self.configuration
        tasks = [self.gripper_task, self.camera_task, self.posture_task]
        try:
            v = mink.solve_ik(c, tasks, self.dt, self.solver, damping=self.gains.damping, limits=self.limits)
        except mink.NoSolutionFound:
            v = self._relaxed(tasks)
        c.integrate_inplace(v, self.dt)
        q = c.q
        ig, ic = self.arms.qpos_index["gripper"], self.arms.qpos_index["camera"]
        return IKStep(
            q[ig].copy(),
            q[ic].copy(),
            self._error(self.gripper_task, "tcp"),
            self._error(self.camera_task, CAMERA_SITE),
        )

    def _relaxed(self, tasks: list[mink.Task]) -> FloatArray:
        """The step when the full program has none: with the joints put back into their ranges (a
        joint just outside one asks for a return faster than its speed limit allows), then without
        the collision limit (the physics' contacts still keep the arms apart), else no motion.
        Each use is counted in :attr:`relaxed` and logged."""
        c, m = self.configuration, self.arms.model
        self.relaxed += 1
        if self.relaxed == 1 or self.relaxed % 1000 == 0:
            log.warning("IK: no solution with every limit; relaxed (%d ticks so far)", self.relaxed)
        lo, hi = m.jnt_range[:, 0], m.jnt_range[:, 1]
        q = c.q.copy()
        inside = np.clip(q, lo, hi)
        if not np.array_equal(inside, q):
            c.update(inside)
        for limits in (self.limits, self.limits[:2]):
            try:
                return np.asarray(mink.solve_ik(c, tasks, self.dt, self.solver, damping=self.gains.damping,
                                                limits=limits))  # fmt: skip
            except mink.NoSolutionFound:
                continue
        return np.zeros(m.nv)

    def _error(self, task: mink.FrameTask, site: str) -> float:
        target = task.transform_target_to_world
        if target is None:
            return float("nan")
        now = self.configuration.get_transform_frame_to_world(site, "site").translation()
        return float(np.linalg.norm(now - target.translation()))
