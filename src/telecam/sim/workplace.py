"""The remote workplace: one task's simulation under alternating control (paper Sec. 3.3).

Only one of the camera and the gripper moves at a time. Gripper commands are velocities in
the *viewing frame* captured when the gripper hold began (:meth:`Workplace.begin_gripper_hold`,
implicit on the first :meth:`Workplace.move_gripper`); taking camera control ends the hold.
The camera always looks at the current target object (the red cube while picking, the place
target while placing) and stays inside the feasible region and its radius band; a request
outside is clamped. ``close_gripper`` (a pick attempt) and ``open_gripper`` while holding (the
release of a placement) are the *final actions*; each one finishes an attempt (see
:mod:`telecam.sim.attempt`). A pick whose fingers close on the cube is decided later, by the one
pick rule (:mod:`telecam.sim.grasp`): held off the table (a success), or dropped; the phase
``"lift"`` lies between. Times are simulated seconds since :meth:`Workplace.reset`.

The module is one concept that needs its length (about 400 lines): the one face of the
simulation that the station, the simulated study and the environment drive, each method a
short call into the parts that do the work (the commands, :mod:`~telecam.sim.commands`; the
attempts, :mod:`~telecam.sim.attempt`; the pick rule, :mod:`~telecam.sim.grasp`; the measures,
:mod:`~telecam.sim.measures`; the frames, :mod:`~telecam.sim.render`; the two arms, :mod:`telecam.sim.arms`).
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING, Any, Literal, cast

import mujoco
import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.data.record import ControlSequence, Gripper, Target
from telecam.data.state import ManipulationState
from telecam.errors import CommandError, ConfigError
from telecam.geometry.reach import ViewReach
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import Viewpoint
from telecam.sim import constants as C
from telecam.sim.attempt import AttemptRecorder, FinishedAttempt, GraspEvent, PickInHand, Source
from telecam.sim.commands import CameraCommand, GripperCommand, as_vector, check_dt
from telecam.sim.grasp import GraspWatch
from telecam.sim.measures import TrialResult, placement_iou
from telecam.sim.occlusion import target_geoms, visible_fraction
from telecam.sim.render import FrameRenderer
from telecam.sim.rig import Rig
from telecam.sim.scene import check_rig
from telecam.sim.tasks import TaskSpec, random_spec, task_spec
from telecam.sim.viewing import clamp_view, point_camera, view_axes

if TYPE_CHECKING:
    from telecam.sim.arms.rig import URRig

__all__ = ["Phase", "Workplace"]

log = logging.getLogger("telecam.sim")

Phase = Literal["pick", "lift", "place", "done"]
FloatArray = NDArray[np.float64]


class Workplace:
    """The simulated remote workplace of one task (one of :data:`telecam.sim.tasks.TASKS`).

    ``width`` x ``height``: the default (and largest) frame size of :meth:`render`, pixels.
    ``region``: the camera's feasible region. ``rig``: ``"floating"`` (the 4-DoF gripper and the
    ideal camera, the default) or ``"ur"`` (the paper's two arms through inverse kinematics, the
    operator's view from the camera on the UR10e's flange; :mod:`telecam.sim.arms`). Call
    :meth:`reset` before use (the constructor does one with the task's fixed initial state).
    """

    def __init__(
        self,
        task: str = "top-place",
        *,
        width: int = C.DEFAULT_WIDTH,
        height: int = C.DEFAULT_HEIGHT,
        region: FeasibleRegion = DEFAULT_REGION,
        rig: str = "floating",
    ) -> None:
        check_rig(rig)
        self.spec: TaskSpec = task_spec(task)
        self.task = task
        self.width, self.height = int(width), int(height)
        self.region = region
        self._mjv_camera = mujoco.MjvCamera()
        self._probe = mujoco.MjvCamera()  # a free camera for views the camera is not at (visible_from)
        self._unmeasured = False
        self._arms: URRig | None = None
        if rig == "floating":
            self.rig = Rig(self.spec, self.width, self.height)
        else:
            from telecam.sim.arms.rig import URRig  # mink is imported only for the arms

            self.rig = self._arms = URRig(self.spec, self.width, self.height, region.band_radii)
            self._arms.arms.use_arm_camera(self._mjv_camera)
        self._renderer: FrameRenderer | None = None
        self.attempts: list[FinishedAttempt] = []
        self.reset()

    # -- lifecycle ------------------------------------------------------------------------------
    def reset(
        self, seed: int | None = None, *, randomize: bool = False, view: Viewpoint | None = None
    ) -> ManipulationState:
        """Start a trial: the fixed initial state, or (``randomize``) cubes placed at random from
        ``seed`` (Study 2); the camera at ``view`` (clamped) or the task's initial view."""
        self.spec = random_spec(self.task, np.random.default_rng(seed)) if randomize else task_spec(self.task)
        self.seed = seed
        self.rig.lay_out(self.spec)
        self._phase: Phase = "pick"
        self._hold: FloatArray | None = None
        self._camera_steps = 0
        self._camera_source: Source = "manual"
        self._pick_success: bool | None = None
        self._in_hand: PickInHand | None = None
        self._events: list[GraspEvent] = []
        self._dropped = False
        self._iou: float | None = None
        self._end: float | None = None
        self._recorder = AttemptRecorder()
        self.attempts = []
        self._place_camera(view if view is not None else self.spec.view, None)
        return self.manipulation_state()

    def close(self) -> None:
        """Free the renderer and its GL context (rendering again makes a new one)."""
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __enter__(self) -> Workplace:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- state ------------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        """Simulated seconds since the reset."""
        return self.rig.time

    @property
    def phase(self) -> Phase:
        """``"pick"`` until the fingers close on the red cube, ``"lift"`` until the pick rule has
        decided it held (then ``"place"``; :mod:`telecam.sim.grasp`), ``"done"`` once the trial is over."""
        return self._phase

    @property
    def done(self) -> bool:
        return self._phase == "done"

    @property
    def camera_view(self) -> Viewpoint:
        """The camera's view about the point it looks at (inside the feasible region)."""
        return self._view

    @property
    def camera_position(self) -> FloatArray:
        """The camera's position in the world, shape ``(3,)``, metres."""
        return self._view.position(self._centre)

    @property
    def camera_frame(self) -> FloatArray:
        """The current viewing frame ``(3, 3)``, columns right, up, back (world)."""
        return view_axes(self._view)

    def target(self) -> Target:
        """The current target object: the red cube while picking, the place target once the fingers
        closed on it (lifting and placing; the red cube again in the pick task)."""
        area = None if self._targets_red() else self.rig.target_area()
        if area is None:
            pos, quat = self.rig.body_pose(self.rig.red)
            return Target(pos, quat, C.CUBE_SYMMETRY)
        return Target(area.centre, area.quaternion, C.CUBE_SYMMETRY)

    def _targets_red(self) -> bool:
        """Whether the current target is the red cube (picking, or a task with no place target)."""
        return self._phase == "pick" or self.rig.place_body is None

    def gripper(self) -> Gripper:
        """The gripper's TCP pose and finger opening now."""
        pos, quat = self.rig.gripper_pose()
        return Gripper(pos, quat, self.rig.opening())

    def manipulation_state(self) -> ManipulationState:
        """The state the viewpoint model is given (paper Sec. 3.2.1): current view, gripper pose and
        opening, the last ``HISTORY_SECONDS`` of gripper poses at ``HISTORY_RATE_HZ``, the target."""
        task: Literal["pick", "place"] = "pick" if self._phase == "pick" else "place"
        if self._phase == "done":
            task = self.spec.kind if self._pick_success else "pick"
        return ManipulationState(task, self.target(), self.gripper(), self.rig.history(), self.camera_position)

    @property
    def reach(self) -> ViewReach | None:
        """Which views the camera can take now beyond the region's bounds: the camera arm's reach
        (``rig="ur"``, :class:`telecam.sim.arms.reach.ArmReach`), ``None`` on the floating rig."""
        return self.rig.reach

    def finger_target(self) -> float:
        """The fingers' commanded gap, metres (0 closed, ``GRIPPER_STROKE`` open): what a real gripper is sent."""
        return self.rig.finger_target()

    def arm_joints(self) -> FloatArray:
        """The two arms' joint angles ``(12,)`` rad: the UR16e's six, then the UR10e's (``rig="ur"`` only)."""
        if self._arms is None:
            raise ConfigError("arm_joints: the floating rig has no arms; build the workplace with rig='ur'")
        data = self.rig.data
        return np.concatenate([self._arms.arms.q(data, "gripper"), self._arms.arms.q(data, "camera")])

    def iou(self) -> float:
        """IoU of the red cube's top face with the place target now (0 unless it rests at the target's level)."""
        area = self.rig.target_area()
        if area is None:
            raise ConfigError(f"task {self.task!r} has no place target to measure an IoU against")
        pos, quat = self.rig.body_pose(self.rig.red)
        return placement_iou(pos, quat, area.centre[:2], area.yaw, area.surface_z)

    @property
    def trial(self) -> TrialResult:
        """The trial's measures so far (final once :attr:`done`)."""
        end = self._end if self._end is not None else self.time
        if self.spec.kind == "pick":
            success = bool(self._pick_success)
        else:
            success = self._iou is not None and TrialResult.placed(self._iou)
        camera = self._camera_steps * C.TIMESTEP_S
        return TrialResult(self.task, self.done, success, self._pick_success, self._iou, end, camera, self._dropped)

    # -- camera -------------------------------------------------------------------------------------
    def request_view(self) -> ManipulationState:
        """The operator asks for a view: a new attempt segment starts from the state of now
        (the first camera motion after gripper motion makes this request implicitly)."""
        self.end_gripper_hold()
        state = self.manipulation_state()
        self._recorder.begin(state, self.time, self._camera_source)
        return state

    def set_camera(
        self, view: Viewpoint, *, look_at: ArrayLike | None = None, dt: float = 0.0, source: Source = "manual"
    ) -> Viewpoint:
        """Move the camera to ``view`` about ``look_at`` (default: the current target object),
        clamped into the feasible region, reached after ``dt`` seconds (0: at once; the gripper
        stands still meanwhile). Returns the view taken. Ends any gripper hold."""
        if not isinstance(view, Viewpoint):
            raise CommandError(f"camera view: expected a Viewpoint, got {type(view).__name__}")
        centre = None if look_at is None else as_vector(look_at, 3, "camera look_at")
        dt = 0.0 if dt == 0 else check_dt(dt, "camera dt")
        if source not in ("auto", "manual"):
            raise CommandError(f"camera source: unknown {source!r}; choose one of: auto, manual")
        self.end_gripper_hold()
        if not self._recorder.active and self._phase != "done":
            self.request_view()
        taken = self._place_camera(view, centre, at_once=dt == 0)
        if dt > 0:
            self._camera_steps += self._advance(dt)
        if self._phase != "done":
            self._recorder.add(self.time, self.camera_position, source)
        self._camera_source = source
        return taken

    def move_camera(self, command: CameraCommand, *, source: Source = "manual") -> Viewpoint:
        """Move the camera at the command's rates on the sphere (the manual trackpad)."""
        if not isinstance(command, CameraCommand):
            raise CommandError(f"camera command: expected a CameraCommand, got {type(command).__name__}")
        v = self._view
        dtheta, dphi, dr = command.rates * command.dt
        target = Viewpoint(float(np.clip(v.theta + dtheta, 0.0, np.pi)), v.phi + dphi, max(v.r + dr, 1e-3))
        return self.set_camera(target, look_at=self._centre if self._looks_away else None, dt=command.dt, source=source)

    def _place_camera(self, view: Viewpoint, centre: FloatArray | None, *, at_once: bool = True) -> Viewpoint:
        self._looks_away = centre is not None
        self._centre = self.target().position if centre is None else centre
        self._view = clamp_view(view, self.region)
        if self._arms is not None:
            self._arms.aim_camera(self._view, self._centre, at_once=at_once)
        else:
            point_camera(self._mjv_camera, self._view, self._centre)
        return self._view

    # -- gripper ---------------------------------------------------------------------------------------
    def begin_gripper_hold(self) -> FloatArray:
        """Press the gripper trigger: capture and return the viewing frame ``(3, 3)`` for commands."""
        self._hold = self.camera_frame
        self._recorder.close()
        return self._hold.copy()

    def end_gripper_hold(self) -> None:
        """Release the gripper trigger (camera control may follow)."""
        self._hold = None

    def move_gripper(
        self, command: GripperCommand | ArrayLike, yaw_rate: float = 0.0, dt: float = 0.1
    ) -> GripperCommand:
        """Move the gripper: a :class:`GripperCommand`, or its ``velocity`` (3,) m/s in the viewing
        frame with ``yaw_rate`` rad/s and ``dt`` s. The TCP stays in the workspace box. Returns the
        command as applied (speeds clamped)."""
        cmd = command if isinstance(command, GripperCommand) else GripperCommand(cast(Any, command), yaw_rate, dt)
        self._check_running("move the gripper")
        frame = self._hold if self._hold is not None else self.begin_gripper_hold()
        self._advance(cmd.dt, np.append(frame @ cmd.velocity, cmd.yaw_rate))
        return cmd

    def wait(self, dt: float) -> None:
        """Let ``dt`` seconds pass with nothing commanded."""
        self._advance(check_dt(dt))

    def _advance(self, dt: float, rate: FloatArray | None = None) -> int:
        """Advance the physics (see :meth:`Rig.advance`), then check a grasp in hand: the tick at
        which the pick rule decides (held, dropped) is the end of the command that shows it."""
        n = self.rig.advance(dt, rate)
        hand = self._in_hand
        if hand is None:
            return n
        event = hand.update(self.time, in_gripper=self.rig.pads_touch_red(), cube_z=self._red_z())
        if event is None:
            return n
        self._events.append(event)
        if event.attempt is not None:
            self._pick_success = event.attempt.success
            self.attempts.append(event.attempt)
        if event.kind == "dropped" or self.spec.kind == "pick":
            self._dropped = event.kind == "dropped"
            self._in_hand = None
            self._finish()
        else:
            self._phase = "place"
        return n

    def _red_z(self) -> float:
        return float(self.rig.body_pose(self.rig.red)[0][2])

    def take_events(self) -> list[GraspEvent]:
        """The pick rule's decisions since the last call (held, dropped), oldest first; each
        decided pick's attempt is also in :attr:`attempts`."""
        events, self._events = self._events, []
        return events

    def close_gripper(self) -> FinishedAttempt | None:
        """The pick attempt (final action): close the fingers. Closed on nothing (the pads do not
        both touch the red cube), the pick failed (``"missed"``): its attempt. Closed on the cube:
        ``None``; the pick rule decides it later (phase ``"lift"``, :meth:`take_events`)."""
        self._check_running("close the gripper")
        if self._phase != "pick":
            raise CommandError("close the gripper: it already holds the red cube; open_gripper() places it")
        self.end_gripper_hold()
        before, t0, visible = self.manipulation_state(), self.time, self._visible_at_action()
        self.rig.set_fingers(open_=False)
        self.rig.advance(C.GRIPPER_CLOSE_S)
        missed = not self.rig.pads_touch_red()
        attempt = self._recorder.finish(before, t0, self._camera_source, action="pick", success=False,
                                        sim_task=self.task, grasp="missed" if missed else None,
                                        decided_time=self.time if missed else None, visible=visible)  # fmt: skip
        if missed:
            self._pick_success = False
            self._finish()
            self.attempts.append(attempt)
            return attempt
        self._in_hand = PickInHand(attempt, GraspWatch(self.time, self._red_z()))
        self._phase = "lift"
        if self.spec.kind != "pick":
            self._place_camera(self._view, None)  # look at the place target from the same angles
        return None

    def open_gripper(self) -> FinishedAttempt | None:
        """Open the fingers. While holding the cube this is the placement (final action): the cube
        is released, settles, and its IoU decides success. While lifting it ends the pick as a
        failure (``"released"``, its attempt). While picking it does nothing (``None``)."""
        self._check_running("open the gripper")
        if self._phase == "pick":
            return None
        self.end_gripper_hold()
        hand, self._in_hand = self._in_hand, None
        if self._phase == "lift" and hand is not None:
            self.rig.set_fingers(open_=True)
            self.rig.advance(C.RELEASE_SETTLE_S)
            attempt = hand.release(self.time)
            self._pick_success = False
            self._finish()
            self.attempts.append(attempt)
            return attempt
        before, t0, visible = self.manipulation_state(), self.time, self._visible_at_action()
        self.rig.set_fingers(open_=True)
        self.rig.advance(C.RELEASE_SETTLE_S)
        self._iou = self.iou()
        attempt = self._recorder.finish(
            before,
            t0,
            self._camera_source,
            action="place",
            success=TrialResult.placed(self._iou),
            sim_task=self.task,
            iou=self._iou,
            visible=visible,
        )
        self._finish()
        self.attempts.append(attempt)
        return attempt

    def record_attempt(self, attempt: FinishedAttempt, id: str, meta: dict[str, Any] | None = None) -> ControlSequence:
        """A telecam-sequence v1 record of ``attempt`` (via :func:`telecam.data.state.record_attempt`);
        ``meta`` gains the sim task, the request time, the IoU and the reset seed."""
        extra: dict[str, Any] = {"seed": self.seed} if self.seed is not None else {}
        return attempt.to_record(id, {**extra, **(meta or {})})

    def _check_running(self, what: str) -> None:
        if self._phase == "done":
            raise CommandError(f"{what}: the trial is over; call reset()")

    def _finish(self) -> None:
        self._phase = "done"
        self._end = self.time

    def visible_fraction(self) -> float:
        """The share in ``[0, 1]`` of the current target's pixels that the camera sees now (the
        red cube while picking, the place target's cube or mark while placing, the carried cube left
        out), from segmentation frames of :data:`~telecam.sim.occlusion.OCCLUSION_SIZE` (at most the
        workplace's frame size; :func:`~telecam.sim.occlusion.visible_fraction`): how much the arms,
        the gripper and the other cubes hide. Logged with every attempt (``meta.visible``)."""
        target, hidden = self._occlusion_geoms()
        return visible_fraction(self._frames(), self.rig.data, self._mjv_camera, target, hidden=hidden)

    def visible_from(self, view: Viewpoint) -> float:
        """:meth:`visible_fraction` for a camera at ``view`` about the target, the arms and cubes where
        they are now and the camera's own arm left out (it moves with the camera): the camera modes'
        occlusion penalty (:attr:`telecam.camera.ModeConfig.occlusion_penalty`)."""
        point_camera(self._probe, view, self.target().position)
        target, hidden = self._occlusion_geoms()
        hidden += self.rig.camera_carrier_geoms
        return visible_fraction(self._frames(), self.rig.data, self._probe, target, hidden=hidden)

    def _occlusion_geoms(self) -> tuple[list[int], list[int]]:
        return target_geoms(self.rig.model, self.rig.red, None if self._targets_red() else self.rig.place_body)

    def _visible_at_action(self) -> float | None:
        """:meth:`visible_fraction` for the attempt of a final action; ``None`` (logged once) where
        this machine cannot render (``MUJOCO_GL`` off, no EGL): the attempt is kept without it."""
        try:
            return self.visible_fraction()
        except (ConfigError, mujoco.FatalError) as e:
            if not self._unmeasured:
                log.warning("attempts carry no meta.visible: cannot render here (%s)", e)
            self._unmeasured = True
            return None

    # -- video --------------------------------------------------------------------------------------------
    def render(self, width: int | None = None, height: int | None = None) -> NDArray[np.uint8]:
        """The operator's video frame ``(height, width, 3)`` uint8 (default the workplace's size,
        at most that)."""
        w = self.width if width is None else int(width)
        h = self.height if height is None else int(height)
        return self._frames().render(self.rig.data, self._mjv_camera, w, h)

    def _frames(self) -> FrameRenderer:
        """The renderer (its GL context made at the first frame)."""
        if self._renderer is None:
            self._renderer = FrameRenderer(self.rig.model)
        return self._renderer
