"""The study mode's routes: a :class:`StudyExtension` of the station (``telecam serve --study``).

- ``GET /study`` (``?participant=ID``): the study page (``static/study.html``, beside this
  module); without an ID it asks the experimenter for one; ``GET /static/study.js`` and
  ``/static/study.css``, its script and style (the station's own ``/static`` serves the rest);
- ``POST /study/api/begin`` ``{"participant"}``: start or resume the participant's plan; their state;
- ``GET /study/api/state?participant=ID``: their state;
- ``GET /study/api/participants``: every participant of the study and how far they got (the
  experimenter's overview on the page that asks for an ID), with the study's ``names`` of the
  camera modes (``Rand-Cam``);
- ``POST /study/api/submit`` ``{"participant", "step", "answers" | "ranking"}``: finish the current step;
- websocket ``/study/ws?participant=ID&step=N``: the teleoperation of tutorial or trial step ``N``
  (the station's protocol, :mod:`telecam.station.protocol`), which starts that step's trial.

Bodies are validated by :mod:`telecam.lab.web.requests`. A refusal is HTTP 400 with
``{"error": reason}`` (``"field"`` too when an answer is the cause), nothing stored; a POST that
is not JSON from this station's own origin is HTTP 403 (no other site's page can submit); acting on a
step that is not the current one is HTTP 409 with ``{"error", "state"}``; a write the database
refused (a full disk) is HTTP 503 with ``{"error", "kept", "state"}`` (``kept``: it is retried,
and the step completes once it is stored); a websocket for a step
that is not current gets an ``error`` message and is closed with :data:`CLOSE_STEP_GONE` (the
page does not reconnect). Every route sits behind the station's
:class:`~telecam.station.auth.AccessMiddleware`, like the others.
"""

from __future__ import annotations

import asyncio
import json
from collections.abc import Awaitable, Callable
from pathlib import Path
from typing import Any
from urllib.parse import urlsplit

from fastapi import FastAPI, Request, WebSocket
from fastapi.responses import FileResponse, JSONResponse

from telecam.camera.settings import MODE_NAMES
from telecam.errors import DataError, TelecamError
from telecam.lab.web.config import StudyConfig
from telecam.lab.web.desk import NotSavedYet, StepConflict, StudyDesk
from telecam.lab.web.requests import MAX_BODY_BYTES, MAX_STEP, parse_begin, parse_participant_id, parse_submit
from telecam.station.app import serve_session
from telecam.station.outbound import Error
from telecam.station.protocol import ProtocolError
from telecam.station.service import Station
from telecam.station.sessions import SessionRegistry

__all__ = ["CLOSE_STEP_GONE", "STUDY_FILES", "Forbidden", "StudyExtension", "add_study_routes"]

STATIC = Path(__file__).with_name("static")
STUDY_FILES = ("study.js", "study.css")
"""The study page's own files, served under ``/static/`` beside the station's."""
CLOSE_STEP_GONE = 4410
"""Websocket close code: the step asked for is not (or no longer) the participant's current one."""


def _refusal(e: TelecamError) -> JSONResponse:
    if isinstance(e, StepConflict):
        return JSONResponse({"error": str(e), "state": e.state.dump()}, status_code=409)
    if isinstance(e, NotSavedYet):
        state = None if e.state is None else e.state.dump()
        return JSONResponse({"error": str(e), "kept": e.kept, "state": state}, status_code=503)
    body: dict[str, Any] = {"error": str(e)}
    if isinstance(e, DataError) and e.field:
        body["field"] = e.field
    return JSONResponse(body, status_code=403 if isinstance(e, Forbidden) else 400)


class Forbidden(TelecamError):
    """A request another site's page could have sent (a cross-site form or script): HTTP 403."""


