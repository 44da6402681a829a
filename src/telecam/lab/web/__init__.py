"""The studies with people in the browser (``telecam serve --study study1|study2``): an extension
of the station (:mod:`telecam.station.extensions`) that serves ``/study``.

- :mod:`~telecam.lab.web.config`: the study's settings (:class:`StudyConfig`);
- :mod:`~telecam.lab.web.desk`: where each participant is in their plan (:class:`StudyDesk`);
- :mod:`~telecam.lab.web.trial`: a participant's trial run in a station session;
- :mod:`~telecam.lab.web.requests`: the page's requests, validated; :mod:`~telecam.lab.web.pages`:
  what the page is told;
- :mod:`~telecam.lab.web.routes`: the HTTP and websocket routes (:class:`StudyExtension`), and
  ``static/``, the page.

The names below are imported on first use (the server stack is heavy).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from telecam._lazy import lazy_exports

if TYPE_CHECKING:
    from telecam.lab.web.config import StudyConfig, study_url
    from telecam.lab.web.desk import StudyDesk, check_study
    from telecam.lab.web.routes import StudyExtension

_WHERE = {
    "StudyConfig": "config",
    "study_url": "config",
    "StudyDesk": "desk",
    "check_study": "desk",
    "StudyExtension": "routes",
}

__all__ = ["StudyConfig", "StudyDesk", "StudyExtension", "check_study", "study_url"]

__getattr__, __dir__ = lazy_exports(__name__, _WHERE)
