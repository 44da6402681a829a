"""Which robot the station runs on (``telecam serve``'s ``--robot`` flags), and opening it.

``--robot sim`` (the default): the simulation is the robot, as always. ``--robot ur``: the
paper's arms over RTDE (:class:`~telecam.robots.ur.URRobot`) at ``--gripper-ip`` (the UR16e) and
``--camera-ip`` (the UR10e), the frames from the V4L2 device ``--video``
(:class:`~telecam.robots.video.AVVideo`). :func:`open_bridge` opens them (in that order: the video
first, the cheap check) and fails with one line naming what is missing.
"""

from __future__ import annotations

import contextlib
import socket
from dataclasses import dataclass, field
from typing import Final

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.robots.bridge import RobotBridge
from telecam.robots.robotiq import Connect as FingersConnect
from telecam.robots.robotiq import RobotiqGripper
from telecam.robots.ur import SERVO_MODES, Connect, URRobot

__all__ = ["FINGERS", "ROBOTS", "RobotConfig", "open_bridge"]

ROBOTS: Final = ("sim", "ur")
"""The robots the station runs on."""
FINGERS: Final = ("robotiq", "none")
"""What closes the fingers on the robots: a Robotiq 2F-85 (:mod:`telecam.robots.robotiq`), or nothing."""


@dataclass(frozen=True)
class RobotConfig:
    """``robot`` (one of :data:`ROBOTS`); for ``"ur"``: ``gripper_ip`` and ``camera_ip`` (the arms'
    addresses or names), ``video_device`` (the camera's V4L2 device, flag ``--video``), ``servo`` (one of
    :data:`~telecam.robots.ur.SERVO_MODES`). The fields' ``metadata`` make the flags
    (:mod:`telecam.cli.fields`)."""

    robot: str = field(
        default="sim",
        metadata={"help": "sim: the simulation (default); ur: the paper's UR arms over RTDE (docs/robots.md)",
                  "choices": ROBOTS},
    )  # fmt: skip
    gripper_ip: str | None = field(
        default=None, metadata={"help": "--robot ur: address of the UR16e carrying the gripper", "metavar": "A"}
    )
    camera_ip: str | None = field(
        default=None, metadata={"help": "--robot ur: address of the UR10e carrying the camera", "metavar": "B"}
    )
    video_device: str | None = field(
        default=None,
        metadata={"help": "--robot ur: the camera's V4L2 device (e.g. /dev/video0)", "metavar": "DEVICE",
                  "flag": "--video"},  # not `video`: StationConfig.video is the recording (--no-video)
    )  # fmt: skip
    servo: str = field(
        default="joint",
        metadata={"help": "--robot ur: joint (servoJ, default) or pose (servoL)", "choices": SERVO_MODES},
    )
    fingers: str = field(
        default="robotiq",
        metadata={"help": "--robot ur: robotiq (a Robotiq 2F-85 through its URCap on the gripper arm, default) "
                  "or none (the fingers are not commanded)", "choices": FINGERS},
    )  # fmt: skip

    def __post_init__(self) -> None:
        if self.robot not in ROBOTS:
            raise UnknownChoiceError("robot", self.robot, ROBOTS)
        if self.servo not in SERVO_MODES:
            raise UnknownChoiceError("servo mode", self.servo, SERVO_MODES)
        if self.fingers not in FINGERS:
            raise UnknownChoiceError("fingers", self.fingers, FINGERS)
        hardware = {"--gripper-ip": self.gripper_ip, "--camera-ip": self.camera_ip, "--video": self.video_device}
        if self.robot == "ur":
            missing = [flag for flag, value in hardware.items() if value is None or not str(value).strip()]
            if missing:
                raise ConfigError(f"robot: --robot ur needs {', '.join(missing)} (see docs/robots.md)")
            if self.gripper_ip == self.camera_ip:
                raise ConfigError(f"robot: --gripper-ip and --camera-ip are the same ({self.gripper_ip}); one arm each")
        else:
            given = [flag for flag, value in hardware.items() if value is not None]
            given += ["--servo"] if self.servo != "joint" else []
            given += ["--fingers"] if self.fingers != "robotiq" else []
            if given:
                raise ConfigError(f"robot: {', '.join(given)} need --robot ur (the simulation has its own)")


def open_bridge(
    config: RobotConfig,
    *,
    width: int,
    height: int,
    fps: float,
    connect: Connect | None = None,
    fingers_connect: FingersConnect | None = None,
) -> RobotBridge | None:
    """The bridge to the robot ``config`` names (``None`` for the simulation): the video
    ``width`` x ``height`` at ``fps``; ``connect``: how an arm's RTDE interfaces are made (``None``:
    ur_rtde's); ``fingers_connect``: how the Robotiq's socket is opened (``None``: a TCP connection)."""
    if config.robot == "sim":
        return None
    from telecam.robots.video import AVVideo

    hosts = {"gripper": str(config.gripper_ip), "camera": str(config.camera_ip)}  # checked: given for "ur"
    video = AVVideo(str(config.video_device), width=width, height=height, fps=fps)
    try:
        robot = URRobot(hosts, servo=config.servo, connect=connect)
    except BaseException:
        video.close()
        raise
    fingers: RobotiqGripper | None = None
    try:
        if config.fingers == "robotiq":
            fingers = RobotiqGripper(hosts["gripper"], connect=fingers_connect or socket.create_connection)
            fingers.activate()
    except BaseException:
        for part in (fingers, robot, video):
            if part is not None:
                with contextlib.suppress(Exception):  # the first error is the one to tell
                    part.close()
        raise
    return RobotBridge(robot, video, fingers=fingers)
