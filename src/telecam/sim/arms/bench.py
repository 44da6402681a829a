"""The two-arm rig's figures (``telecam arms-bench``): the IK's cost per control tick and the share
of the paper's feasible region the camera arm reaches, per task.

- *IK per tick*: wall-clock milliseconds of one :meth:`DualArmIK.step` (both arms, one program,
  all limits on) while the TCP circles over the table turning about z and the camera sweeps the
  feasible region about the task's red cube; the median and the 90th percentile of ``ticks``
  ticks, best of ``repeats`` windows (``time.perf_counter``).
- *Pick-and-place*: the scripted operator (:func:`telecam.sim.scripted.pick_and_place`) in each
  task's fixed state on both rigs: success, IoU, simulated seconds and the real-time factor
  (simulated over wall-clock seconds, frames not rendered).
- *Occlusion*: the visible fraction of the red cube (:func:`telecam.sim.occlusion.visible_fraction`,
  320 x 180) from :data:`OCCLUSION_VIEWS` on both rigs, at the start and with the TCP at the grasp
  (the moment before the fingers close).
- *Reach*: for each task's fixed initial state (Study 1) and each of its targets (the red cube;
  the place target), the share of a 5-degree grid of the feasible region (``theta`` 30..80,
  ``phi`` -50..90 deg) that the camera arm reaches at ``r = 0.5, 0.6, 0.7`` m, the gripper arm at
  its home above the table.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from telecam.errors import ConfigError
from telecam.geometry.region import DEFAULT_REGION
from telecam.geometry.rotations import quat_to_yaw
from telecam.geometry.spherical import Viewpoint
from telecam.sim.arms.ik import DualArmIK
from telecam.sim.arms.model import ArmsModel, camera_pose, tcp_pose
from telecam.sim.arms.reach import DEFAULT_RADII, ReachableViews, region_grid, start_postures
from telecam.sim.occlusion import OCCLUSION_SIZE, body_geoms, visible_fraction
from telecam.sim.render import FrameRenderer
from telecam.sim.scene import RIGS
from telecam.sim.scripted import APPROACH, go_to, pick_and_place
from telecam.sim.tasks import GRIPPER_START, TASKS, task_spec
from telecam.sim.workplace import Workplace

__all__ = [
    "OCCLUSION_VIEWS",
    "ArmsBenchResult",
    "OcclusionFigure",
    "ReachFigure",
    "TrialFigure",
    "occlusion_figures",
    "reach_figures",
    "run_arms_bench",
    "time_ik",
    "trial_figures",
]


@dataclass(frozen=True)
class ReachFigure:
    """The reached share of the region about one target: ``by_radius`` (one per radius of
    ``radii``), ``any_radius`` (directions reached at some radius), ``seconds`` to compute it."""

    task: str
    target: str
    position: tuple[float, float, float]
    radii: tuple[float, ...]
    by_radius: tuple[float, ...]
    any_radius: float
    seconds: float


@dataclass(frozen=True)
class TrialFigure:
    """One scripted trial: ``rig``, ``task``, ``success``, ``iou`` (``None`` for the pick task),
    simulated ``seconds`` and the ``realtime_factor``."""

    rig: str
    task: str
    success: bool
    iou: float | None
    seconds: float
    realtime_factor: float


@dataclass(frozen=True)
class OcclusionFigure:
    """The red cube's visible fraction from each of ``views`` ((theta, phi) deg, r = 0.6 m)."""

    rig: str
    task: str
    views: tuple[tuple[float, float], ...]
    at_start: tuple[float, ...]
    at_grasp: tuple[float, ...]


OCCLUSION_VIEWS = ((55.0, 20.0), (30.0, 20.0), (80.0, 20.0), (55.0, -50.0), (55.0, 90.0))
"""Views ``(theta, phi)`` deg of the occlusion figure: the start view, the region's top, bottom and sides."""


