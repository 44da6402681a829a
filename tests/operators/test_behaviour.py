"""The operator model: good views from geometry, failures that saw no good view, history that matters."""

from __future__ import annotations

import numpy as np
import pytest

from telecam.data import ControlSequence
from telecam.geometry import DEFAULT_REGION, angle_between, angle_to_path, quat_to_yaw, spherical_to_directions
from telecam.operators import STYLES, ceiling, current_view_errors, error_summary, oracle_view
from telecam.operators.attempt import CONTENT_DEG
from telecam.operators.scenario import CUBE_SIZE_M, HEADING_SPREAD_DEG, PHASES, RESIDUALS


def _modes(s: ControlSequence) -> np.ndarray:
    m = np.radians(np.array(s.meta["modes"])[:, :2])
    return spherical_to_directions(m[:, 0], m[:, 1])


def _deg(x: np.ndarray) -> np.ndarray:
    return np.degrees(x)


def test_every_style_has_failures_and_successes(sequences: dict[str, list[ControlSequence]]):
    for name, seqs in sequences.items():
        rate = 1.0 - np.mean([s.success for s in seqs])
        assert 0.0 < rate < 2.5 * STYLES[name].failure_rate + 0.02, name


def test_failed_trajectories_pass_no_good_view(all_sequences: list[ControlSequence]):
    failed = [s for s in all_sequences if not s.success]
    assert len(failed) > 20
    for s in failed:
        assert _deg(angle_to_path(_modes(s), s.camera_offsets)).min() >= 10.0, s.id


def test_successful_final_views_lie_within_the_noise_of_the_chosen_mode(sequences: dict[str, list[ControlSequence]]):
    for name, seqs in sequences.items():
        sigma = STYLES[name].noise_deg
        for s in seqs:
            if not s.success:
                continue
            err = _deg(angle_between(_modes(s)[s.meta["choice"]], s.final_offset))
            limit = CONTENT_DEG if s.meta["outcome"] == "stay" else 4.5 * sigma + 0.5
            assert err <= limit, (s.id, float(err))


def test_trajectories_are_flown_at_the_trackpad_speed(sequences: dict[str, list[ControlSequence]]):
    for name, seqs in sequences.items():
        step = STYLES[name].speed_deg_s * 1.15 / 10  # at most 15 % faster than the style, per 0.1 s row
        for s in seqs:
            if len(s.trajectory) > 1:
                moved = _deg(angle_between(s.camera_offsets[1:], s.camera_offsets[:-1]))
                assert moved.max() <= step * 1.05, (s.id, float(moved.max()))


def test_outcomes_match_the_styles_rates(sequences: dict[str, list[ControlSequence]]):
    def share(name: str, word: str) -> float:
        return float(np.mean([word in s.meta["outcome"] for s in sequences[name]]))

    assert share("explorer", "explore") > share("steady", "explore") + 0.15
    assert share("novice", "overshoot") > share("steady", "overshoot") + 0.1
    assert any(len(s.trajectory) == 1 for s in sequences["steady"]), "a view already good is kept"


def test_phase_is_read_from_the_history(all_sequences: list[ControlSequence]):
    """Each phase leaves its own trace in the 2 s history: down, sideways, turning, or down and sideways."""
    for s in all_sequences:
        d = s.history[-1, 1:4] - s.history[0, 1:4]
        turn = abs(float(np.degrees(quat_to_yaw(s.history[-1, 4:]) - quat_to_yaw(s.history[0, 4:]))))
        down, side = -d[2] > 0.01, np.hypot(d[0], d[1]) > 0.01
        read = "rotate" if turn > 5 else "approach" if down and side else "descend" if down else "lateral"
        assert read == s.meta["phase"], s.id


