import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from telecam.errors import ConfigError
from telecam.geometry import Viewpoint, directions_to_spherical, spherical_to_directions, wrap_angle


@given(st.floats(0.01, np.pi - 0.01), st.floats(-np.pi + 1e-6, np.pi), st.floats(0.1, 2.0))
def test_spherical_round_trip(theta: float, phi: float, r: float) -> None:
    d = r * spherical_to_directions(theta, phi)
    t, p, rr = directions_to_spherical(d)
    assert t == pytest.approx(theta, abs=1e-9)
    assert float(wrap_angle(p - phi)) == pytest.approx(0.0, abs=1e-9)
    assert rr == pytest.approx(r)


def test_axes_convention() -> None:
    # theta from +z, phi from +x towards +y
    assert spherical_to_directions(np.pi / 2, 0.0) == pytest.approx([1, 0, 0], abs=1e-12)
    assert spherical_to_directions(np.pi / 2, np.pi / 2) == pytest.approx([0, 1, 0], abs=1e-12)
    assert spherical_to_directions(0.0, 1.0) == pytest.approx([0, 0, 1], abs=1e-12)


def test_viewpoint_degrees_and_position() -> None:
    v = Viewpoint.from_degrees(90.0, 90.0, 0.6)
    assert v.degrees == pytest.approx((90.0, 90.0))
    assert v.position([1.0, 0.0, 0.0]) == pytest.approx([1.0, 0.6, 0.0], abs=1e-12)
    assert Viewpoint.from_offset(v.position([0, 0, 0])).degrees == pytest.approx((90.0, 90.0))


def test_viewpoint_wraps_phi_and_rejects_bad_values() -> None:
    assert Viewpoint(1.0, 3 * np.pi / 2).phi == pytest.approx(-np.pi / 2)
    with pytest.raises(ConfigError, match="finite"):
        Viewpoint(float("nan"), 0.0)
    with pytest.raises(ConfigError, match="theta"):
        Viewpoint(4.0, 0.0)
    with pytest.raises(ConfigError, match="positive"):
        Viewpoint(1.0, 0.0, -0.1)
