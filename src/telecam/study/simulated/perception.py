"""What a simulated participant perceives through the one camera, computed from geometry.

No pixels are rendered. The participant looks at the error that matters now, ``e = goal -
point`` (world, metres): the gripper's tool centre point against the red cube while picking,
the held cube against the place target while placing. A look ("glance") from the camera sees
``e`` in the viewing frame ``F`` (columns right, up, back, as in :mod:`telecam.sim.viewing`,
here about the midpoint of point and goal):

- across the image (right, up) with small noise, ``skill * (IMAGE_FLOOR + IMAGE_RATIO * |e_k|)``,
  worse when the objects are stacked and seen from above (the upper one hides the lower:
  ``1 + OCCLUSION_GAIN * cos^2(theta)``) and when the view is not square to the cube's faces;
  the share ``image_persistence`` of its variance is the same for every look from one view (a
  misjudgment of the still image, e.g. of edges at different depths lining up), the rest new
  at every look: staring at one image does not average the misjudgment away, another view does;
- along the viewing direction (depth, the ambiguity of a 2-D screen) with a large *persistent*
  misjudgment ``beta * |e_depth| + b0``, drawn once per view (``beta ~ N(0, skill *
  depth_ratio)``, ``b0 ~ N(0, skill * DEPTH_FLOOR)``): staring does not fix it, another view
  (``NEW_VIEW_DEG`` away, or the camera carried ``PARALLAX_M`` across: motion parallax, which
  is what Dyna-Cam offers) draws a new one; the participant believes this misjudgment to be
  ``DEPTH_CONFIDENCE`` times smaller than it is (overconfidence in a flat image's depth);
- the yaw error (fingers against the cube's faces) with ``skill * YAW_FLOOR / (0.25 + 0.75 v)``,
  ``v = max(cos theta, squareness * sin theta)``: best from above or square to a face.

Nothing is seen when the frame is masked or when the point or the goal is outside the field
of view. The participant fuses glances and its own (known) commands in a :class:`Belief`, a
Kalman filter over ``e`` and the yaw error, that uses a view's depth once (again only when the
belief along that axis has become worse than one look), and that takes its looks across the
image to be independent: it grows surer by staring than it becomes right. What it saw fades:
the belief's variance grows by ``DRIFT^2`` per second (working memory), and with every
commanded motion; after a black screen (Study 1 masks automatic flights) it grows by
``REORIENT^2``: the paper masked the moves so that "the spatial perception is solely based on
the stationary images".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from telecam.errors import ConfigError
from telecam.geometry.spherical import rad

__all__ = ["Belief", "Eye", "PerceptionModel", "viewing_frame", "yaw_visibility"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class PerceptionModel:
    """The noise of the screen (metres, degrees; ``image_persistence`` a share in ``[0, 1]``,
    ``depth_confidence`` a ratio > 0); see the module docstring."""

    image_floor_m: float = 0.003
    image_ratio: float = 0.05
    image_persistence: float = 0.8
    depth_floor_m: float = 0.018
    depth_glance_m: float = 0.001
    yaw_floor_deg: float = 2.5
    new_view_deg: float = 10.0
    parallax_m: float = 0.10
    occlusion_gain: float = 2.0
    square_gain: float = 0.3
    half_fov_deg: float = 19.0
    motion_ratio: float = 0.15
    drift_m_s: float = 0.002
    yaw_motion_ratio: float = 0.15
    depth_confidence: float = 3.0
    reorient_m: float = 0.004
    reorient_yaw_deg: float = 5.0

    def __post_init__(self) -> None:
        for name in self.__dataclass_fields__:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v) or v < 0:
                raise ConfigError(f"perception model: {name} must be a finite number >= 0, got {v!r}")
        if self.depth_confidence <= 0:
            raise ConfigError(f"perception model: depth_confidence must be > 0, got {self.depth_confidence!r}")
        if self.image_persistence > 1:
            raise ConfigError(f"perception model: image_persistence must be in [0, 1], got {self.image_persistence!r}")
        if not 0 < self.half_fov_deg < 90:
            raise ConfigError(f"perception model: half_fov_deg must be in (0, 90), got {self.half_fov_deg!r}")


def viewing_frame(camera: FloatArray, point: FloatArray) -> tuple[FloatArray, float, float]:
    """The viewing frame ``(3, 3)`` (columns right, up, back) of a camera at ``camera`` seen
    about ``point`` (both ``(3,)`` metres), and that view's ``theta`` and ``phi`` (radians):
    :func:`telecam.sim.viewing.view_axes` of the view, computed directly (it runs at every look).

    >>> f, theta, phi = viewing_frame(np.array([0.6, 0.0, 0.0]), np.zeros(3))
    >>> f[:, 2].round(6).tolist(), round(float(np.degrees(theta)), 3)
    ([1.0, 0.0, 0.0], 90.0)
    >>> from telecam.geometry.spherical import Viewpoint
    >>> from telecam.sim.viewing import view_axes
    >>> v = Viewpoint.from_degrees(40.0, 70.0)
    >>> bool(np.allclose(viewing_frame(v.position(np.zeros(3)), np.zeros(3))[0], view_axes(v)))
    True
    """
    d = np.asarray(camera, dtype=np.float64) - np.asarray(point, dtype=np.float64)
    back = d / math.sqrt(float(d @ d))
    phi = math.atan2(back[1], back[0])
    right = np.array([-math.sin(phi), math.cos(phi), 0.0])
    up = np.array([back[1] * right[2] - back[2] * right[1], back[2] * right[0] - back[0] * right[2],
                   back[0] * right[1] - back[1] * right[0]])  # fmt: skip
    theta = math.acos(min(1.0, max(-1.0, float(back[2]))))
    return np.stack([right, up, back], axis=1), theta, phi


def yaw_visibility(theta: float, phi: float, cube_yaw: float) -> float:
    """How well a view (radians) shows a yaw error of a cube turned by ``cube_yaw``, in ``[0, 1]``:
    ``max(cos theta, squareness * sin theta)``, squareness ``|cos 2 (phi - yaw)|``.

    >>> round(yaw_visibility(np.pi / 2, 0.0, 0.0), 6), round(yaw_visibility(np.pi / 2, np.pi / 4, 0.0), 6)
    (1.0, 0.0)
    """
    square = abs(math.cos(2.0 * (phi - cube_yaw)))
    return max(math.cos(theta), square * math.sin(theta), 0.0)


class Belief:
    """A participant's estimate of the error ``e`` (3,) metres and of the yaw error (rad): a
    Kalman filter with means ``mean``, ``yaw`` and covariances ``cov`` (3, 3), ``yaw_var``."""

    def __init__(self, mean: FloatArray, std_m: float, yaw: float, yaw_std: float) -> None:
        self.mean = np.asarray(mean, dtype=np.float64).copy()
        self.cov = np.eye(3) * std_m**2
        self.yaw = float(yaw)
        self.yaw_var = float(yaw_std) ** 2

    def fade(self, model: PerceptionModel, dt: float) -> None:
        """``dt`` seconds pass: what was seen fades from working memory."""
        self.cov += np.eye(3) * model.drift_m_s**2 * dt

    def reorient(self, model: PerceptionModel) -> None:
        """The screen was black while the camera jumped: the new image must be related to the old
        one again, and what was seen before counts for less."""
        self.cov += np.eye(3) * model.reorient_m**2
        self.yaw_var += float(rad(model.reorient_yaw_deg)) ** 2

    def predict(self, displacement: FloatArray, yaw_change: float, model: PerceptionModel) -> None:
        """The participant moved the point by ``displacement`` (3,) and turned by ``yaw_change``
        (what it commanded): the error shrinks by that, its uncertainty grows."""
        d = np.asarray(displacement, dtype=np.float64)
        self.mean -= d
        self.cov += np.eye(3) * (model.motion_ratio * float(np.linalg.norm(d))) ** 2
        self.yaw -= yaw_change
        self.yaw_var += (model.yaw_motion_ratio * yaw_change) ** 2

    def update(self, z: FloatArray, h: FloatArray, var: FloatArray) -> None:
        """Fuse a measurement ``z = h @ e + noise`` (``h`` (k, 3), ``var`` (k,) variances)."""
        s = h @ self.cov @ h.T + np.diag(var)
        gain = np.linalg.solve(s, h @ self.cov).T
        self.mean = self.mean + gain @ (z - h @ self.mean)
        self.cov = (np.eye(3) - gain @ h) @ self.cov
        self.cov = 0.5 * (self.cov + self.cov.T)

    def update_yaw(self, z: float, var: float) -> None:
        k = self.yaw_var / (self.yaw_var + var)
        self.yaw += k * (z - self.yaw)
        self.yaw_var *= 1.0 - k

    def std_along(self, u: FloatArray) -> float:
        """Standard deviation (metres) of the belief along the unit vector ``u`` (3,)."""
        return float(np.sqrt(max(float(u @ self.cov @ u), 0.0)))


class Eye:
    """One participant's perception: the noise model scaled by ``skill`` and ``depth_ratio``,
    the persistent depth misjudgment of the current view, and the glances it takes."""

    def __init__(self, model: PerceptionModel, skill: float, depth_ratio: float, rng: np.random.Generator) -> None:
        self.model = model
        self.skill = float(skill)
        self.depth_ratio = float(depth_ratio)
        self.rng = rng
        self._depth_dir: FloatArray | None = None
        self._depth_at = np.zeros(3)
        self._beta = 0.0
        self._b0 = 0.0
        self._image_z = np.zeros(2)
        self.glances = 0

    def sigmas(self, error: FloatArray, frame: FloatArray, theta: float, phi: float, cube_yaw: float) -> FloatArray:
        """Noise ``(3,)`` metres of a look at ``error`` through ``frame`` (the view at ``theta``,
        ``phi`` radians): right, up, and the depth the participant expects: its own estimate of
        its misjudgment, ``depth_confidence`` times too small (people trust a flat image's depth
        more than it deserves)."""
        m = self.model
        z = frame.T @ error
        stacked = math.hypot(error[0], error[1]) < 0.04 and error[2] < 0.0
        occlusion = 1.0 + (m.occlusion_gain * math.cos(theta) ** 2 if stacked else 0.0)
        square = 1.0 + m.square_gain * (1.0 - abs(math.cos(2.0 * (phi - cube_yaw))))
        image = self.skill * (m.image_floor_m + m.image_ratio * np.abs(z[:2])) * occlusion * square
        depth = self.skill * (m.depth_floor_m + self.depth_ratio * abs(z[2])) / m.depth_confidence
        return np.array([image[0], image[1], depth])

    def visible(self, camera: FloatArray, look_at: FloatArray, *points: FloatArray) -> bool:
        """Whether every point lies within the camera's field of view."""
        axis = look_at - camera
        norm = math.sqrt(float(axis @ axis))
        if norm == 0.0:
            return True
        limit = math.cos(math.radians(self.model.half_fov_deg))
        for p in points:
            ray = p - camera
            length = math.sqrt(float(ray @ ray))
            if length > 0.0 and float(ray @ axis) / (length * norm) < limit:
                return False
        return True

    def glance(
        self,
        belief: Belief,
        error: FloatArray,
        yaw_error: float,
        camera: FloatArray,
        centre: FloatArray,
        cube_yaw: float,
    ) -> None:
        """One look at the true ``error`` (3,) and ``yaw_error`` (rad) from a camera at ``camera``
        about ``centre`` (the midpoint of point and goal); fused into ``belief``."""
        frame, theta, phi = viewing_frame(camera, centre)
        back = frame[:, 2]
        moved = camera - self._depth_at
        new = (
            self._depth_dir is None
            or float(back @ self._depth_dir) < math.cos(math.radians(self.model.new_view_deg))
            or float(moved @ moved) > self.model.parallax_m**2
        )
        if new:
            self._depth_dir, self._depth_at = back.copy(), np.array(camera, dtype=np.float64)
            self._beta = float(self.rng.normal(0.0, self.skill * self.depth_ratio))
            self._b0 = float(self.rng.normal(0.0, self.skill * self.model.depth_floor_m))
            self._image_z = self.rng.normal(0.0, 1.0, 2)
        truth = frame.T @ error
        sig = self.sigmas(belief.mean, frame, theta, phi, cube_yaw)
        rho = self.model.image_persistence
        image = sig[:2] * (np.sqrt(rho) * self._image_z + np.sqrt(1.0 - rho) * self.rng.normal(0.0, 1.0, 2))
        depth = self._beta * abs(truth[2]) + self._b0 + self.rng.normal(0.0, self.model.depth_glance_m)
        noise = np.array([image[0], image[1], depth])
        use_depth = new or belief.std_along(back) > 1.5 * sig[2]
        rows = 3 if use_depth else 2
        belief.update((truth + noise)[:rows], frame.T[:rows], sig[:rows] ** 2)
        vis = yaw_visibility(theta, phi, cube_yaw)
        yaw_sigma = self.skill * float(rad(self.model.yaw_floor_deg)) / (0.25 + 0.75 * vis)
        belief.update_yaw(yaw_error + float(self.rng.normal(0.0, yaw_sigma)), yaw_sigma**2)
        self.glances += 1

    def posterior(
        self, belief: Belief, camera: FloatArray, centre: FloatArray, cube_yaw: float
    ) -> tuple[FloatArray, float]:
        """The covariance (3, 3) and yaw variance the participant expects after one look from a
        camera at ``camera`` (3,) about ``centre`` (its depth counted as it believes it to be)."""
        frame, theta, phi = viewing_frame(camera, centre)
        sig = self.sigmas(belief.mean, frame, theta, phi, cube_yaw)
        info = np.linalg.inv(belief.cov) + frame @ np.diag(1.0 / sig**2) @ frame.T
        vis = yaw_visibility(theta, phi, cube_yaw)
        yaw_var = (self.skill * float(rad(self.model.yaw_floor_deg)) / (0.25 + 0.75 * vis)) ** 2
        return np.asarray(np.linalg.inv(info), dtype=np.float64), 1.0 / (1.0 / belief.yaw_var + 1.0 / yaw_var)

    def view_sigma_along(
        self, u: FloatArray, belief: Belief, camera: FloatArray, centre: FloatArray, cube_yaw: float
    ) -> float:
        """The standard deviation (metres) that more looks from ``camera`` could reach along ``u``
        (3,) from the image alone (the depth of a view already looked from adds nothing)."""
        frame, theta, phi = viewing_frame(camera, centre)
        sig = self.sigmas(belief.mean, frame, theta, phi, cube_yaw)
        info = float(np.sum((frame.T[:2] @ u) ** 2 / sig[:2] ** 2))
        return 1.0 / np.sqrt(info) if info > 0 else np.inf
