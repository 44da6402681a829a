"""Fixtures of the study page's browser tests: the station's Chromium."""

from tests.station.conftest import browser

__all__ = ["browser"]
