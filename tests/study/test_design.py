from __future__ import annotations

import itertools

import pytest

from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry.spherical import Viewpoint
from telecam.study.design import TrialSpec, latin_square, make_design


@pytest.mark.parametrize("k", [1, 2, 3, 4, 5, 6])
def test_latin_square_is_balanced(k: int) -> None:
    rows = latin_square(k)
    assert len(rows) == (2 * k if k % 2 and k > 1 else k)
    for row in rows:  # every row is an order of all conditions
        assert sorted(row) == list(range(k))
    for pos in range(k):  # every condition in every position equally often
        column = [row[pos] for row in rows]
        assert all(column.count(c) == len(rows) // k for c in range(k))
    # carry-over: every ordered pair of different conditions follows equally often
    follows = [(r[i], r[i + 1]) for r in rows for i in range(k - 1)]
    counts = {pair: follows.count(pair) for pair in itertools.permutations(range(k), 2)}
    assert len(set(counts.values())) <= 1


def test_study1_defaults_match_the_paper() -> None:
    d = make_design("study1")
    assert d.modes == ("manual", "random", "dynamic", "auto")
    assert d.tasks == ("top-place", "side-place", "top-side-place")
    assert (d.trials, d.participants, d.trials_per_participant) == (2, 24, 24)
    orders = [d.order(i) for i in range(24)]
    assert all(sum(o[pos] == m for o in orders) == 6 for m in d.modes for pos in range(4))
    specs = d.trial_specs(3)
    assert [(s.task, s.repeat) for s in specs] == [(t, r) for t in d.tasks for r in (1, 2)]
    assert all(s.view is not None and s.layout_seed is None for s in specs)
    assert d.trial_specs(3) == specs  # the same initial views in every condition
    assert d.trial_specs(4) != specs
    # a participant's trials do not depend on how many participants there are
    assert make_design("study1", participants=5).trial_specs(3) == specs


def test_study2_defaults_match_the_paper() -> None:
    d = make_design("study2")
    assert (d.modes, d.tasks, d.trials, d.participants) == (("manual", "assist"), ("top-place",), 4, 18)
    assert {d.order(0), d.order(1)} == {("manual", "assist"), ("assist", "manual")}
    specs = d.trial_specs(0)
    assert len({s.layout_seed for s in specs}) == 4 and all(s.view is None for s in specs)


def test_design_validation() -> None:
    with pytest.raises(UnknownChoiceError):
        make_design("study3")
    with pytest.raises(UnknownChoiceError, match="camera mode"):
        make_design("study1", modes=("manual", "orbit"))
    with pytest.raises(ConfigError, match="distinct"):
        make_design("study1", modes=("auto", "auto"))
    with pytest.raises(ConfigError, match="participants must be an integer >= 1"):
        make_design("study1", participants=0)


@pytest.mark.parametrize(("change", "error"), [
    ({"task": "juggle"}, UnknownChoiceError), ({"repeat": 0}, ConfigError), ({"repeat": True}, ConfigError),
    ({"view": (50.0, 10.0)}, ConfigError), ({"layout_seed": -3}, ConfigError), ({"layout_seed": 1.5}, ConfigError),
])  # fmt: skip
def test_a_trial_spec_validates_itself(change, error) -> None:
    fields = {"task": "top-place", "repeat": 1, "view": Viewpoint.from_degrees(50.0, 10.0), "layout_seed": 7}
    TrialSpec(**fields)  # type: ignore[arg-type]
    with pytest.raises(error):
        TrialSpec(**{**fields, **change})  # type: ignore[arg-type]
