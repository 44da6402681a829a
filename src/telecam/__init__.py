"""telecam: a camera that places itself.

A viewpoint prediction model scores candidate viewpoints around the target
object given the manipulation state, trained contrastively from the camera
trajectories operators flew (Jia et al., "Learning Autonomous Viewpoint
Adjustment from Human Demonstrations for Telemanipulation").

Importing :mod:`telecam` registers the Gymnasium environment
``telecam/PickPlace-v0`` (nothing is built until it is made).
"""

from telecam.data import ControlSequence, ManipulationState, read_sequences, write_sequences
from telecam.errors import ConfigError, DataError, TelecamError, UnknownChoiceError
from telecam.geometry import DEFAULT_REGION, CandidateSet, FeasibleRegion, Viewpoint

__all__ = [
    "DEFAULT_REGION",
    "CandidateSet",
    "ConfigError",
    "ControlSequence",
    "DataError",
    "FeasibleRegion",
    "ManipulationState",
    "TelecamError",
    "UnknownChoiceError",
    "Viewpoint",
    "read_sequences",
    "write_sequences",
]
__version__ = "0.1.0"


def _register_environments() -> None:
    """Register ``telecam/PickPlace-v0`` once (the entry point is a string: nothing is imported)."""
    import gymnasium

    if "telecam/PickPlace-v0" not in gymnasium.registry:
        gymnasium.register(id="telecam/PickPlace-v0", entry_point="telecam.sim.env:PickPlaceEnv")


_register_environments()
