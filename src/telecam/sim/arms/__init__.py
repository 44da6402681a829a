"""The paper's robots: the UR16e carrying the gripper and the UR10e carrying the camera (Sec. 3.3).

Their published kinematics (:mod:`.ur`), where they stand (:mod:`.layout`), their MJCF (:mod:`.mjcf`),
the solvers' model (:mod:`.model`), the inverse kinematics with ``mink`` (:mod:`.ik`), the reachable
views (:mod:`.reach`), the physics of the ``"ur"`` workplace (:mod:`.rig`) and its figures
(:mod:`.bench`). Import the modules themselves: this package imports nothing (``mink`` is loaded only
by :mod:`.ik`), so that the floating workplace does not pay for the arms.
"""

__all__: list[str] = []
