"""The station's settings (``telecam serve``'s flags), validated once, in one frozen dataclass."""

from __future__ import annotations

import dataclasses
import ipaddress
import string
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from telecam.checks import check_flag, check_int, check_number
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.station.motion import MOTION_FRAMES
from telecam.training.config import TrainConfig

__all__ = ["MIN_TOKEN_LENGTH", "StationConfig", "is_loopback", "station_default"]

MIN_TOKEN_LENGTH = 16
"""Shortest access token accepted, characters (``--token auto`` makes a 43-character one)."""
TOKEN_CHARACTERS = frozenset(string.ascii_letters + string.digits + "._~-")
"""Characters a token may use: safe in a URL query and in a cookie without escaping."""
MAX_FRAME_SIZE = (1920, 1080)
"""Largest video frame, pixels (width, height)."""


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or a name) only reaches this machine.

    >>> is_loopback("127.0.0.1"), is_loopback("::1"), is_loopback("localhost"), is_loopback("0.0.0.0")
    (True, True, True, False)
    """
    name = host.strip().strip("[]").lower()
    if name == "localhost":
        return True
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


@dataclass(frozen=True)
class StationConfig:
    """Everything ``telecam serve`` is told.

    Network: ``host``, ``port``, the access ``token`` (``None``: none; required off loopback).
    Video: ``width`` x ``height`` pixels at ``fps`` frames per second, JPEG ``quality`` (1-100).
    Sessions: ``task`` and ``mode`` a new session starts with, the ``rig`` of its simulated
    workplace (:data:`telecam.sim.scene.RIGS`: ``ur``, the paper's two arms, or ``floating``), ``max_sessions`` at once,
    ``session_ttl_s`` a detached session is kept for its tab to come back, ``randomize``
    (Study 2's random layouts), ``seed`` of the sessions' random generators,
    ``alternatives`` distinct views offered per request (``N`` steps through them; 0 = off),
    ``occlusion_penalty`` (:class:`~telecam.camera.ModeConfig`'s: requested views that hide the target lose score),
    ``gripper_speed`` m/s and ``yaw_rate`` rad/s at full input, ``motion_frame`` the frame the
    gripper keys move in (one of :data:`~telecam.station.motion.MOTION_FRAMES`: ``view``, the
    paper's, or ``gravity``, W/S along world z).
    Data and learning: the SQLite ``db``, the serving ``model`` folder (``None``: the default
    model), ``swap_every`` recorded interactions between weight swaps, ``train`` (run the online
    trainer), ``train_epochs`` per round (by default ``TrainConfig``'s), ``train_data`` (extra
    JSONL records the trainer learns from besides the database; ``None``: the default model's
    demonstrations when that model serves), ``checkpoints`` (folder of the trainer's checkpoints;
    ``None``: beside ``db``). ``video``: record the operator's video of every attempt beside the
    database (:mod:`telecam.station.video`), until its folder holds ``video_budget_mb`` megabytes.

    A field's ``metadata`` holds its flag's ``help`` (``{default}`` filled in) and ``metavar``:
    the ``telecam serve`` flags are made from them (:mod:`telecam.cli.fields`); a field without
    ``help`` is no flag.
    """

    host: str = field(
        default="127.0.0.1", metadata={"help": "address to listen on (default {default}; others need --token)"}
    )
    port: int = field(default=8000, metadata={"help": "TCP port (default {default}; 0: any free one)"})
    db: Path = field(
        default=Path("telecam-station.db"),
        metadata={"help": "SQLite database of records (default {default})", "metavar": "FILE"},
    )
    model: Path | None = field(
        default=None, metadata={"help": "checkpoint to serve (default: the default model, made once)", "metavar": "DIR"}
    )
    token: str | None = field(
        default=None, metadata={"help": "access token every request must carry; 'auto' makes one", "metavar": "T"}
    )
    task: str = field(default="top-place", metadata={"help": "task a new session starts with (default {default})"})
    rig: str = field(
        default="ur",
        metadata={"help": "the simulated workplace: ur (the paper's two arms, default) or floating (an ideal "
                  "gripper and camera, faster)"},
    )  # fmt: skip
    mode: str = field(default="assist", metadata={"help": "camera mode a new session starts with (default {default})"})
    width: int = field(default=1280, metadata={"help": "video width, pixels"})
    height: int = field(default=720, metadata={"help": "video height, pixels"})
    fps: float = field(default=30.0, metadata={"help": "video frames per second"})
    quality: int = field(default=80, metadata={"help": "JPEG quality, 1-100"})
    swap_every: int = field(
        default=5,
        metadata={"help": "recorded interactions between swaps of the serving model's weights", "metavar": "N"},
    )
    train: bool = field(default=True, metadata={"help": "no online training (the serving model stays)"})
    train_epochs: int = field(
        default=TrainConfig.epochs, metadata={"help": "epochs per online training round (default {default})"}
    )
    precision: str = field(
        default="auto",
        metadata={"help": "the serving model's precision (auto: bf16 where the CPU has it natively, else fp32)"},
    )
    device: str = field(
        default="auto", metadata={"help": "where the model predicts and the trainer trains (auto: CUDA when present)"}
    )
    train_data: Path | None = field(
        default=None, metadata={"help": "records the trainer learns from besides the database", "metavar": "FILE.jsonl"}
    )
    checkpoints: Path | None = field(
        default=None, metadata={"help": "the trainer's checkpoint folder (default: DB.models)", "metavar": "DIR"}
    )
    max_sessions: int = field(default=4, metadata={"help": "browser tabs served at once"})
    alternatives: int = field(default=3, metadata={"help": "distinct views per request (N key)"})
    occlusion_penalty: float = field(
        default=0.0,
        metadata={"help": "score a requested view loses per share of the target it hides (0-1; default 0: off)",
                  "metavar": "P"},
    )  # fmt: skip
    randomize: bool = field(default=False, metadata={"help": "random cube layouts at each trial (Study 2)"})
    seed: int = field(default=0, metadata={"help": "seed of the sessions' random generators (and a study's)"})
    motion_frame: str = field(
        default=MOTION_FRAMES[0],
        metadata={"help": "frame of the gripper keys: view (the paper's) or gravity (W/S along world z)",
                  "choices": MOTION_FRAMES},
    )  # fmt: skip
    video: bool = field(default=True, metadata={"help": "no recording of the operator's video (DB.videos/)"})
    video_budget_mb: float = field(
        default=4096.0,
        metadata={
            "help": "the videos' folder may hold this many MB; then recording stops (default {default:g})",
            "metavar": "MB",
        },
    )
    session_ttl_s: float = 600.0
    gripper_speed: float = 0.08
    yaw_rate: float = 0.8

    def __post_init__(self) -> None:
        if not isinstance(self.host, str) or not self.host.strip():
            raise ConfigError(f"station: host must be an address or a name, got {self.host!r}")
        check_int("station: port", self.port, 0, 65535)
        if self.token is not None:
            t = self.token
            if not isinstance(t, str) or len(t) < MIN_TOKEN_LENGTH or not set(t) <= TOKEN_CHARACTERS:
                raise ConfigError(
                    f"station: --token must be at least {MIN_TOKEN_LENGTH} characters of A-Z a-z 0-9 . _ ~ - "
                    "(or 'auto' for a random one)"
                )
        elif not is_loopback(self.host):
            raise ConfigError(
                f"station: listening on {self.host!r} (not loopback) needs an access token: --token T or --token auto"
            )
        _int_in(self, "width", 16, MAX_FRAME_SIZE[0])
        _int_in(self, "height", 16, MAX_FRAME_SIZE[1])
        _int_in(self, "quality", 1, 100)
        _int_in(self, "max_sessions", 1, 64)
        _int_in(self, "alternatives", 0, 16)
        _int_in(self, "swap_every", 1, 1_000_000)
        _int_in(self, "train_epochs", 1, 100_000)
        from telecam.model.precision import DEVICES, PRECISIONS

        if self.precision not in PRECISIONS:
            raise UnknownChoiceError("station precision", self.precision, PRECISIONS)
        if self.device not in DEVICES:
            raise UnknownChoiceError("station device", self.device, DEVICES)
        _number_in(self, "fps", 1.0, 120.0)
        from telecam.camera.settings import OCCLUSION_PENALTY_RANGE

        _number_in(self, "occlusion_penalty", *OCCLUSION_PENALTY_RANGE)
        _number_in(self, "video_budget_mb", 0.0, 1e7)
        _number_in(self, "session_ttl_s", 0.0, 86_400.0)
        _number_in(self, "gripper_speed", 1e-3, 0.25)
        _number_in(self, "yaw_rate", 1e-3, 1.5)
        from telecam.camera.settings import MODES  # imported here: the CLI builds its parser from this module
        from telecam.sim.scene import check_rig
        from telecam.sim.tasks import TASKS

        if self.task not in TASKS:
            raise UnknownChoiceError("task", self.task, TASKS)
        check_rig(self.rig)
        if self.mode not in MODES:
            raise UnknownChoiceError("camera mode", self.mode, MODES)
        if self.motion_frame not in MOTION_FRAMES:
            raise UnknownChoiceError("motion frame", self.motion_frame, MOTION_FRAMES)
        for name in ("randomize", "train", "video"):
            check_flag(f"station: {name}", getattr(self, name))
        check_int("station: seed", self.seed, 0)
        for name in ("db", "model", "train_data", "checkpoints"):
            value = getattr(self, name)
            if value is not None:
                object.__setattr__(self, name, Path(value))

    @property
    def checkpoint_dir(self) -> Path:
        """Where the online trainer writes its checkpoints."""
        return self.checkpoints if self.checkpoints is not None else self.db.with_name(self.db.name + ".models")

    @property
    def video_dir(self) -> Path:
        """Where the operator's videos go: ``DB.videos`` beside the database."""
        from telecam.data.video import videos_folder

        return videos_folder(self.db)

    @property
    def url_host(self) -> str:
        """The host as it goes into a URL (IPv6 in brackets; ``0.0.0.0`` and ``::`` as loopback)."""
        h = self.host.strip()
        if h in ("0.0.0.0", ""):
            return "127.0.0.1"
        if h == "::":
            return "[::1]"
        return f"[{h}]" if ":" in h and not h.startswith("[") else h


def station_default(name: str) -> Any:
    """The default of :class:`StationConfig`'s field ``name`` (written there once), for the
    benchmarks' settings that mirror a station flag.

    >>> station_default("fps"), station_default("rig")
    (30.0, 'ur')
    """
    return next(f.default for f in dataclasses.fields(StationConfig) if f.name == name)


def _int_in(cfg: StationConfig, name: str, lo: int, hi: int) -> None:
    check_int(f"station: {name}", getattr(cfg, name), lo, hi)


def _number_in(cfg: StationConfig, name: str, lo: float, hi: float) -> None:
    object.__setattr__(cfg, name, check_number(f"station: {name}", getattr(cfg, name), lo, hi))
