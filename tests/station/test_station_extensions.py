"""The station's extension point: a part adds its routes, runs beside the station, closes with it."""

from __future__ import annotations

import asyncio
from typing import Any

import httpx
from fastapi import FastAPI

from telecam.geometry import Viewpoint
from telecam.station.app import create_app
from telecam.station.config import StationConfig
from telecam.station.extensions import Extension
from telecam.station.service import Station
from tests.station.station_helpers import FixedPredictor


class Part:
    """The smallest extension: one route, no sessions of its own."""

    registry = None

    def __init__(self) -> None:
        self.closed = 0

    def add_routes(self, app: FastAPI) -> None:
        @app.get("/part")
        async def part() -> dict[str, Any]:
            return {"ok": True}

    def close(self) -> None:
        self.closed += 1


def test_a_part_adds_its_routes_and_closes_with_the_station(tmp_path) -> None:
    station = Station(StationConfig(db=tmp_path / "s.db", train=False),
                      FixedPredictor([(Viewpoint.from_degrees(40.0, 70.0), 0.9)]), 0, fixed_model=True)  # fmt: skip
    part = Part()
    assert isinstance(part, Extension)
    app = create_app(station, extensions=[part, part])  # given twice, joined once
    assert station.extensions == [part] and station.registries() == [station.registry]

    async def get(path: str) -> Any:  # the app without its lifespan: the station is not started
        transport = httpx.ASGITransport(app=app)
        async with httpx.AsyncClient(transport=transport, base_url="http://127.0.0.1:8000") as client:
            return (await client.get(path)).json()

    assert asyncio.run(get("/part")) == {"ok": True}
    assert asyncio.run(get("/api/health"))["status"] == "ok"  # the station's own routes are still there
    station.stop()
    assert part.closed == 1
