"""What a camera controller is given each tick, and what it gives back.

The trackpad (paper Sec. 3.3): a 2-D vector ``(x, y)`` with ``|v| <= 1`` (longer vectors are
scaled to length 1), or one of eight compass directions (:data:`TRACKPAD_DIRECTIONS`; ``"N"`` is
up, ``"E"`` right). The direction is the camera's own motion in its image: right (+x) moves the
camera to its right on the sphere, which is +phi (counter-clockwise seen from above); up (+y)
moves it up, which is -theta (towards the zenith).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, fields
from typing import Literal, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from telecam.data.state import ManipulationState
from telecam.errors import CommandError, UnknownChoiceError
from telecam.geometry.reach import ViewReach
from telecam.geometry.spherical import Viewpoint

__all__ = ["EVENTS", "TRACKPAD_DIRECTIONS", "CameraContext", "CameraTick", "Source", "trackpad_vector"]

Source = Literal["auto", "manual"]
"""Who moved the camera in a tick (``None`` when nobody did)."""

_DIAGONAL = float(np.sqrt(0.5))
TRACKPAD_DIRECTIONS: dict[str, tuple[float, float]] = {
    "N": (0.0, 1.0),
    "NE": (_DIAGONAL, _DIAGONAL),
    "E": (1.0, 0.0),
    "SE": (_DIAGONAL, -_DIAGONAL),
    "S": (0.0, -1.0),
    "SW": (-_DIAGONAL, -_DIAGONAL),
    "W": (-1.0, 0.0),
    "NW": (-_DIAGONAL, _DIAGONAL),
}
"""The eight trackpad directions as unit vectors ``(right, up)``."""

FloatArray = NDArray[np.float64]
_T = TypeVar("_T")


def trackpad_vector(direction: str | ArrayLike | None) -> FloatArray:
    """The trackpad input as a vector ``(right, up)`` of length <= 1; ``None`` or ``""`` is no input.

    >>> trackpad_vector("NE").round(4).tolist()
    [0.7071, 0.7071]
    >>> trackpad_vector([3.0, 4.0]).tolist()  # scaled to length 1
    [0.6, 0.8]
    """
    if direction is None or (isinstance(direction, str) and direction == ""):
        return np.zeros(2)
    if isinstance(direction, str):
        key = direction.upper()
        if key not in TRACKPAD_DIRECTIONS:
            raise UnknownChoiceError("trackpad direction", direction, TRACKPAD_DIRECTIONS)
        return np.array(TRACKPAD_DIRECTIONS[key])
    try:
        v = np.asarray(direction, dtype=np.float64)
    except (TypeError, ValueError):
        raise CommandError(f"camera command: trackpad must be 2 numbers or a direction, got {direction!r}") from None
    if v.shape != (2,) or not np.all(np.isfinite(v)):
        raise CommandError(f"camera command: trackpad input must be 2 finite numbers, got {v.tolist()}")
    return _unit_clipped(v).copy()


_NO_INPUT = np.zeros(2)
_NO_INPUT.setflags(write=False)


def _unit_clipped(v: FloatArray) -> FloatArray:
    """``v`` ``(2,)`` scaled to length 1 when longer (the trackpad's rule, :func:`trackpad_vector`)."""
    n = float(np.hypot(v[0], v[1]))
    return v / n if n > 1.0 else v


def _point(value: ArrayLike, name: str) -> FloatArray:
    try:
        p = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise CommandError(f"camera context: {name} must be 3 numbers (metres), got {value!r}") from None
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise CommandError(f"camera context: {name} must be 3 finite numbers (metres), got {p.tolist()}")
    p.setflags(write=False)
    return p


@dataclass(frozen=True, eq=False)
class CameraContext:
    """One tick's inputs to a camera controller (world frame, metres, seconds).

    ``time``: seconds at the start of the tick. ``view``: the camera's current viewpoint about
    the point it looks at, ``target`` (as the simulator's ``camera_view``; ``dynamic`` ignores
    it). ``target``, ``gripper``: positions ``(3,)``. ``gripper_stationary``: whether the
    gripper is at rest (the model is only asked then). ``manual``: trackpad input, see
    :func:`trackpad_vector` (zero = none). ``request``: whether a view was requested this tick
    (the trigger pressed without the trackpad). ``state``: the manipulation state for the model,
    needed by ``auto``/``assist`` on a request. ``reach``: which views the camera can take beyond the
    region's bounds (a robot's camera, :class:`~telecam.geometry.reach.ViewReach`; ``None``: every
    view of the region, the ideal camera): flights end at the last view it can take, and the model
    is asked for reachable views only. ``visibility``: ``view -> share`` in ``[0, 1]`` of the target
    a camera at ``view`` would see (the workplace's occlusion measure; ``None``: not measured), for
    the occlusion penalty.
    """

    time: float
    view: Viewpoint
    target: FloatArray
    gripper: FloatArray
    gripper_stationary: bool = True
    manual: FloatArray | str | None = None
    request: bool = False
    state: ManipulationState | None = None
    reach: ViewReach | None = None
    visibility: Callable[[Viewpoint], float] | None = None

    def __post_init__(self) -> None:
        """Check and normalise a context built by hand (the boundary: tests, benchmarks, a robot's
        backend); the driver's per-tick contexts come from :meth:`trusted` and are not re-checked."""
        if isinstance(self.time, bool) or not isinstance(self.time, int | float) or not np.isfinite(self.time):
            raise CommandError(f"camera context: time must be finite seconds, got {self.time!r}")
        if not isinstance(self.view, Viewpoint):
            raise CommandError(f"camera context: view must be a Viewpoint, got {self.view!r}")
        object.__setattr__(self, "time", float(self.time))
        object.__setattr__(self, "target", _point(self.target, "target"))
        object.__setattr__(self, "gripper", _point(self.gripper, "gripper"))
        manual = trackpad_vector(self.manual)
        manual.setflags(write=False)
        object.__setattr__(self, "manual", manual)
        for name in ("gripper_stationary", "request"):
            if not isinstance(getattr(self, name), bool | np.bool_):
                raise CommandError(f"camera context: {name} must be true or false, got {getattr(self, name)!r}")
            object.__setattr__(self, name, bool(getattr(self, name)))
        if self.state is not None and not isinstance(self.state, ManipulationState):
            raise CommandError(f"camera context: state must be a ManipulationState, got {type(self.state).__name__}")
        if self.reach is not None and not isinstance(self.reach, ViewReach):
            raise CommandError(
                f"camera context: reach must offer reachable(view, target), got {type(self.reach).__name__}"
            )
        if self.visibility is not None and not callable(self.visibility):
            raise CommandError(f"camera context: visibility must be a function of a view, got {self.visibility!r}")

    @classmethod
    def trusted(
        cls,
        time: float,
        view: Viewpoint,
        target: FloatArray,
        gripper: FloatArray,
        gripper_stationary: bool,
        manual: FloatArray | None,
        request: bool,
        state: ManipulationState | None,
        reach: ViewReach | None = None,
        visibility: Callable[[Viewpoint], float] | None = None,
    ) -> CameraContext:
        """A tick's context from inputs already checked where they entered (a workplace's own
        time, view and positions ``(3,)``; the trackpad ``(right, up)`` checked by the page's
        protocol or made by a simulated participant), built 30 or more times a second without
        re-checking them; only the trackpad is scaled to length <= 1 (``None``: no input).
        """
        manual = _NO_INPUT if manual is None else _unit_clipped(manual)
        return _unchecked(
            cls, time, view, target, gripper, gripper_stationary, manual, request, state, reach, visibility
        )

    @property
    def trackpad(self) -> FloatArray:
        """The manual input as a vector ``(right, up)``, length <= 1."""
        return np.asarray(self.manual, dtype=np.float64)

    @property
    def has_manual_input(self) -> bool:
        return bool(np.any(self.trackpad != 0.0))


@dataclass(frozen=True, eq=False)
class CameraTick:
    """A controller's answer for the end of a tick.

    ``view``: the new viewpoint about ``look_at``, the point the camera looks at ``(3,)`` (the
    target; the gripper in ``dynamic``), so ``position = view.position(look_at)``, the camera in the
    world ``(3,)``. The simulator follows with ``set_camera(tick.view)`` (``look_at=tick.look_at``
    in ``dynamic``).
    ``source``: who moved the camera this tick (``"auto"``, ``"manual"`` or ``None`` when nobody
    drove it). ``masked``: whether this frame should be shown black (Study 1's masking during
    automatic moves). ``event``: what happened, if anything (see :data:`EVENTS`).
    """

    view: Viewpoint
    position: FloatArray
    look_at: FloatArray
    source: Source | None = None
    masked: bool = False
    event: str | None = None

    def __post_init__(self) -> None:
        """Check a tick built by hand; the controllers' own come from :meth:`trusted`."""
        object.__setattr__(self, "position", _point(self.position, "position"))
        object.__setattr__(self, "look_at", _point(self.look_at, "look_at"))
        if self.source not in (None, "auto", "manual"):
            raise CommandError(f"camera tick: source must be 'auto', 'manual' or None, got {self.source!r}")
        if self.event is not None and self.event not in EVENTS:
            raise UnknownChoiceError("camera event", self.event, EVENTS)

    @classmethod
    def trusted(
        cls,
        view: Viewpoint,
        position: FloatArray,
        look_at: FloatArray,
        source: Source | None,
        masked: bool = False,
        event: str | None = None,
    ) -> CameraTick:
        """A controller's tick, built every tick without re-checking what the controller made
        (a view, positions ``(3,)`` from its context, one of its sources and :data:`EVENTS`)."""
        return _unchecked(cls, view, position, look_at, source, masked, event)


def _unchecked(cls: type[_T], *values: object) -> _T:
    """An instance of the frozen dataclass ``cls`` with its fields set to ``values`` in order,
    without ``__post_init__``'s checks (for inputs checked where they entered)."""
    obj = object.__new__(cls)
    for f, value in zip(fields(cls), values, strict=True):  # type: ignore[arg-type]
        object.__setattr__(obj, f.name, value)
    return obj


EVENTS = (
    "planned",  # a flight to a new view began
    "arrived",  # the camera reached the view it flew to
    "ignored",  # a request was ignored: the gripper is moving
    "unreachable",  # a request found no view the robot's camera can reach (the camera stays)
    "interrupted",  # manual input stopped an automatic flight (assist)
    "retargeted",  # a manual nudge chose another candidate view (assist, shared autonomy)
    "alternative",  # the operator stepped to the next alternative view
)
"""The events a :class:`CameraTick` can report."""