async def _body(request: Request) -> bytes:
    """The body of a JSON request from this station's own page, refused beyond :data:`MAX_BODY_BYTES`
    before it is all read. Only ``application/json`` is taken (another site's page cannot send it
    without the browser asking first, which this station never allows) and an ``Origin``, when
    sent, must be this station's, as for the websocket."""
    if request.headers.get("content-type", "").split(";")[0].strip().lower() != "application/json":
        raise Forbidden("expected a JSON body (content-type: application/json)")
    origin = request.headers.get("origin")
    if origin is not None and urlsplit(origin).netloc.lower() != request.headers.get("host", "").lower():
        raise Forbidden(f"a request from origin {origin!r}, not this station's")
    length = request.headers.get("content-length", "")
    if length.isdigit() and int(length) > MAX_BODY_BYTES:
        raise ProtocolError(f"body longer than {MAX_BODY_BYTES} bytes")
    data = bytearray()
    async for chunk in request.stream():
        data += chunk
        if len(data) > MAX_BODY_BYTES:
            raise ProtocolError(f"body longer than {MAX_BODY_BYTES} bytes")
    return bytes(data)


def _step_of(value: str | None) -> int:
    if value is None or not value.isdigit() or int(value) > MAX_STEP:
        raise ProtocolError(f"step: expected an integer in [0, {MAX_STEP}], got {value!r}")
    return int(value)


def _file(path: Path) -> Callable[[], Awaitable[FileResponse]]:
    async def get() -> FileResponse:
        return FileResponse(path)

    return get


def add_study_routes(app: FastAPI, station: Station, desk: StudyDesk) -> None:
    """Add the routes of the module docstring to ``station``'s ``app``."""

    @app.get("/study", include_in_schema=False)
    async def study_page() -> FileResponse:
        return FileResponse(STATIC / "study.html", headers={"cache-control": "no-store"})

    for name in STUDY_FILES:
        app.add_api_route(f"/static/{name}", _file(STATIC / name), include_in_schema=False)

    @app.post("/study/api/begin")
    async def begin(request: Request) -> JSONResponse:
        try:
            req = parse_begin(await _body(request))
            return JSONResponse((await asyncio.to_thread(desk.begin, req.participant)).dump())
        except TelecamError as e:
            return _refusal(e)

    @app.get("/study/api/state")
    async def state(participant: str | None = None) -> JSONResponse:
        try:
            return JSONResponse((await asyncio.to_thread(desk.state, parse_participant_id(participant))).dump())
        except TelecamError as e:
            return _refusal(e)

    @app.get("/study/api/participants")
    async def participants() -> JSONResponse:
        rows = await asyncio.to_thread(desk.participants)
        return JSONResponse({"design": desk.study.design, "names": MODE_NAMES, "participants": rows})

    @app.post("/study/api/submit")
    async def submit(request: Request) -> JSONResponse:
        try:
            return JSONResponse((await asyncio.to_thread(desk.submit, parse_submit(await _body(request)))).dump())
        except TelecamError as e:
            return _refusal(e)

    @app.websocket("/study/ws")
    async def study_socket(ws: WebSocket) -> None:
        await ws.accept()
        try:
            participant = parse_participant_id(ws.query_params.get("participant"))
            step = _step_of(ws.query_params.get("step"))
            handle, resumed = await asyncio.to_thread(desk.open_step, participant, step)
        except TelecamError as e:
            await ws.send_text(json.dumps(Error(message=str(e)).dump()))
            await ws.close(CLOSE_STEP_GONE)
            return
        await serve_session(station, ws, desk.registry, handle, resumed, desk.hello(handle))


class StudyExtension:
    """The study ``study`` served by ``station`` (an :class:`~telecam.station.extensions.Extension`:
    give it to :func:`telecam.station.app.create_app`); :attr:`desk` runs it."""

    def __init__(self, study: StudyConfig, station: Station) -> None:
        self.station = station
        self.desk = StudyDesk(study, station)

    @property
    def registry(self) -> SessionRegistry:
        return self.desk.registry

    def add_routes(self, app: FastAPI) -> None:
        add_study_routes(app, self.station, self.desk)

    def close(self) -> None:
        self.desk.close()
