"""Fixtures of the simulator's tests: small frames keep them fast."""

from __future__ import annotations

from collections.abc import Callable, Iterator

import pytest

from telecam.sim import Workplace

SMALL = (160, 90)


@pytest.fixture
def make_workplace() -> Iterator[Callable[..., Workplace]]:
    """``make_workplace(task)``: a workplace with a small offscreen buffer, closed after the test."""
    made: list[Workplace] = []

    def make(task: str = "top-place", **kwargs: object) -> Workplace:
        wp = Workplace(task, width=SMALL[0], height=SMALL[1], **kwargs)  # type: ignore[arg-type]
        made.append(wp)
        return wp

    yield make
    for wp in made:
        wp.close()
