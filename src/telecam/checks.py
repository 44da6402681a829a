"""The checks a config dataclass makes of its fields, written once (a boolean is never an integer).

Each raises :class:`~telecam.errors.ConfigError` with one line that names the field (``what``:
its place and name, e.g. ``"station: port"``) and the valid range, and returns the value in its
canonical type.

>>> check_int("station: port", 8000, 0, 65535)
8000
>>> check_int("station: seed", True, 0)
Traceback (most recent call last):
...
telecam.errors.ConfigError: station: seed must be an integer >= 0, got True
>>> check_number("station: fps", 30, 1.0, 120.0)
30.0
"""

from __future__ import annotations

import math
from typing import Any

from telecam.errors import ConfigError

__all__ = ["check_flag", "check_int", "check_number", "is_int"]


def is_int(value: Any) -> bool:
    """Whether ``value`` is an integer (and not a boolean)."""
    return isinstance(value, int) and not isinstance(value, bool)


def check_int(what: str, value: Any, lo: int, hi: int | None = None) -> int:
    """``value`` if it is an integer in ``[lo, hi]`` (``hi`` ``None``: no upper bound)."""
    if not is_int(value) or value < lo or (hi is not None and value > hi):
        valid = f"an integer >= {lo}" if hi is None else f"an integer in [{lo}, {hi}]"
        raise ConfigError(f"{what} must be {valid}, got {value!r}")
    return int(value)


def check_number(what: str, value: Any, lo: float, hi: float) -> float:
    """``value`` as a float if it is a finite number (not a boolean) in ``[lo, hi]``."""
    if (
        isinstance(value, bool)
        or not isinstance(value, int | float)
        or not math.isfinite(value)
        or not lo <= value <= hi
    ):
        raise ConfigError(f"{what} must be a number in [{lo:g}, {hi:g}], got {value!r}")
    return float(value)


def check_flag(what: str, value: Any) -> bool:
    """``value`` if it is ``True`` or ``False``."""
    if not isinstance(value, bool):
        raise ConfigError(f"{what} must be true or false, got {value!r}")
    return value
