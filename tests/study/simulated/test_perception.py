from __future__ import annotations

import numpy as np
import pytest

from telecam.errors import ConfigError
from telecam.geometry.spherical import Viewpoint
from telecam.study.simulated.perception import Belief, Eye, PerceptionModel, viewing_frame

CENTRE = np.zeros(3)


def camera(theta: float, phi: float) -> np.ndarray:
    return Viewpoint.from_degrees(theta, phi).position(CENTRE)


def glances(view: tuple[float, float], error: np.ndarray, n: int, seed: int = 0, **kw: float) -> list[np.ndarray]:
    """Final beliefs (means) of ``n`` participants each taking one look from ``view``."""
    out = []
    for i in range(n):
        eye = Eye(PerceptionModel(**kw), 1.0, 0.3, np.random.default_rng([seed, i]))
        b = Belief(np.zeros(3), 0.05, 0.0, 0.3)
        eye.glance(b, error, 0.0, camera(*view), CENTRE, 0.0)
        out.append(b.mean.copy())
    return out


def test_depth_is_perceived_worse_than_across_the_image() -> None:
    error = np.array([0.0, 0.0, 0.0])
    means = np.array(glances((90.0, 0.0), error, 300))  # camera on +x: depth is x, the image y (right) and z (up)
    spread = means.std(axis=0)
    assert spread[0] > 4 * spread[1] and spread[0] > 4 * spread[2]
    frame, _, _ = viewing_frame(camera(90.0, 0.0), CENTRE)
    assert np.allclose(frame[:, 2], [1.0, 0.0, 0.0])


def test_the_participant_believes_its_depth_better_than_it_is() -> None:
    model = PerceptionModel()
    actual, believed = [], []
    for i in range(400):
        eye = Eye(model, 1.0, 0.3, np.random.default_rng([11, i]))
        b = Belief(np.zeros(3), 0.05, 0.0, 0.3)
        eye.glance(b, np.zeros(3), 0.0, camera(90.0, 0.0), CENTRE, 0.0)  # x is the depth
        actual.append(b.mean[0])
        believed.append(b.std_along(np.array([1.0, 0.0, 0.0])))
    overconfidence = np.sqrt(np.mean(np.square(actual))) / np.mean(believed)
    assert overconfidence == pytest.approx(model.depth_confidence, rel=0.2)


def test_the_depth_misjudgment_persists_for_a_view_and_changes_with_the_view() -> None:
    eye = Eye(PerceptionModel(), 1.0, 0.3, np.random.default_rng(1))
    error = np.array([0.02, 0.0, 0.0])
    b1 = Belief(np.zeros(3), 0.05, 0.0, 0.3)
    eye.glance(b1, error, 0.0, camera(90.0, 0.0), CENTRE, 0.0)
    bias = eye._b0
    eye.glance(b1, error, 0.0, camera(90.0, 3.0), CENTRE, 0.0)  # 3 deg away: the same view
    assert eye._b0 == bias
    eye.glance(b1, error, 0.0, camera(90.0, 40.0), CENTRE, 0.0)  # another view: a new misjudgment
    assert eye._b0 != bias


def stare(persistence: float, n_glances: int, n_people: int = 300) -> np.ndarray:
    """Belief means after ``n_glances`` looks at a zero error from one view (camera on +x)."""
    out = []
    for i in range(n_people):
        eye = Eye(PerceptionModel(image_persistence=persistence), 1.0, 0.3, np.random.default_rng([7, i]))
        b = Belief(np.zeros(3), 0.05, 0.0, 0.3)
        for _ in range(n_glances):
            eye.glance(b, np.zeros(3), 0.0, camera(90.0, 0.0), CENTRE, 0.0)
        out.append(b.mean.copy())
    return np.array(out)


def test_staring_at_one_image_does_not_average_its_misjudgment_away() -> None:
    rho = PerceptionModel().image_persistence
    assert 0.0 < rho < 1.0
    for share in (0.0, rho):  # y is across the image for a camera on +x
        one, many = stare(share, 1)[:, 1].std(), stare(share, 30)[:, 1].std()
        # 30 looks leave the persistent share of the variance and 1/30 of the rest
        assert many / one == pytest.approx(np.sqrt(share + (1.0 - share) / 30), rel=0.15)
    model = PerceptionModel()
    # one look from each of two views 40 deg apart: their persistent parts are drawn apart
    eye = Eye(model, 1.0, 0.3, np.random.default_rng(3))
    b = Belief(np.zeros(3), 0.05, 0.0, 0.3)
    eye.glance(b, np.zeros(3), 0.0, camera(90.0, 0.0), CENTRE, 0.0)
    first = eye._image_z.copy()
    eye.glance(b, np.zeros(3), 0.0, camera(90.0, 2.0), CENTRE, 0.0)
    assert np.array_equal(eye._image_z, first)
    eye.glance(b, np.zeros(3), 0.0, camera(90.0, 40.0), CENTRE, 0.0)
    assert not np.array_equal(eye._image_z, first)


def test_two_perpendicular_views_resolve_what_one_cannot() -> None:
    error = np.array([0.01, -0.01, 0.0])
    one, two = [], []
    for i in range(200):
        rng = np.random.default_rng(i)
        eye = Eye(PerceptionModel(), 1.0, 0.3, rng)
        b = Belief(np.zeros(3), 0.05, 0.0, 0.3)
        eye.glance(b, error, 0.0, camera(80.0, 0.0), CENTRE, 0.0)  # x is (nearly) the depth of this view
        one.append(b.mean[0] - error[0])
        eye.glance(b, error, 0.0, camera(80.0, 90.0), CENTRE, 0.0)  # and across the image of this one
        two.append(b.mean[0] - error[0])
    assert np.sqrt(np.mean(np.square(two))) < 0.5 * np.sqrt(np.mean(np.square(one)))


def test_belief_follows_commanded_motion_and_fades() -> None:
    model = PerceptionModel()
    b = Belief(np.array([0.1, 0.0, 0.0]), 0.001, 0.2, 0.01)
    b.predict(np.array([0.04, 0.0, 0.0]), 0.05, model)
    assert np.allclose(b.mean, [0.06, 0.0, 0.0]) and b.yaw == pytest.approx(0.15)
    before = b.std_along(np.array([0.0, 1.0, 0.0]))
    b.fade(model, 4.0)
    assert b.std_along(np.array([0.0, 1.0, 0.0])) ** 2 == pytest.approx(before**2 + model.drift_m_s**2 * 4.0)


def test_visibility_and_model_validation() -> None:
    eye = Eye(PerceptionModel(), 1.0, 0.3, np.random.default_rng(0))
    cam = camera(60.0, 0.0)
    assert eye.visible(cam, CENTRE, CENTRE, np.array([0.0, 0.05, 0.0]))
    assert not eye.visible(cam, CENTRE, np.array([0.0, 0.5, 0.0]))
    with pytest.raises(ConfigError, match="image_floor_m"):
        PerceptionModel(image_floor_m=-1.0)
    with pytest.raises(ConfigError, match="image_persistence must be in"):
        PerceptionModel(image_persistence=1.5)
