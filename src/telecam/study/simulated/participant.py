"""The simulated participant: it sees the workplace through the camera and acts, 10 times a second.

Each decision (``step``) takes a :class:`~telecam.study.simulated.scene.Scene` (what is on the screen, as
geometry) and returns an :class:`~telecam.study.simulated.scene.Action` for the next ``DECISION_DT``
seconds, the same choices a person has in the station:

1. it looks (:class:`~telecam.study.simulated.perception.Eye`), unless the frame is masked, and fuses
   the look into its belief of the error;
2. while an automatic flight is under way it waits; in ``assist``, one reaction time into the
   flight, it keeps it if it heads near a view it would choose (:func:`accept_angle` of its
   trust), else it takes over with the trackpad;
3. when it is not sure enough of the error along a direction the current view cannot show,
   it changes the view as the mode allows (``manual``: flies to its own preferred view;
   ``random``/``auto``/``assist``: asks for a view; ``dynamic``: cannot), within its patience;
4. otherwise it moves the gripper (commands in the viewing frame) through three stages:
   ``approach`` (above the goal, turning the gripper), ``descend``, ``align``; and when it
   believes the alignment is within its tolerances, sure enough or out of patience, it takes
   the final action (close to pick, open to place). The physics decides what happens.

The module is one concept that needs its length (about 310 lines): the participant's decision,
whose branches read against each other. Its parts live beside it: what it perceives
(:mod:`~telecam.study.simulated.perception`), where it likes to look
(:mod:`~telecam.study.simulated.habits`), how its hand moves (:mod:`~telecam.study.simulated.hand`),
who it is (:mod:`~telecam.study.simulated.styles`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from telecam.errors import UnknownChoiceError
from telecam.geometry.distance import angle_between
from telecam.geometry.region import DEFAULT_REGION, FeasibleRegion
from telecam.geometry.spherical import Viewpoint, rad
from telecam.study.simulated.habits import (
    INFO_WEIGHT,
    accept_angle,
    angle_to_modes,
    preferred_view,
    trackpad_towards,
    uncertain_direction,
)
from telecam.study.simulated.hand import Stage, StuckDetector, execute, gripper_command
from telecam.study.simulated.perception import Belief, Eye, PerceptionModel, yaw_visibility
from telecam.study.simulated.scene import DECISION_DT, STUDY_MODES, WAIT, Action, Scene
from telecam.study.simulated.styles import Participant

__all__ = ["SimulatedParticipant"]

TOLERANCE = {"pick": (0.009, 0.012, 6.0), "place": (0.008, 0.008, 5.0)}
"""Alignment tolerances (horizontal m, vertical m, yaw deg) before ``care`` scales them."""
PRIOR_STD_M = 0.03
"""How well the participant knows where the goal is before it looks (it saw the layout)."""
PRIOR_YAW_DEG = 15.0
DWELL_S = 1.0
"""How long it stares at an alignment it is unsure of before acting anyway."""
GIVE_UP_FACTOR = 2.0
"""After ``patience_s`` times this in one sub-task it acts, aligned or not."""
VERTICAL_WEIGHT = 3.0
"""Near the goal, a vertical doubt weighs this many times less than a horizontal one in where to look."""
STUCK_DOUBT_M = 0.008
"""A blocked gripper makes the participant doubt its horizontal alignment by this much."""
CONTENT_DEG = 8.0
"""A preferred view this close to the current one is no reason to fly."""

FloatArray = NDArray[np.float64]


class SimulatedParticipant:
    """One participant's policy. Call :meth:`begin_trial` per trial, then :meth:`step` per decision."""

    def __init__(
        self,
        participant: Participant,
        *,
        perception: PerceptionModel | None = None,
        region: FeasibleRegion = DEFAULT_REGION,
        manual_speed_deg_s: float = 45.0,
    ) -> None:
        self.participant = participant
        self.style = participant.style
        self.perception = perception if perception is not None else PerceptionModel()
        self.region = region
        self.manual_speed = float(rad(manual_speed_deg_s))
        self._operator_style = self.style.operator_style()
        self.counts: dict[str, int] = {}

    # -- trial and sub-task ---------------------------------------------------------------------
    def begin_trial(self, mode: str, scene: Scene, rng: np.random.Generator) -> None:
        """Start a trial in camera ``mode`` (one of :data:`STUDY_MODES`) from ``scene``."""
        if mode not in STUDY_MODES:
            raise UnknownChoiceError("camera mode", mode, STUDY_MODES)
        self.mode = mode
        self.rng = rng
        self.eye = Eye(self.perception, self.style.skill, self.style.depth_ratio, rng)
        self.counts = {"requests": 0, "flights": 0, "overrides": 0, "stuck": 0, "gave_up": 0}
        self._begin_subtask(scene)
        self._pause = self.style.reaction_s

    def _begin_subtask(self, scene: Scene) -> None:
        err = scene.goal - scene.point
        prior = err + self.rng.normal(0.0, PRIOR_STD_M, 3)
        yaw_std = float(rad(PRIOR_YAW_DEG))
        self.belief = Belief(prior, PRIOR_STD_M, scene.yaw_error + float(self.rng.normal(0.0, yaw_std)), yaw_std)
        self._phase = scene.phase
        self._t0 = scene.time
        self._stage: Stage = "approach"
        self._views = 0
        self._dwell = 0.0
        self._final = False
        self._manual_goal: Viewpoint | None = None
        self._own_modes: FloatArray | None = None
        self._own_goal: Viewpoint | None = None
        self._checked = False
        self._was_flying = False
        self._blind = False
        self._content: Viewpoint | None = None
        self._asked_from: Viewpoint | None = None
        self._stuck = StuckDetector(DECISION_DT)
        self._commanded = 0.0
        self._last_point = scene.point.copy()

    @property
    def tolerances(self) -> tuple[FloatArray, float]:
        """The alignment tolerance per world axis (3,) metres and of the yaw (rad) now."""
        h, v, yaw = TOLERANCE[self._phase]
        c = self.style.care
        return np.array([h, h, v]) * c, float(rad(yaw)) * c

    # -- the decision ---------------------------------------------------------------------------
    def step(self, scene: Scene) -> Action:
        """The action for the next :data:`DECISION_DT` seconds given what is on screen now."""
        if scene.phase != self._phase:
            self._begin_subtask(scene)
            self._pause = self.style.reaction_s
        self._track_motion(scene)
        self.belief.fade(self.perception, DECISION_DT)
        centre = 0.5 * (scene.point + scene.goal)
        if scene.visible and self.eye.visible(scene.camera, scene.look_at, scene.point, scene.goal):
            self.eye.glance(
                self.belief, scene.goal - scene.point, scene.yaw_error, scene.camera, centre, scene.cube_yaw
            )
        if scene.flying:
            self._was_flying = True
            self._blind = self._blind or not scene.visible
            return self._during_flight(scene)
        if self._was_flying:  # a flight just arrived: take in the new view
            self._was_flying = False
            self._pause = max(self._pause, self.style.reaction_s)
            if self._blind:
                self.belief.reorient(self.perception)
                self._blind = False
        elif self._asked_from is not None and self._near(scene.view, self._asked_from):
            self._content = scene.view  # the camera stayed: asking again will not give another view
        self._asked_from = None
        if self._manual_goal is not None:
            pad = trackpad_towards(
                scene.view, self._manual_goal, self.manual_speed, DECISION_DT, self.style.trackpad_gain
            )
            if pad is not None:
                return Action("trackpad", trackpad=pad)
            self._manual_goal = None
            self._pause = max(self._pause, self.style.reaction_s)
        if self._pause > 1e-9:
            self._pause -= DECISION_DT
            return WAIT
        if self._final:
            return Action("final")
        return self._decide(scene, centre)

    def _decide(self, scene: Scene, centre: FloatArray) -> Action:
        tol, yaw_tol = self.tolerances
        mu, yaw = self.belief.mean, self.belief.yaw
        elapsed = scene.time - self._t0
        if elapsed > GIVE_UP_FACTOR * self.style.patience_s:
            self.counts["gave_up"] += 1
            return self._act_final()
        scaled = float(np.linalg.norm(mu / tol))
        horizontal = float(np.hypot(mu[0], mu[1]))
        if self._stage == "approach" and horizontal < 3 * tol[0] and abs(yaw) < 3 * yaw_tol:
            self._stage = "descend"
        elif self._stage == "descend" and scaled < 1.5 and abs(yaw) < 1.5 * yaw_tol:
            self._stage = "align"
        elif self._stage != "approach" and horizontal > 6 * tol[0]:
            self._stage = "approach"
        elif self._stage == "align" and scaled > 3.0:
            self._stage = "descend"

        coarse = np.array([max(3 * tol[0], 0.3 * horizontal)] * 2 + [1.0])
        if self._stage == "approach":  # only a gross doubt about where to go is worth a view here
            ratio, u, yaw_worry = uncertain_direction(self.belief, coarse, 3 * yaw_tol)
        else:
            ratio, u, yaw_worry = uncertain_direction(self.belief, tol, yaw_tol)
        content = self._content is not None and self._near(scene.view, self._content)
        if (
            ratio > 1.0
            and not content
            and self._may_change_view(elapsed)
            and self._view_cannot_show(scene, centre, u, yaw_worry)
        ):
            weights = self._attention(coarse, tol, yaw_tol)
            _, look, look_yaw = uncertain_direction(self.belief, *weights, expected=True)
            action = self._change_view(scene, centre, look, look_yaw, weights)
            if action is not None:
                return action

        aligned = scaled < 1.0 and abs(yaw) < yaw_tol
        if self._stage == "align" and aligned:
            sure = ratio <= 1.0
            if sure or self._dwell >= DWELL_S or elapsed > self.style.patience_s:
                return self._act_final()
            self._dwell += DECISION_DT
            return WAIT
        return self._move(mu, yaw, tol)

    def _attention(self, coarse: FloatArray, tol: FloatArray, yaw_tol: float) -> tuple[FloatArray, float]:
        """The tolerances that weigh where the participant wants to look: the gross offset while
        approaching; near the goal the horizontal alignment, which decides the grasp and the
        placement, with the vertical gap (that any side-on view shows, and that closes as it
        descends) :data:`VERTICAL_WEIGHT` times less."""
        if self._stage == "approach":
            return coarse, 3 * yaw_tol
        return tol * np.array([1.0, 1.0, VERTICAL_WEIGHT]), yaw_tol

    def _act_final(self) -> Action:
        self._final = True
        self._pause = 0.5 * self.style.reaction_s
        return WAIT

    # -- the camera ---------------------------------------------------------------------------------
    def _may_change_view(self, elapsed: float) -> bool:
        if self.mode == "dynamic":
            return False
        return self._views < self.style.patience_views and elapsed < self.style.patience_s

    def _view_cannot_show(self, scene: Scene, centre: FloatArray, u: FloatArray, yaw_worry: bool) -> bool:
        """Whether more looks from the current view would leave the doubt along ``u``."""
        tol, _ = self.tolerances
        if yaw_worry:
            return yaw_visibility(scene.view.theta, scene.view.phi, scene.cube_yaw) < 0.6
        reach = self.eye.view_sigma_along(u, self.belief, scene.camera, centre, scene.cube_yaw)
        return reach * float(np.linalg.norm(u / tol)) > 0.8

    def _change_view(
        self, scene: Scene, centre: FloatArray, u: FloatArray, yaw_worry: bool, weights: tuple[FloatArray, float]
    ) -> Action | None:
        def utility(modes: FloatArray) -> FloatArray:
            """What a look from each mode would leave of the doubt (tolerance units), as logits."""
            out = np.empty(len(modes))
            for i, (theta, phi) in enumerate(modes):
                camera = Viewpoint(float(theta), float(phi), scene.view.r).position(scene.look_at)
                cov, yaw_var = self.eye.posterior(self.belief, camera, centre, scene.cube_yaw)
                after = Belief(self.belief.mean, 0.0, self.belief.yaw, 0.0)
                after.cov, after.yaw_var = cov, yaw_var
                out[i] = -INFO_WEIGHT * uncertain_direction(after, *weights)[0]
            return out

        goal, modes = preferred_view(
            self.rng, self._operator_style, u, yaw_worry, scene.view, scene.cube_yaw, self.region, utility
        )
        self._views += 1
        self._own_goal, self._own_modes = goal, modes
        if self.mode == "manual" or (self.mode == "assist" and not self.style.uses_assist):
            if self._near(scene.view, goal):
                self._content = scene.view
                return None
            self._manual_goal = goal
            self.counts["flights"] += 1
            pad = trackpad_towards(scene.view, goal, self.manual_speed, DECISION_DT, self.style.trackpad_gain)
            return Action("trackpad", trackpad=pad) if pad is not None else None
        self.counts["requests"] += 1
        self._checked = False
        self._asked_from = scene.view
        return Action("request")

    @staticmethod
    def _near(a: Viewpoint, b: Viewpoint) -> bool:
        return bool(float(angle_between(a.direction, b.direction)) < rad(CONTENT_DEG))

    def _during_flight(self, scene: Scene) -> Action:
        if self.mode != "assist" or self._checked or scene.flight_elapsed < self.style.reaction_s:
            return WAIT
        self._checked = True
        own = self._own_modes
        goal = scene.flight_goal
        far = own is not None and goal is not None and angle_to_modes(goal, own) > accept_angle(self.style.trust)
        habit = self.rng.random() < 0.5 * (1.0 - self.style.trust)
        if not (far or habit) or self._own_goal is None:
            return WAIT
        self.counts["overrides"] += 1
        self._manual_goal = self._own_goal
        pad = trackpad_towards(scene.view, self._own_goal, self.manual_speed, DECISION_DT, self.style.trackpad_gain)
        return (
            Action("trackpad", trackpad=pad) if pad is not None else Action("trackpad", trackpad=np.array([0.0, 0.1]))
        )

    # -- the gripper ------------------------------------------------------------------------------------
    def _move(self, mu: FloatArray, yaw: float, tol: FloatArray) -> Action:
        v, yaw_rate = gripper_command(self._stage, mu, yaw, tol, self.style)
        self.belief.predict(v * DECISION_DT, yaw_rate * DECISION_DT, self.perception)
        self._commanded = float(np.linalg.norm(v)) * DECISION_DT
        noisy, noisy_yaw = execute(v, yaw_rate, self.style, self.rng)
        return Action("move", velocity=noisy, yaw_rate=noisy_yaw)

    def _track_motion(self, scene: Scene) -> None:
        """Notice when commanded motion does not move the gripper (blocked by a cube): lift and retry."""
        commanded, self._commanded = self._commanded, 0.0
        actual = float(np.linalg.norm(scene.point - self._last_point))
        self._last_point = scene.point.copy()
        if commanded > 0.0 and self._stage != "approach" and self._stuck.update(commanded, actual):
            self.counts["stuck"] += 1
            self._stage = "approach"
            self.belief.cov[:2, :2] += np.eye(2) * STUCK_DOUBT_M**2
