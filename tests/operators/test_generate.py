"""Records: deterministic, valid, round-trip, and inside the arm's feasible region."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.data import ControlSequence, ManipulationState, read_sequences, write_sequences
from telecam.errors import ConfigError
from telecam.geometry import DEFAULT_REGION, RADIUS_TOLERANCE_M, FeasibleRegion, directions_to_spherical, quat_to_yaw
from telecam.operators import STYLES, generate, iter_generate
from telecam.operators.scenario import HISTORY_S, PHASES


def test_deterministic_for_a_seed_and_different_across_seeds():
    a, b, c = generate(20, seed=5), generate(20, seed=5), generate(20, seed=6)
    assert [s.to_dict() for s in a] == [s.to_dict() for s in b]
    assert [s.to_dict() for s in a] != [s.to_dict() for s in c]


def test_a_longer_run_starts_with_a_shorter_one_and_parts_join_up():
    short, long = generate(70, seed=2, style="novice"), generate(150, seed=2, style="novice")
    assert [s.to_dict() for s in short] == [s.to_dict() for s in long[:70]]
    parts = list(iter_generate(100, 2, "novice")) + list(iter_generate(150, 2, "novice", start=100))
    assert [s.to_dict() for s in parts] == [s.to_dict() for s in long]
    with pytest.raises(ConfigError):
        next(iter_generate(10, 2, "novice", start=11))


def test_ids_are_unique_and_named_after_style_and_seed():
    seqs = generate(200, seed=9, style="explorer")
    ids = [s.id for s in seqs]
    assert len(set(ids)) == len(ids)
    assert ids[0] == "explorer-9-0" and ids[-1] == "explorer-9-199"


@pytest.mark.parametrize("n, seed", [(-1, 0), (2, -1), (2.5, 0), (True, 0)])
def test_bad_n_or_seed(n: object, seed: object):
    with pytest.raises(ConfigError):
        generate(n, seed)  # type: ignore[arg-type]


def test_round_trip_through_jsonl(tmp_path, all_sequences: list[ControlSequence]):
    path = tmp_path / "ops.jsonl"
    assert write_sequences(path, all_sequences) == len(all_sequences)
    back = read_sequences(path)
    assert not back.skipped
    assert [s.to_dict() for s in back.sequences] == [s.to_dict() for s in all_sequences]


def test_records_carry_sources_and_small_meta(all_sequences: list[ControlSequence]):
    for s in all_sequences:
        assert s.sources == ("manual",) * len(s.trajectory)
        assert set(s.meta) == {"style", "phase", "modes", "choice", "outcome"}
        assert s.meta["style"] in STYLES and s.meta["phase"] in PHASES
        probs = np.array(s.meta["modes"])[:, 2]
        assert abs(probs.sum() - 1.0) < 1e-3 and 0 <= s.meta["choice"] < len(probs)


def test_camera_stays_in_the_region_and_the_radius_band(all_sequences: list[ControlSequence]):
    for s in all_sequences:
        theta, phi, r = directions_to_spherical(s.camera_offsets)
        assert DEFAULT_REGION.contains(theta, phi, tol=1e-6).all(), s.id
        assert np.all(np.abs(r - DEFAULT_REGION.radius) <= RADIUS_TOLERANCE_M + 1e-6), s.id


def test_trajectory_starts_at_the_current_view_at_ten_hertz(all_sequences: list[ControlSequence]):
    for s in all_sequences:
        state = ManipulationState.of(s)
        assert np.allclose(state.camera, s.trajectory[0, 1:])
        assert s.trajectory[0, 0] == 0.0
        assert np.allclose(np.diff(s.trajectory[:, 0]), 0.1)


def test_history_spans_two_seconds_in_time_order_and_ends_still(all_sequences: list[ControlSequence]):
    for s in all_sequences:
        t = s.history[:, 0]
        assert t[0] == pytest.approx(-HISTORY_S) and t[-1] == 0.0
        assert np.all(np.diff(t) > 0) and np.all(t <= 0) and np.all(t >= -HISTORY_S)
        assert np.allclose(s.history[-1, 1:4], s.gripper.position, atol=1e-6)
        still = s.history[t >= -0.2 + 1e-9]
        assert np.allclose(still[:, 1:4], s.gripper.position, atol=1e-6), "held still for the last 0.2 s"


def test_scene_is_a_cube_on_the_table_with_the_gripper_near_it(all_sequences: list[ControlSequence]):
    for s in all_sequences:
        assert s.target.symmetry == 4 and s.target.position[2] == pytest.approx(0.025)
        above = s.gripper.position[2] - s.target.position[2] - (0.05 if s.task == "place" else 0.0)
        assert 0.02 - 1e-6 <= above <= 0.15 + 1e-6
        assert np.hypot(*(s.gripper.position[:2] - s.target.position[:2])) <= 0.04 + 1e-6
        yaw_error = np.degrees(quat_to_yaw(s.gripper.quaternion) - quat_to_yaw(s.target.quaternion))
        assert abs((yaw_error + 180) % 360 - 180) <= 30 + 1e-6
        assert s.gripper.opening == (0.05 if s.task == "place" else 0.085)
    tasks = {s.task for s in all_sequences}
    assert tasks == {"pick", "place"}


def test_a_smaller_region_is_respected():
    region = FeasibleRegion(theta_min=40, theta_max=70, phi_min=-20, phi_max=40)
    for s in generate(100, seed=3, style="novice", region=region):
        theta, phi, _ = directions_to_spherical(s.camera_offsets)
        assert region.contains(theta, phi, tol=1e-6).all()
