"""The hardware bridge: one :class:`Robot` interface and one :class:`VideoSource` interface.

Backends: the MuJoCo arms (:mod:`.mujoco`), the paper's UR arms over ``ur_rtde`` (:mod:`.ur`),
a V4L2 camera through PyAV (:mod:`.video`). The bridge (:mod:`.bridge`) makes a robot follow the
station's workplace within the arms' limits (:mod:`.limits`, :mod:`.stream`); :mod:`.config` is
``telecam serve``'s ``--robot`` flags. Only the interfaces are imported here: ``ur_rtde`` and
PyAV load when a backend that needs them is made. See docs/robots.md.
"""

from telecam.robots.interface import ARMS, Frame, Robot, RobotState, ServoTargets, VideoSource

__all__ = ["ARMS", "Frame", "Robot", "RobotState", "ServoTargets", "VideoSource"]
