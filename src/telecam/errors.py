"""The one root exception of telecam and its families.

Every error a user can cause (bad data, a bad option, a bad command) is a
:class:`TelecamError`; the CLI prints its message on one line and exits with
code 2. Messages name the place (file:line, field) and the reason, and list the
valid choices where there are any.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = [
    "CommandError",
    "ConfigError",
    "DataError",
    "RobotError",
    "TelecamError",
    "UnknownChoiceError",
]


class TelecamError(Exception):
    """Root of every error telecam raises on purpose."""


class ConfigError(TelecamError, ValueError):
    """A configuration value is out of range or inconsistent."""


class UnknownChoiceError(ConfigError):
    """A name is not one of the valid choices.

    >>> str(UnknownChoiceError("variant", "foo", ["a", "b"]))
    "unknown variant 'foo'; choose one of: a, b"
    """

    def __init__(self, what: str, value: object, choices: Iterable[str]) -> None:
        self.what = what
        self.value = value
        self.choices = sorted(choices)
        super().__init__(f"unknown {what} {value!r}; choose one of: {', '.join(self.choices)}")


class DataError(TelecamError, ValueError):
    """A telecam-sequence record (or a file of them) is invalid.

    ``where`` is ``file:line`` (or any other place name), ``field`` the dotted
    path of the offending field.
    """

    def __init__(self, reason: str, *, where: str = "", field: str = "") -> None:
        self.reason = reason
        self.where = where
        self.field = field
        parts = [p for p in (where, field) if p]
        prefix = ": ".join(parts)
        super().__init__(f"{prefix}: {reason}" if prefix else reason)

    def at(self, where: str) -> DataError:
        """The same error, located at ``where`` (e.g. ``file.jsonl:12``)."""
        return DataError(self.reason, where=where, field=self.field)


class CommandError(TelecamError, ValueError):
    """A control command (gripper or camera) is malformed or not finite."""


class RobotError(TelecamError, RuntimeError):
    """The robots or their camera cannot do what was asked: a connection that failed or was lost,
    a protective or emergency stop, a video device that stopped (:mod:`telecam.robots`)."""
