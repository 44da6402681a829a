"""The gripper's last seconds before a view request: a smooth path sampled at an irregular rate.

The path is a cubic Hermite curve from ``p_now - displacement`` to ``p_now`` over
``duration_s`` seconds. It never starts at rest (the gripper is already moving when the window
opens) and ends at ``end_speed`` times the mean speed (0: the gripper has stopped at the request,
as in the paper's alternating control; > 0: it is still moving).
"""

from __future__ import annotations

import numpy as np

from telecam.geometry.rotations import quat_from_yaw

__all__ = ["gripper_history", "sample_times"]

JITTER = (0.6, 1.4)
"""Each sampling interval is the nominal period times a factor drawn uniformly in this range."""
TABLE_CLEARANCE_M = 0.01
"""The gripper stays at least this far above the target's centre."""


def sample_times(rng: np.random.Generator, hz: float, duration_s: float) -> np.ndarray:
    """Irregular sample times in ``[-duration_s, 0]``, oldest first, shape ``(H,)``, seconds.

    The newest sample falls up to one period before the request (t = 0); intervals are
    ``U(0.6, 1.4) / hz`` seconds, and about one interval in 20 is a dropped sample (doubled).
    """
    period = 1.0 / hz
    t = -float(rng.uniform(0.0, period))
    out = []
    while t >= -duration_s:
        out.append(t)
        step = period * float(rng.uniform(*JITTER))
        if rng.random() < 0.05:
            step *= 2.0
        t -= step
    return np.asarray(out[::-1], dtype=np.float64)


def gripper_history(
    rng: np.random.Generator,
    p_now: np.ndarray,
    yaw_now: float,
    displacement: np.ndarray,
    *,
    hz: float,
    duration_s: float,
    end_speed: float,
    yaw_turn: float,
    floor_z: float,
) -> np.ndarray:
    """History rows ``[t, x, y, z, qw, qx, qy, qz]``, shape ``(H, 8)``, oldest first, ``t <= 0``.

    ``p_now`` (shape ``(3,)``, metres) is the pose at the request, ``displacement`` (``(3,)``,
    metres) how far the gripper travelled over the window, ``yaw_turn`` (radians) how far it
    turned about z to reach ``yaw_now``; ``floor_z`` the lowest height it may take (metres).
    """
    t = sample_times(rng, hz, duration_s)
    if t.size == 0:
        return np.zeros((0, 8))
    mean_v = displacement / duration_s
    dist = float(np.linalg.norm(displacement))
    lateral = np.cross(displacement, [0.0, 0.0, 1.0])
    lat_n = float(np.linalg.norm(lateral))
    lateral = lateral / lat_n if lat_n > 1e-9 else np.array([1.0, 0.0, 0.0])
    m0 = mean_v * float(rng.uniform(0.6, 1.4)) + lateral * (dist / duration_s) * float(rng.normal(0.0, 0.3))
    m1 = mean_v * end_speed
    p0 = p_now - displacement
    s = (t + duration_s) / duration_s
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    pos = h00[:, None] * p0 + h10[:, None] * (m0 * duration_s) + h01[:, None] * p_now + h11[:, None] * (m1 * duration_s)
    pos[:, 2] = np.maximum(pos[:, 2], floor_z + TABLE_CLEARANCE_M)
    ease = s * s * (3 - 2 * s)
    yaw = yaw_now + yaw_turn * (1.0 - ease)
    return np.concatenate([t[:, None], pos, quat_from_yaw(yaw)], axis=1)