def test_current_pose_hints_at_the_motion_but_does_not_tell_it(all_sequences: list[ControlSequence]):
    """The pose fits its phase's residual ranges, some poses fit two phases, and a sideways motion
    went roughly, not exactly, towards the target: only the history shows its direction."""
    ambiguous, off_course = 0, []
    for s in all_sequences:
        gap = s.gripper.position[2] - s.target.position[2] - (CUBE_SIZE_M if s.task == "place" else 0.0)
        off = np.hypot(*(s.gripper.position[:2] - s.target.position[:2]))
        yaw = float(np.degrees(quat_to_yaw(s.gripper.quaternion) - quat_to_yaw(s.target.quaternion)))
        yaw = abs((yaw + 180.0) % 360.0 - 180.0)
        fits = [
            r.gap_m[0] <= gap <= r.gap_m[1]
            and r.offset_m[0] <= off <= r.offset_m[1]
            and r.yaw_deg[0] <= yaw <= r.yaw_deg[1]
            for r in RESIDUALS
        ]
        assert fits[PHASES.index(s.meta["phase"])], s.id
        ambiguous += sum(fits) > 1
        if s.meta["phase"] in ("lateral", "approach"):
            moved = s.history[-1, 1:3] - s.history[0, 1:3]
            toward = s.target.position[:2] - s.gripper.position[:2]
            diff = np.degrees(np.arctan2(moved[1], moved[0]) - np.arctan2(toward[1], toward[0]))
            off_course.append((diff + 180.0) % 360.0 - 180.0)
    assert ambiguous > 0.03 * len(all_sequences)
    spread = float(np.std(off_course))
    assert 0.5 * HEADING_SPREAD_DEG < spread < 2.0 * HEADING_SPREAD_DEG, spread


def test_ceiling_is_well_below_the_naive_baseline(sequences: dict[str, list[ControlSequence]]):
    for name, seqs in sequences.items():
        top = ceiling(seqs)
        naive = error_summary(current_view_errors(seqs))
        assert set(top) == {"mean_deg", "sd_deg", "within_10", "within_20", "within_30", "n"}
        assert top["n"] == sum(s.success for s in seqs)
        assert top["mean_deg"] < 0.6 * naive["mean_deg"], name
        assert top["within_10"] > naive["within_10"] + 30, name
        assert 0.0 <= top["within_10"] <= top["within_20"] <= top["within_30"] <= 100.0


def test_oracle_does_not_look_at_the_trajectory(all_sequences: list[ControlSequence]):
    s = next(x for x in all_sequences if x.success and len(x.trajectory) > 3)
    other = ControlSequence(
        id=s.id, task=s.task, success=s.success, target=s.target, gripper=s.gripper,
        history=s.history, trajectory=s.trajectory[:2], meta=s.meta,
    )  # fmt: skip
    assert np.allclose(oracle_view(s), oracle_view(other))
    view = oracle_view(s)
    assert DEFAULT_REGION.contains(np.arccos(view[2]), np.arctan2(view[1], view[0]))


def test_oracle_needs_operator_meta(all_sequences: list[ControlSequence]):
    from telecam.errors import DataError

    s = all_sequences[0]
    bare = ControlSequence(
        id="x",
        task=s.task,
        success=True,
        target=s.target,
        gripper=s.gripper,
        history=s.history,
        trajectory=s.trajectory,
    )
    with pytest.raises(DataError, match=r"meta\.modes"):
        oracle_view(bare)


def test_the_history_is_worth_something_to_the_oracle(sequences: dict[str, list[ControlSequence]]):
    """Without the history the best possible prediction is clearly worse, but still beats staying put."""
    from telecam.operators import blind_ceiling, phase_posterior

    for name in ("steady", "novice"):
        seqs = sequences[name][:150]
        full, blind = ceiling(seqs), blind_ceiling(seqs)
        naive = error_summary(current_view_errors(seqs))
        assert full["within_10"] > blind["within_10"] + 4, name
        assert blind["mean_deg"] < naive["mean_deg"], name
    post = np.array([phase_posterior(s) for s in sequences["steady"]])
    assert np.allclose(post.sum(axis=1), 1.0)
    truth = np.array([PHASES.index(s.meta["phase"]) for s in sequences["steady"]])
    assert np.all(post[np.arange(len(truth)), truth] > 0), "the true phase is always possible"
    assert np.mean(post.max(axis=1) < 0.9) > 0.02, "but sometimes uncertain"
