"""Named constants of the simulated remote workplace (paper Sec. 3.1, 3.3, 4.1, Fig. 5).

Everything the scene builder, the tasks and the controllers use is defined here once:
world frame z up, metres, seconds, kilograms, newtons, radians; colours are RGBA in ``[0, 1]``.
The table's top surface is at ``z = TABLE_TOP_Z``; the camera arm stands on the ``+x`` side,
so that the feasible region (``phi`` in ``[-50, 90]`` deg from ``+x``) faces the operator.
"""

from __future__ import annotations

from typing import Final

# -- physics -----------------------------------------------------------------------------------
TIMESTEP_S: Final = 0.002
"""Physics step, seconds."""
GRAVITY: Final = (0.0, 0.0, -9.81)
"""m/s^2."""

# -- table ---------------------------------------------------------------------------------------
TABLE_TOP_Z: Final = 0.75
"""Height of the table's top surface above the floor, metres."""
TABLE_HALF_SIZE: Final = (0.40, 0.50)
"""Half extents of the table top along x and y, metres."""
TABLE_THICKNESS: Final = 0.04
TABLE_LEG_HALF_WIDTH: Final = 0.025
TABLE_FRICTION: Final = (0.6, 0.005, 0.0001)
"""Sliding, torsional, rolling friction of the table top."""

# -- cubes ---------------------------------------------------------------------------------------
CUBE_SIZE: Final = 0.05
"""Edge of the wooden cubes, metres (paper Sec. 4.1)."""
CUBE_HALF: Final = CUBE_SIZE / 2
CUBE_MASS: Final = 0.075
"""kg: a 5 cm cube of wood (600 kg/m^3)."""
CUBE_FRICTION: Final = (0.6, 0.005, 0.0001)
CUBE_SYMMETRY: Final = 4
"""Rotational symmetry order of a cube (and of a square target area) about its z axis."""
SIDE_GAP: Final = 0.005
"""Gap, metres, between a reference cube and the target area placed beside it."""

# -- contacts --------------------------------------------------------------------------------------
CONTACT_CONDIM: Final = 4
"""Contact dimensionality (4: sliding and torsional friction)."""
CONTACT_SOLREF: Final = (0.005, 1.0)
"""Time constant (s) and damping ratio of contacts; >= 2 physics steps."""
CONTACT_SOLIMP: Final = (0.95, 0.99, 0.001, 0.5, 2.0)

# -- gripper (in the spirit of a Robotiq 2F-85) -------------------------------------------------------
GRIPPER_STROKE: Final = 0.085
"""Largest distance between the finger pads, metres (85 mm stroke)."""
FINGER_TRAVEL: Final = GRIPPER_STROKE / 2
"""Each finger's slide range, metres, from touching the other (0) to fully open."""
PAD_HALF_SIZE: Final = (0.011, 0.004, 0.018)
"""Finger pad half extents (x along the finger's width, y normal to the pad, z height), metres."""
PAD_FRICTION: Final = (1.5, 0.02, 0.0002)
"""Rubber pads grip wood: sliding, torsional, rolling friction."""
FINGER_HALF_SIZE: Final = (0.012, 0.006, 0.035)
"""Finger half extents, metres; the pad sits on the finger's inner face."""
FINGER_TIP_BELOW_TCP: Final = 0.02
"""How far, metres, the fingertips reach below the tool centre point (between the pads)."""
PALM_HALF_SIZE: Final = (0.03, 0.065, 0.02)
"""Half extents of the gripper body above the fingers, metres."""
WRIST_RADIUS: Final = 0.035
WRIST_HALF_LENGTH: Final = 0.03
GRIPPER_MASS: Final = 0.9
"""kg, body without fingers."""
FINGER_MASS: Final = 0.05
GRIP_FORCE_N: Final = 25.0
"""Largest force of the finger actuator, newtons (the 2F-85 grips with 20-235 N)."""
FINGER_KP: Final = 1500.0
"""Finger position gain, N/m."""
FINGER_KV: Final = 20.0
"""Finger velocity gain, N s/m."""
ARM_KP: Final = 6000.0
"""Gain of the slide actuators that carry the gripper, N/m."""
ARM_KV: Final = 150.0
ARM_FORCE_N: Final = 60.0
MAX_TRACKING_ERROR: Final = 0.02
"""The arm's commanded position stays within this (metres) of the TCP: a blocked gripper does not wind up."""
YAW_KP: Final = 60.0
"""Gain of the yaw actuator, N m/rad."""
YAW_KV: Final = 3.0
YAW_TORQUE_NM: Final = 10.0
ARM_ARMATURE: Final = 0.05
"""Reflected inertia of the gripper's joints (kg or kg m^2), for stability."""

