"""Shared fixtures: a few hundred sequences of every shipped style, generated once."""

from __future__ import annotations

import pytest

from telecam.data.record import ControlSequence
from telecam.operators import STYLES, generate

N_PER_STYLE = 300


@pytest.fixture(scope="session")
def sequences() -> dict[str, list[ControlSequence]]:
    return {name: generate(N_PER_STYLE, seed=11, style=name) for name in STYLES}


@pytest.fixture(scope="session")
def all_sequences(sequences: dict[str, list[ControlSequence]]) -> list[ControlSequence]:
    return [s for seqs in sequences.values() for s in seqs]
