"""The frozen operator families: valid, deterministic records that do what their docstring says."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from telecam.data import SOURCES, ManipulationState, read_sequences, write_sequences
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import DEFAULT_REGION, angle_between, directions_to_spherical, spherical_to_directions
from telecam.operators.frozen import FAMILIES, FROZEN_VERSION, generate, generate_one

N = 200
NAMES = sorted(FAMILIES)


@pytest.fixture(scope="module")
def records():
    return {name: generate(name, N, seed=11) for name in NAMES}


def _direction(theta_deg, phi_deg):
    return spherical_to_directions(np.radians(theta_deg), np.radians(phi_deg))


def _best(seq):
    return max(seq.meta["modes"], key=lambda m: m[2])


def _in_region(offsets, *, radius=True):
    theta, phi, r = directions_to_spherical(offsets)
    ok = DEFAULT_REGION.contains(theta, phi, tol=1e-5)
    return ok & (r >= 0.5 - 1e-5) & (r <= 0.7 + 1e-5) if radius else ok


def test_at_least_three_families_with_names_and_summaries():
    assert len(FAMILIES) >= 3
    for name, fam in FAMILIES.items():
        assert fam.name == name
        assert fam.summary and "\n" not in fam.summary
        with pytest.raises(dataclasses.FrozenInstanceError):
            fam.noise_deg = 0.0  # type: ignore[misc]


@pytest.mark.parametrize("name", NAMES)
def test_records_round_trip_through_the_format(tmp_path, name, records):
    path = tmp_path / f"{name}.jsonl"
    assert write_sequences(path, records[name]) == N
    back = read_sequences(path)
    assert not back.skipped
    assert [s.to_dict() for s in back.sequences] == [s.to_dict() for s in records[name]]


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_and_record_i_independent_of_n(name):
    a = [s.to_dict() for s in generate(name, 6, seed=3)]
    b = [s.to_dict() for s in generate(name, 6, seed=3)]
    assert a == b
    assert [s.to_dict() for s in generate(name, 2, seed=3)] == a[:2]
    assert generate_one(name, 3, 5).to_dict() == a[5]
    assert [s.to_dict() for s in generate(name, 6, seed=4)] != a
    assert len({s["id"] for s in a}) == 6


@pytest.mark.parametrize("name", NAMES)
def test_success_rate_is_the_stated_one(name, records):
    p = FAMILIES[name].success_rate
    rate = np.mean([s.success for s in records[name]])
    assert abs(rate - p) < 4 * np.sqrt(p * (1 - p) / N)


def test_one_family_succeeds_only_50_to_70_percent():
    assert any(0.5 <= f.success_rate <= 0.7 for f in FAMILIES.values())


@pytest.mark.parametrize("name", NAMES)
def test_meta_modes(name, records):
    fam = FAMILIES[name]
    for s in records[name]:
        assert s.meta["operator"] == name
        assert s.meta["family_version"] == FROZEN_VERSION
        modes = np.array(s.meta["modes"])
        assert modes.ndim == 2 and modes.shape[1] == 3
        assert abs(modes[:, 2].sum() - 1.0) < 1e-5
        assert np.all(modes[:, 2] > 0)
        assert np.all(np.diff(modes[:, 2]) <= 1e-9)  # most probable first
        assert np.all(_in_region(_direction(modes[:, 0], modes[:, 1]), radius=False))
        if s.success:  # the final view is the chosen mode plus the family's noise
            chosen = modes[s.meta["chosen"]]
            off = np.degrees(angle_between(_direction(chosen[0], chosen[1]), s.final_offset))
            assert off < 5 * fam.noise_deg


@pytest.mark.parametrize("name", NAMES)
def test_modes_are_a_function_of_the_recorded_state(tmp_path, name, records):
    """The rule sees only what the model sees: the state read back from the file gives the same modes."""
    path = tmp_path / "r.jsonl"
    write_sequences(path, records[name])
    rule = FAMILIES[name].rule
    for s in read_sequences(path).sequences:
        again = np.array([m.to_meta() for m in rule.modes(ManipulationState.of(s))])
        np.testing.assert_allclose(again, np.array(s.meta["modes"]), atol=0.01)  # micrometre rounding


@pytest.mark.parametrize("name", NAMES)
def test_ceiling_is_high_and_staying_put_is_worse(name, records):
    ok = [s for s in records[name] if s.success]
    ceiling = np.array([np.degrees(angle_between(_direction(*_best(s)[:2]), s.final_offset)) for s in ok])
    stay = np.array([np.degrees(angle_between(s.camera_offsets[0], s.final_offset)) for s in ok])
    assert 0.6 <= np.mean(ceiling <= 10.0) <= 0.97
    assert np.mean(stay <= 10.0) < 0.5
    assert stay.mean() > 2 * ceiling.mean()


@pytest.mark.parametrize("name", NAMES)
def test_trajectories_rows_rates_and_reach(name, records):
    lo, hi = FAMILIES[name].flight.hz
    for s in records[name]:
        rows = len(s.trajectory)
        assert 3 <= rows <= 300
        assert np.all(_in_region(s.camera_offsets))
        assert s.sources is not None and len(s.sources) == rows and set(s.sources) <= set(SOURCES)
        if 3 < rows < 300:  # not clipped: the effective rate is the nominal one
            rate, slack = (rows - 1) / s.duration, 0.5 / s.duration
            assert lo - slack <= rate <= hi + slack
        dt = np.diff(s.trajectory[:, 0])
        if rows > 8:
            assert dt.max() > 1.2 * dt.min()  # irregular


def test_row_counts_span_few_to_many(records):
    counts = [len(s.trajectory) for name in NAMES for s in records[name]]
    assert min(counts) <= 5
    assert max(counts) >= 250
    assert any("auto" in (s.sources or ()) for name in NAMES for s in records[name])


@pytest.mark.parametrize("name", NAMES)
def test_histories(name, records):
    fam = FAMILIES[name]
    lo, hi = fam.scene.history_hz
    for s in records[name]:
        h = s.history
        if len(h) == 0:
            continue
        assert h[0, 0] >= -2.0 - 1e-9 and h[-1, 0] <= 0.0
        if len(h) >= 10:
            rate = (len(h) - 1) / (h[-1, 0] - h[0, 0])
            assert 0.6 * lo <= rate <= 1.4 * hi  # nominal rate, jittered intervals, dropped samples
        start_speed = np.linalg.norm(h[1, 1:4] - h[0, 1:4]) / (h[1, 0] - h[0, 0])
        assert start_speed > 0.005  # never starts at rest
        if fam.scene.p_moving == 1.0:  # still moving at the request
            end_speed = np.linalg.norm(s.gripper.position - h[-1, 1:4]) / max(-h[-1, 0], 1e-3)
            assert end_speed > 0.002 or -h[-1, 0] < 1e-3


@pytest.mark.parametrize("name", NAMES)
def test_scenes(name, records):
    seqs = records[name]
    assert {s.task for s in seqs} == {"pick", "place"}
    for s in seqs:
        assert np.all(np.abs(s.target.position[:2]) <= 0.2)
        assert 0.02 <= s.target.position[2] <= 0.03
        assert s.target.symmetry == 4 if s.task == "pick" else s.target.symmetry in (1, 4)
        assert 0.0 <= s.gripper.opening <= 0.086
        assert s.gripper.position[2] > s.target.position[2]
    yaws = [s.target.quaternion for s in seqs]
    assert np.std([np.arctan2(q[3], q[0]) for q in yaws]) > 0.5  # targets at any yaw


def test_unknown_family_names_the_choices():
    with pytest.raises(UnknownChoiceError) as e:
        generate("nope", 1, 0)
    assert str(e.value) == f"unknown operator family 'nope'; choose one of: {', '.join(NAMES)}"


@pytest.mark.parametrize(("n", "seed"), [(-1, 0), (1.5, 0), (True, 0), (1, -3), (1, "x")])
def test_bad_n_or_seed(n, seed):
    with pytest.raises(ConfigError) as e:
        generate(NAMES[0], n, seed)
    message = str(e.value)
    assert "\n" not in message
    assert repr(n if not isinstance(n, int) or isinstance(n, bool) or n < 0 else seed) in message


def test_zero_records():
    assert generate(NAMES[0], 0, 0) == []