# -- operator's command limits -------------------------------------------------------------------
MAX_GRIPPER_SPEED: Final = 0.25
"""Largest gripper translation speed, m/s (faster commands are scaled down to it)."""
MAX_YAW_RATE: Final = 1.5
"""Largest gripper rotation rate about gravity, rad/s."""
MAX_CAMERA_RATE: Final = 1.5
"""Largest camera angular rate on the sphere, rad/s (used by rate commands)."""
MAX_RADIAL_RATE: Final = 0.1
"""Largest speed of the camera towards or away from the target, m/s."""
MAX_COMMAND_DT: Final = 1.0
"""Longest single command, seconds."""
GRIPPER_CLOSE_S: Final = 0.6
"""Simulated time given to the fingers to close on a pick, seconds."""
RELEASE_SETTLE_S: Final = 0.8
"""Simulated time given to a released cube to settle before it is measured, seconds."""
PICK_LIFT_M: Final = 0.02
"""A pick succeeds once the red cube is held at least this high (metres) above where it rested when
the fingers closed, for ``PICK_HOLD_S`` (:mod:`telecam.sim.grasp`)."""
PICK_HOLD_S: Final = 0.3
"""How long, seconds, the cube must stay in the closed fingers and lifted by ``PICK_LIFT_M`` for a pick to succeed."""
SAME_TIME_S: Final = 1e-9
"""Two simulated times closer than this, seconds, are the same moment (the clock is a sum of 2 ms
steps): camera placements that close replace the previous row (:mod:`telecam.sim.attempt`), and a
hold that long short of ``PICK_HOLD_S`` is the whole hold (:mod:`telecam.sim.grasp`)."""

# -- gripper workspace (the tool centre point's reachable box) -----------------------------------------
WORKSPACE_LOW: Final = (-0.35, -0.45, TABLE_TOP_Z + FINGER_TIP_BELOW_TCP + 0.002)
WORKSPACE_HIGH: Final = (0.35, 0.45, TABLE_TOP_Z + 0.45)

# -- manipulation state ------------------------------------------------------------------------------
HISTORY_SECONDS: Final = 2.0
"""Span of gripper motion in the manipulation state, seconds (paper Sec. 3.2.1)."""
HISTORY_RATE_HZ: Final = 10.0
"""Sampling rate of the gripper history, Hz; the state holds ``HISTORY_LEN`` rows."""
HISTORY_LEN: Final = round(HISTORY_SECONDS * HISTORY_RATE_HZ) + 1

# -- measures ---------------------------------------------------------------------------------------
SUCCESS_IOU: Final = 0.3
"""A placement succeeds when its IoU with the target area is above this (paper Sec. 4.1)."""
PLACED_HEIGHT_TOLERANCE: Final = 0.01
"""A cube counts as placed when its bottom rests within this (metres) of the target's level."""

# -- camera (Intel RealSense D435 colour stream at the paper's video size) -----------------------------
DEFAULT_WIDTH: Final = 1280
DEFAULT_HEIGHT: Final = 720
FOVY_DEG: Final = 42.0
"""Vertical field of view, degrees."""
CAMERA_ZNEAR_M: Final = 0.05
"""Near clipping distance, metres."""
CAMERA_ZFAR_M: Final = 10.0
"""Far clipping distance, metres."""
MAX_RENDER_SIZE: Final = (1920, 1080)
"""Largest frame the scene's offscreen buffer is built for by default (width, height)."""

# -- colours (RGBA) ---------------------------------------------------------------------------------
RED: Final = (0.80, 0.10, 0.08, 1.0)
WOOD: Final = ((0.78, 0.62, 0.42, 1.0), (0.66, 0.50, 0.32, 1.0))
"""Two shades of wood, alternating over the wooden cubes so that stacked ones stay apart."""
TABLE_COLOUR: Final = (0.42, 0.44, 0.48, 1.0)
MARK_COLOUR: Final = (0.05, 0.05, 0.05, 1.0)
GRIPPER_COLOUR: Final = (0.15, 0.15, 0.17, 1.0)
PAD_COLOUR: Final = (0.05, 0.05, 0.05, 1.0)
LIGHT_DIRECTION: Final = (-0.45, -0.3, -0.85)
"""Direction of the one (directional) light, world frame; it comes from the camera's side."""
AMBIENT: Final = (0.38, 0.38, 0.38)
DIFFUSE: Final = (0.62, 0.62, 0.62)
MARK_HALF_LENGTH: Final = 0.03
"""Half length of each bar of the X marking a place target, metres."""
MARK_HALF_WIDTH: Final = 0.003
