from __future__ import annotations

import numpy as np
import pytest

from telecam.errors import ConfigError
from telecam.geometry.spherical import Viewpoint
from telecam.study.perception import Belief, Eye, PerceptionModel, viewing_frame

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


def test_two_perpendicular_views_resolve_what_one_cannot() -> None:
    error = np.array([0.01, -0.01, 0.0])
    one, two = [], []
    for i in range(200):
        rng = np.random.default_rng(i)
        eye = Eye(PerceptionModel(), 1.0, 0.3, rng)
        b = Belief(np.zeros(3), 0.05, 0.0, 0.3)
        eye.glance(b, error, 0.0, camera(80.0, 0.0), CENTRE, 0.0)
        one.append(b.std_along(np.array([1.0, 0.0, 0.0])))
        eye.glance(b, error, 0.0, camera(80.0, 90.0), CENTRE, 0.0)
        two.append(b.std_along(np.array([1.0, 0.0, 0.0])))
    assert np.mean(two) < 0.5 * np.mean(one)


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
