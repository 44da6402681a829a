from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.study.simulated.styles import ARCHETYPES, ParticipantStyle, draw_participants, get_archetype


def test_draw_is_seeded_and_balanced() -> None:
    a = draw_participants(10, np.random.default_rng(3))
    b = draw_participants(10, np.random.default_rng(3))
    c = draw_participants(10, np.random.default_rng(4))
    assert a == b
    assert a != c
    assert [p.id for p in a] == [f"P{i:02d}" for i in range(1, 11)]
    kinds = [p.style.name.split("-")[0] for p in a]
    assert sorted(set(kinds)) == sorted(ARCHETYPES)
    assert all(kinds.count(k) == 2 for k in ARCHETYPES)


def test_drawn_styles_stay_valid_and_differ_from_their_archetype() -> None:
    people = draw_participants(25, np.random.default_rng(0))
    for p in people:
        base = ARCHETYPES[p.style.name.split("-")[0]]
        assert 0.0 <= p.style.trust <= 1.0
        assert abs(p.style.patience_views - base.patience_views) <= 1
        assert p.style.skill != base.skill
    # the jitter is log-normal with spread JITTER: the drawn skills scatter around their archetypes
    ratios = [p.style.skill / ARCHETYPES[p.style.name.split("-")[0]].skill for p in people]
    assert 0.85 < float(np.exp(np.mean(np.log(ratios)))) < 1.15


def test_style_validation() -> None:
    with pytest.raises(ConfigError, match="skill must be in"):
        ParticipantStyle("x", skill=10.0)
    with pytest.raises(ConfigError, match="trust must be a finite number"):
        ParticipantStyle("x", trust=float("nan"))
    with pytest.raises(ConfigError, match="plain word"):
        ParticipantStyle("two words")
    with pytest.raises(ConfigError, match="need an integer >= 1"):
        draw_participants(0, np.random.default_rng(0))
    with pytest.raises(UnknownChoiceError, match="choose one of"):
        get_archetype("hero")


def test_operator_style_carries_the_view_habits() -> None:
    s = dataclasses.replace(ARCHETYPES["skeptic"], name="skeptic-03")
    op = s.operator_style()
    assert (op.handedness, op.elevation_offset_deg, op.noise_deg) == (
        s.handedness,
        s.elevation_offset_deg,
        s.view_noise_deg,
    )
    assert not dataclasses.replace(s, trust=0.05).uses_assist
