"""``telecam/PickPlace-v0``: the workplace as a Gymnasium environment.

**Action** ``Box(-1, 1, (5,), float32)`` ``[mode, a1, a2, a3, a4]``; the mode makes the control
alternate (paper Sec. 3.3), one of:

- ``mode < -1/3``, *gripper*: ``(a1, a2, a3) * MAX_GRIPPER_SPEED`` m/s in the viewing frame
  (x right, y up, z out of the screen; the norm is limited to the maximum speed) and
  ``a4 * MAX_YAW_RATE`` rad/s about gravity, for ``control_dt`` seconds;
- ``-1/3 <= mode <= 1/3``, *camera*: ``(a1, a2) * MAX_CAMERA_RATE`` rad/s on theta and phi,
  ``a3 * MAX_RADIAL_RATE`` m/s on the radius (``a4`` unused), clamped into the feasible region;
- ``mode > 1/3``, *final action*: close the gripper (pick) while picking, open it (place) while
  holding the red cube (while lifting it, opening ends the pick as a failure).

Actions outside ``[-1, 1]`` are clipped; a NaN, an infinity or a wrong shape raises
:class:`~telecam.errors.CommandError` before anything moves.

**Observation** (a ``Dict``, world frame, metres, radians, float32): ``target`` ``(7,)`` position
and quaternion of the current target object; ``gripper`` ``(8,)`` TCP position, quaternion and
finger opening; ``camera`` ``(3,)`` position; ``view`` ``(3,)`` ``(theta, phi, r)`` about the
target; ``history`` ``(HISTORY_LEN, 8)`` rows ``[t, x, y, z, qw, qx, qy, qz]`` of the last 2 s;
``phase`` ``Discrete(4)``: 0 pick, 1 lift (the fingers closed on the cube, the pick not yet
decided), 2 place, 3 done. With ``rig="ur"`` (the paper's two arms) also
``joints`` ``(12,)``: the UR16e's six joint angles, then the UR10e's, rad.

**Reward** in ``[0, 1]``, given at the step that ends the trial: the placement's IoU (place tasks;
0 after a failed pick or a drop) or 1 for a successful pick (``pick``: the cube held off the table,
the one pick rule of :mod:`telecam.sim.grasp`, so the agent must lift it); 0 on every other step.
The episode *terminates* when the trial ends and is *truncated* after ``max_steps`` steps.
``info`` holds plain data: ``phase``, ``time`` (simulated s), ``trial`` (the fields of
:class:`~telecam.sim.measures.TrialResult` and ``manipulation_time``), ``clamped`` after a
gripper step, ``action`` and ``action_success`` after a final action or the step in which the
pick rule decided a pick, ``grasp`` (``"held"``, ``"missed"``, ``"dropped"`` or ``"released"``)
with them for a pick and ``dropped`` for a drop after the hold. The objects behind them
are on ``env.unwrapped.workplace``: ``manipulation_state()``, ``attempts``, ``record_attempt()``.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from telecam.errors import CommandError, ConfigError
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import Viewpoint
from telecam.sim import constants as C
from telecam.sim.commands import CameraCommand, GripperCommand, as_vector
from telecam.sim.workplace import Workplace

__all__ = ["PHASES", "PickPlaceEnv"]

PHASES = ("pick", "lift", "place", "done")
_LOW_XYZ = np.array([-2.0, -2.0, -0.5])
_HIGH_XYZ = np.array([2.0, 2.0, 2.5])


def _box(low: NDArray[np.float64], high: NDArray[np.float64]) -> spaces.Box:
    return spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)


class PickPlaceEnv(gym.Env[dict[str, Any], NDArray[np.float32]]):
    """The simulated pick-and-place tasks under alternating control; see the module docstring."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 30}  # noqa: RUF012 (gymnasium API)

    def __init__(
        self,
        task: str = "top-place",
        render_mode: str | None = None,
        *,
        render_width: int = C.DEFAULT_WIDTH,
        render_height: int = C.DEFAULT_HEIGHT,
        control_dt: float = 0.1,
        randomize: bool = False,
        random_view: bool = False,
        max_steps: int = 1200,
        region: FeasibleRegion = DEFAULT_REGION,
        rig: str = "floating",
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode: unknown {render_mode!r}; choose one of: rgb_array")
        if not 0.0 < control_dt <= C.MAX_COMMAND_DT:
            raise ConfigError(f"control_dt must be in (0, {C.MAX_COMMAND_DT}] s, got {control_dt}")
        if max_steps < 1:
            raise ConfigError(f"max_steps must be >= 1, got {max_steps}")
        self.render_mode = render_mode
        self.control_dt = float(control_dt)
        self.randomize = randomize
        self.random_view = random_view
        self.max_steps = int(max_steps)
        self.workplace = Workplace(task, width=render_width, height=render_height, region=region, rig=rig)
        quat = (np.full(4, -1.0), np.full(4, 1.0))
        h = C.HISTORY_LEN
        hist_low = np.tile(np.concatenate([[-C.HISTORY_SECONDS - 1.0], _LOW_XYZ, quat[0]]), (h, 1))
        hist_high = np.tile(np.concatenate([[0.0], _HIGH_XYZ, quat[1]]), (h, 1))
        self._boxes = {
            "target": _box(np.concatenate([_LOW_XYZ, quat[0]]), np.concatenate([_HIGH_XYZ, quat[1]])),
            "gripper": _box(np.concatenate([_LOW_XYZ, quat[0], [0.0]]), np.concatenate([_HIGH_XYZ, quat[1], [0.1]])),
            "camera": _box(_LOW_XYZ, _HIGH_XYZ),
            "view": _box(np.array([0.0, -np.pi, 0.0]), np.array([np.pi, np.pi, 1.0])),
            "history": _box(hist_low, hist_high),
        }
        if rig == "ur":
            self._boxes["joints"] = _box(np.full(12, -2 * np.pi), np.full(12, 2 * np.pi))
        self.observation_space = spaces.Dict({**self._boxes, "phase": spaces.Discrete(len(PHASES))})
        self.action_space = spaces.Box(-1.0, 1.0, shape=(5,), dtype=np.float32)
        self._steps = 0

    def _observation(self) -> dict[str, Any]:
        wp = self.workplace
        s = wp.manipulation_state()
        v = wp.camera_view
        obs = {
            "target": np.concatenate([s.target.position, s.target.quaternion]),
            "gripper": np.concatenate([s.gripper.position, s.gripper.quaternion, [s.gripper.opening]]),
            "camera": s.camera,
            "view": np.array([v.theta, v.phi, v.r]),
            "history": s.history,
        }
        if "joints" in self._boxes:
            obs["joints"] = wp.arm_joints()
        out: dict[str, Any] = {
            key: np.clip(value, self._boxes[key].low, self._boxes[key].high).astype(np.float32)
            for key, value in obs.items()
        }
        out["phase"] = PHASES.index(wp.phase)
        return out

    def _info(self, **extra: Any) -> dict[str, Any]:
        wp = self.workplace
        trial = {**dataclasses.asdict(wp.trial), "manipulation_time": wp.trial.manipulation_time}
        return {"phase": wp.phase, "time": wp.time, "trial": trial, **extra}

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Start a trial. ``options``: ``randomize`` (bool, Study 2 layout), ``view``
        (``(theta_deg, phi_deg[, r])``, else the task's view or, with ``random_view``, a random one)."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"randomize", "view"}
        if unknown:
            raise ConfigError(f"reset options: unknown {sorted(unknown)}; valid: randomize, view")
        randomize = bool(options.get("randomize", self.randomize))
        view = None
        if options.get("view") is not None:
            view = Viewpoint.from_degrees(*(float(x) for x in options["view"]))
        elif self.random_view:
            theta, phi = self.workplace.region.sample(self.np_random)
            view = Viewpoint(float(theta), float(phi))
        layout_seed = int(self.np_random.integers(2**31 - 1)) if randomize else None
        self.workplace.reset(layout_seed, randomize=randomize, view=view)
        self._steps = 0
        return self._observation(), self._info()

    def step(self, action: Any) -> tuple[dict[str, Any], float, bool, bool, dict[str, Any]]:
        a = np.clip(as_vector(action, 5, "action"), -1.0, 1.0)
        wp = self.workplace
        if wp.done:
            raise CommandError("step: the episode has terminated; call reset()")
        extra: dict[str, Any] = {}
        mode = float(a[0])
        if mode < -1.0 / 3.0:
            extra["clamped"] = wp.move_gripper(GripperCommand.from_normalized(a[1:], self.control_dt)).clamped
        elif mode <= 1.0 / 3.0:
            wp.move_camera(CameraCommand.from_normalized(a[1:4], self.control_dt))
        else:
            attempt = wp.close_gripper() if wp.phase == "pick" else wp.open_gripper()
            if attempt is not None:
                extra.update(action=attempt.action, action_success=attempt.success)
                if attempt.grasp is not None:
                    extra["grasp"] = attempt.grasp
        for event in wp.take_events():
            if event.attempt is None:
                extra["dropped"] = True
            else:
                extra.update(action="pick", action_success=event.attempt.success, grasp=event.attempt.grasp)
        self._steps += 1
        terminated = wp.done
        reward = 0.0
        if terminated:
            trial = wp.trial
            reward = float(trial.success) if wp.spec.kind == "pick" else float(trial.iou or 0.0)
        truncated = not terminated and self._steps >= self.max_steps
        return self._observation(), reward, terminated, truncated, self._info(**extra)

    def render(self) -> NDArray[np.uint8] | None:
        """The operator's frame ``(render_height, render_width, 3)`` uint8 in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array":
            return None
        return self.workplace.render()

    def close(self) -> None:
        self.workplace.close()
