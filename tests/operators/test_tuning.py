"""The tuning families (telecam.operators.tuning): records valid in the format, determinism,
the feasible region, meta, success rates, sampling and the wiring into the catalogue and CLI."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from telecam.cli import main
from telecam.data import ManipulationState, read_sequences, write_sequences
from telecam.data.record import ControlSequence, Gripper, Target
from telecam.errors import ConfigError, UnknownChoiceError
from telecam.geometry import (
    DEFAULT_REGION,
    angle_between,
    directions_to_spherical,
    quat_from_yaw,
    spherical_to_directions,
)
from telecam.operators import catalogue
from telecam.operators.tuning import FAMILIES, TUNING_VERSION, Family, generate, generate_one, modes_of
from telecam.operators.tuning.rules import DEPOT_XY, courier, finish, halves, two_stage, wrist

NAMES = list(FAMILIES)
N = 300
FAILURES = {"early", "sloppy", "lost", "hesitant"}


@pytest.fixture(scope="module")
def records() -> dict[str, list[ControlSequence]]:
    return {name: generate(name, N, seed=5) for name in NAMES}


def _mode_dirs(seq: ControlSequence) -> np.ndarray:
    m = np.array(seq.meta["modes"], dtype=np.float64)
    return spherical_to_directions(np.radians(m[:, 0]), np.radians(m[:, 1]))


def _angles_deg(seq: ControlSequence) -> np.ndarray:
    """Angles (degrees) from every trajectory row to every mode, shape (K + 1, M)."""
    return np.degrees(angle_between(seq.camera_offsets[:, None, :], _mode_dirs(seq)[None, :, :]))


def test_four_families_with_names_summaries_and_version():
    assert len(FAMILIES) == 4 and TUNING_VERSION == 1
    for name, fam in FAMILIES.items():
        assert isinstance(fam, Family) and fam.name == name
        assert fam.summary and "\n" not in fam.summary
        with pytest.raises(dataclasses.FrozenInstanceError):
            fam.name = "other"  # type: ignore[misc]
    from telecam.operators.frozen import FAMILIES as FROZEN
    from telecam.operators.style import STYLES

    assert not set(FAMILIES) & (set(STYLES) | set(FROZEN))


@pytest.mark.parametrize("name", NAMES)
def test_records_round_trip_through_the_format(tmp_path, name, records):
    path = tmp_path / f"{name}.jsonl"
    assert write_sequences(path, records[name]) == N
    back = read_sequences(path).sequences
    assert [s.to_dict() for s in back] == [s.to_dict() for s in records[name]]
    assert len({s.id for s in back}) == N


@pytest.mark.parametrize("name", NAMES)
def test_deterministic_per_seed_and_index(name):
    one = generate_one(name, 7, 5).to_dict()
    assert one == generate(name, 8, 7)[5].to_dict() == generate_one(name, seed=7, index=5).to_dict()
    assert generate_one(name, 8, 5).to_dict() != one
    assert generate_one(name, 7, 6).to_dict() != one


@pytest.mark.parametrize("name", NAMES)
def test_every_view_lies_in_the_feasible_region(name, records):
    reg = DEFAULT_REGION
    for seq in records[name]:
        theta, phi, r = directions_to_spherical(seq.camera_offsets)
        assert DEFAULT_REGION.contains(theta, phi).all(), seq.id
        assert np.all(np.abs(r - reg.radius) <= reg.radius_tolerance), seq.id
        m = np.array(seq.meta["modes"])
        assert DEFAULT_REGION.contains(np.radians(m[:, 0]), np.radians(m[:, 1])).all(), seq.id


@pytest.mark.parametrize("name", NAMES)
def test_meta(name, records):
    for seq in records[name]:
        meta = seq.meta
        assert {"operator", "family_version", "modes", "chosen", "outcome"} <= set(meta)
        assert meta["operator"] == name and meta["family_version"] == FAMILIES[name].version
        modes = meta["modes"]
        assert modes and all(len(m) == 3 for m in modes)
        probs = [m[2] for m in modes]
        assert all(0.0 < p <= 1.0 for p in probs) and abs(sum(probs) - 1.0) < 1e-3
        assert probs == sorted(probs, reverse=True)
        assert isinstance(meta["chosen"], int) and 0 <= meta["chosen"] < len(modes)
        assert (meta["outcome"] == "reached") == seq.success
        assert seq.success or meta["outcome"] in FAILURES
        assert seq.sources is not None and set(seq.sources) <= {"auto", "manual"}


@pytest.mark.parametrize("name", NAMES)
def test_modes_are_a_function_of_the_recorded_state(tmp_path, name, records):
    path = tmp_path / "r.jsonl"
    write_sequences(path, records[name][:100])
    for seq in read_sequences(path).sequences:
        assert [list(m) for m in modes_of(seq)] == seq.meta["modes"], seq.id


@pytest.mark.parametrize("name", NAMES)
def test_successes_end_at_the_chosen_mode_plus_noise(name, records):
    errs = [_angles_deg(s)[-1, s.meta["chosen"]] for s in records[name] if s.success]
    noise = FAMILIES[name].noise_deg
    assert 3.0 <= noise <= 5.0
    assert 0.8 * noise <= float(np.mean(errs)) <= 1.6 * noise
    assert np.percentile(errs, 95) < 3.5 * noise


@pytest.mark.parametrize("name", NAMES)
def test_failures_pass_no_mode(name, records):
    fails = [s for s in records[name] if not s.success]
    assert fails
    for seq in fails:
        ang = _angles_deg(seq)
        assert ang.min() >= 10.0 - 1e-6 and ang[-1].min() >= 15.0 - 1e-6, seq.id


@pytest.mark.parametrize("name", NAMES)
def test_success_rate_is_the_stated_one(name, records):
    p = FAMILIES[name].success_rate
    rate = np.mean([s.success for s in records[name]])
    assert abs(rate - p) <= 3.0 * np.sqrt(p * (1 - p) / N) + 0.01


def test_success_rates_span_50_to_95_percent():
    rates = sorted(f.success_rate for f in FAMILIES.values())
    assert 0.5 <= rates[0] <= 0.65 and 0.85 <= rates[-1] <= 0.95


def test_trajectories_are_irregular_and_span_few_to_many_rows(records):
    seqs = [s for v in records.values() for s in v]
    rows = [len(s.trajectory) for s in seqs]
    assert min(rows) >= 3 and max(rows) <= 300
    assert min(rows) <= 5 and max(rows) >= 280
    cv, rates = [], []
    for s in seqs:
        dt = np.diff(s.trajectory[:, 0])
        assert np.all(dt > 0)
        if len(dt) >= 8:
            cv.append(np.std(dt) / np.mean(dt))
            rates.append(1.0 / np.median(dt))
    assert np.median(cv) > 0.1
    assert np.percentile(rates, 5) < 20.0 and np.percentile(rates, 95) > 70.0


def test_histories_irregular_often_moving_at_the_start(records):
    seqs = [s for v in records.values() for s in v]
    empty = sum(len(s.history) == 0 for s in seqs)
    assert 0 < empty < 0.15 * len(seqs)
    moving = 0
    for s in seqs:
        h = s.history
        if len(h) < 4:
            continue
        assert h[-1, 0] <= 0.0 and np.all(np.diff(h[:, 0]) > 0)
        first = h[h[:, 0] <= h[0, 0] + 0.3]
        if len(first) >= 2 and first[-1, 0] - first[0, 0] > 0.1:
            v = np.linalg.norm(first[-1, 1:4] - first[0, 1:4]) / (first[-1, 0] - first[0, 0])
            moving += v > 0.01
    assert moving > 0.4 * len(seqs)


def test_scenes(records):
    seqs = [s for v in records.values() for s in v]
    picks = [s for s in seqs if s.task == "pick"]
    places = [s for s in seqs if s.task == "place"]
    assert len(picks) > 0.4 * len(seqs) and len(places) > 0.25 * len(seqs)
    assert all(s.target.symmetry == 4 for s in picks)
    assert {s.target.symmetry for s in places} == {1, 4}
    h = np.array([s.gripper.position[2] - s.target.position[2] for s in seqs])
    assert h.min() >= 0.02 - 1e-6 and h.max() <= 0.25 + 1e-6 and h.min() < 0.04 and h.max() > 0.22
    theta, phi, _ = directions_to_spherical(np.array([s.camera_offsets[0] for s in seqs]))
    assert np.ptp(np.degrees(phi)) > 120.0 and np.ptp(np.degrees(theta)) > 40.0


def _state(task="pick", xy=(0.05, 0.0), h=0.06, g_yaw=0.0, t_yaw=0.0, sym=4, history=None, view=(55.0, 20.0)):
    z = 0.025 if task == "pick" else 0.0
    target = Target(np.array([*xy, z]), quat_from_yaw(t_yaw), sym)
    gripper = Gripper(np.array([*xy, z + h]), quat_from_yaw(g_yaw), 0.08)
    cam = target.position + 0.6 * spherical_to_directions(np.radians(view[0]), np.radians(view[1]))
    hist = np.zeros((0, 8)) if history is None else history
    return ManipulationState(task, target, gripper, hist, cam)


def test_wrist_looks_across_the_closing_axis():
    top = finish(wrist(_state(g_yaw=np.radians(-60.0), h=0.02)))[0]
    assert abs(top[1] - 30.0) < 1e-6 and abs(top[0] - 74.0) < 1e-6
    skewed = finish(wrist(_state(g_yaw=np.radians(-60.0 + 40.0), h=0.02)))
    assert any(abs(m[0] - 35.0) < 1e-6 for m in skewed)


def test_courier_looks_side_on_to_the_depot_route():
    xy = (0.15, 0.10)
    rho = np.degrees(np.arctan2(xy[1] - DEPOT_XY[1], xy[0] - DEPOT_XY[0]))
    top = finish(courier(_state(xy=xy, h=0.2)))[0]
    assert abs(top[1] - (rho - 90.0)) < 1e-3 and abs(top[0] - 55.0) < 1e-6


def test_halves_switches_side_with_the_table_half():
    assert finish(halves(_state(xy=(0.05, 0.15))))[0][1] == 62.0
    assert finish(halves(_state(xy=(0.05, -0.15))))[0][1] == -28.0
    mid = finish(halves(_state(xy=(0.05, 0.0))))
    assert abs(mid[0][2] - mid[1][2]) < 1e-3


def test_two_stage_far_when_high_or_fast_close_when_low_and_slow():
    assert finish(two_stage(_state(h=0.22)))[0][:2] == (36.0, 20.0)
    assert finish(two_stage(_state(h=0.03)))[0][:2] == (74.0, -20.0)
    t = np.linspace(-1.0, -0.2, 20)
    xyz = np.column_stack([0.2 * (t + 0.2) + 0.05, np.zeros(20), np.full(20, 0.055)])
    moving = np.column_stack([t, xyz, np.tile([1.0, 0.0, 0.0, 0.0], (20, 1))])
    assert finish(two_stage(_state(h=0.03, history=moving)))[0][:2] == (36.0, 20.0)


def test_unknown_family_names_the_choices():
    for call in (lambda: generate("nobody", 3, 0), lambda: generate_one("nobody", 0, 0)):
        with pytest.raises(UnknownChoiceError) as err:
            call()
        assert all(name in str(err.value) for name in NAMES)


@pytest.mark.parametrize(("n", "seed"), [(-1, 0), (3, -1), (True, 0), (2.5, 0)])
def test_bad_n_or_seed(n, seed):
    with pytest.raises(ConfigError):
        generate("wrist", n, seed)


def test_zero_records():
    assert generate("halves", 0, 0) == []


def test_catalogue_lists_them_as_tuning():
    assert catalogue.tuning_names() == NAMES
    assert all(catalogue.is_tuning(n) and not catalogue.is_frozen(n) for n in NAMES)
    assert not catalogue.is_tuning("steady") and not catalogue.is_tuning("economy")
    assert set(NAMES) <= set(catalogue.operator_names())
    lines = [line for line in catalogue.summaries() if "(tuning)" in line]
    assert [line.split()[0] for line in lines] == NAMES
    got = list(catalogue.iter_operator("courier", 6, 2, start=3))
    assert [s.to_dict() for s in got] == [generate_one("courier", 2, i).to_dict() for i in range(3, 6)]
    with pytest.raises(UnknownChoiceError):
        catalogue.is_tuning("nobody")


def test_cli_generates_and_reports_a_tuning_family(tmp_path, capsys):
    out = tmp_path / "t.jsonl"
    argv = ["generate", "--n", "40", "--seed", "2", "--style", "two_stage", "--out", str(out), "--jobs", "1"]
    assert main([*argv, "--report"]) == 0
    text = capsys.readouterr().out
    assert "tuning family 'two_stage'" in text and "oracle (knows the rule, sees the history)" in text
    assert "pose only" not in text
    assert [s.id for s in read_sequences(out).sequences] == [s.id for s in generate("two_stage", 40, 2)]
    assert main(["generate", "--list-styles"]) == 0
    listed = capsys.readouterr().out
    assert all(f"{n} (tuning):" in listed for n in NAMES)
