"""telecam-sequence v1: the interchange format, its validation and its stores."""

from telecam.data.jsonl import ReadResult, dumps, iter_sequences, read_sequences, write_sequences
from telecam.data.record import FORMAT, SOURCES, TASKS, VERSION, ControlSequence, Gripper, Target
from telecam.data.state import ManipulationState, record_attempt

__all__ = [
    "FORMAT",
    "SOURCES",
    "TASKS",
    "VERSION",
    "ControlSequence",
    "Gripper",
    "ManipulationState",
    "ReadResult",
    "Target",
    "dumps",
    "iter_sequences",
    "read_sequences",
    "record_attempt",
    "write_sequences",
]