@dataclass(frozen=True)
class ArmsBenchResult:
    ticks: int
    repeats: int
    ik_ms_median: float
    ik_ms_p90: float
    trials: tuple[TrialFigure, ...] = field(default_factory=tuple)
    occlusion: tuple[OcclusionFigure, ...] = field(default_factory=tuple)
    reach: tuple[ReachFigure, ...] = field(default_factory=tuple)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _homes(model: ArmsModel, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return start_postures(model, GRIPPER_START, Viewpoint.from_degrees(55.0, 20.0), centre)


def time_ik(ticks: int = 1000, repeats: int = 3, task: str = "top-place") -> tuple[float, float]:
    """Median and 90th percentile of the IK's milliseconds per tick (see the module docstring)."""
    if ticks < 1 or repeats < 1:
        raise ConfigError(f"IK benchmark: need ticks >= 1 and repeats >= 1, got {ticks}, {repeats}")
    model = ArmsModel()
    centre = task_spec(task).red.centre
    ik = DualArmIK(model)
    windows = []
    for _ in range(repeats):
        ik.reset(*_homes(model, centre))
        times = np.empty(ticks)
        for k in range(ticks):
            t = k * ik.dt
            x, y, z, _ = GRIPPER_START
            tcp = tcp_pose((x + 0.1 * np.sin(t), y + 0.1 * np.cos(t) - 0.1, z - 0.1), 0.4 * np.sin(t))
            view = Viewpoint.from_degrees(55.0 + 20.0 * np.sin(0.7 * t), 20.0 + 60.0 * np.sin(0.5 * t))
            ik.set_targets(tcp, camera_pose(view, centre))
            start = time.perf_counter()
            ik.step()
            times[k] = time.perf_counter() - start
        windows.append((float(np.median(times)) * 1e3, float(np.percentile(times, 90)) * 1e3))
    return min(windows)


def reach_figures(step_deg: float = 5.0, radii: tuple[float, ...] = DEFAULT_RADII) -> tuple[ReachFigure, ...]:
    """The reached share of the region about every task's targets (see the module docstring)."""
    views = ReachableViews(region_grid(DEFAULT_REGION, step_deg), radii)
    out = []
    for name in TASKS:
        spec = task_spec(name)
        targets = [("red cube", spec.red.centre)]
        if spec.target is not None:
            targets.append(("place target", spec.target.centre))
        for label, centre in targets:
            start = time.perf_counter()
            table = views.table(centre)
            seconds = time.perf_counter() - start
            out.append(
                ReachFigure(
                    name,
                    label,
                    (float(centre[0]), float(centre[1]), float(centre[2])),
                    views.radii,
                    tuple(float(v) for v in table.mean(axis=0)),
                    float(table.any(axis=1).mean()),
                    seconds,
                )
            )
    return tuple(out)


def trial_figures(rigs: tuple[str, ...] = RIGS) -> tuple[TrialFigure, ...]:
    """The scripted pick-and-place in every task on every rig (see the module docstring)."""
    out = []
    for rig in rigs:
        for name in TASKS:
            with Workplace(name, width=160, height=90, rig=rig) as wp:
                start = time.perf_counter()
                result = pick_and_place(wp)
                wall = time.perf_counter() - start
            out.append(TrialFigure(rig, name, result.success, result.iou, result.task_time, result.task_time / wall))
    return tuple(out)


def _visible_from_views(wp: Workplace, renderer: FrameRenderer, geoms: list[int]) -> tuple[float, ...]:
    out = []
    for theta, phi in OCCLUSION_VIEWS:
        wp.set_camera(Viewpoint.from_degrees(theta, phi))
        out.append(visible_fraction(renderer, wp.rig.data, wp._mjv_camera, geoms))
    return tuple(out)


def occlusion_figures(rigs: tuple[str, ...] = RIGS) -> tuple[OcclusionFigure, ...]:
    """The red cube's visible fraction at the start and at the grasp (see the module docstring)."""
    out = []
    for rig in rigs:
        for name in TASKS:
            with Workplace(name, width=OCCLUSION_SIZE[0], height=OCCLUSION_SIZE[1], rig=rig) as wp:
                renderer = FrameRenderer(wp.rig.model)
                try:
                    geoms = body_geoms(wp.rig.model, wp.rig.red)
                    start = _visible_from_views(wp, renderer, geoms)
                    red = wp.target()
                    yaw = float(quat_to_yaw(red.quaternion)) + np.pi / 2
                    go_to(wp, red.position + np.array([0.0, 0.0, APPROACH]), yaw)
                    go_to(wp, red.position, yaw)
                    grasp = _visible_from_views(wp, renderer, geoms)
                finally:
                    renderer.close()
            out.append(OcclusionFigure(rig, name, OCCLUSION_VIEWS, start, grasp))
    return tuple(out)


def run_arms_bench(
    ticks: int = 1000, repeats: int = 3, *, trials: bool = True, occlusion: bool = True, reach: bool = True
) -> ArmsBenchResult:
    """The IK's cost per tick and (each unless switched off) the trial, occlusion and reach figures."""
    median, p90 = time_ik(ticks, repeats)
    return ArmsBenchResult(
        ticks,
        repeats,
        median,
        p90,
        trial_figures() if trials else (),
        occlusion_figures() if occlusion else (),
        reach_figures() if reach else (),
    )
