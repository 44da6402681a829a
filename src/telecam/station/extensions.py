"""The station's extension point: parts served beside its own page and sessions.

A part (the studies with people, :class:`telecam.lab.web.desk.StudyDesk`, is one) is handed to
:func:`telecam.station.app.create_app` (``extensions=...``): it adds its routes to the app, and
the station then runs its sessions with its own (expired ones closed, listed in
``/api/stats``, closed when the station stops) and closes the part when it stops, after the
sessions and before the last records are written. The station imports no part: a part
imports the station.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

if TYPE_CHECKING:
    from fastapi import FastAPI

    from telecam.station.sessions import SessionRegistry

__all__ = ["Extension"]


@runtime_checkable
class Extension(Protocol):
    """What the station asks of a part: :attr:`registry`, its sessions (``None``: none),
    :meth:`add_routes` and :meth:`close`."""

    @property
    def registry(self) -> SessionRegistry | None:
        """The part's sessions, run beside the station's own."""
        ...

    def add_routes(self, app: FastAPI) -> None:
        """Add the part's routes to the station's ``app`` (before its ``/static`` files: a part
        may serve files under ``/static/`` too)."""
        ...

    def close(self) -> None:
        """The station stops: end the part's sessions and release what it holds."""
        ...
