"""BasePose: the crane base frame in site coordinates."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from robocrane.errors import InvalidInputError
from robocrane.localization import BasePose

finite = st.floats(-1e3, 1e3, allow_nan=False)
angle = st.floats(-10.0, 10.0, allow_nan=False)


def test_hand_computed_quarter_turn() -> None:
    # A crane at (10, 5) whose x axis points along site +y: crane (1, 0, 2) -> site (10, 6, 2),
    # crane (0, 1, 0) (its left) -> site (9, 5, 0).
    pose = BasePose(10.0, 5.0, math.pi / 2)
    np.testing.assert_allclose(pose.site_from_crane([[1.0, 0.0, 2.0], [0.0, 1.0, 0.0]]),
                               [[10.0, 6.0, 2.0], [9.0, 5.0, 0.0]], atol=1e-14)
    np.testing.assert_allclose(pose.crane_from_site([10.0, 6.0, 2.0]), [1.0, 0.0, 2.0], atol=1e-14)
    np.testing.assert_allclose(pose.crane2site(), [[0, -1, 0, 10], [1, 0, 0, 5], [0, 0, 1, 0], [0, 0, 0, 1]],
                               atol=1e-15)


@settings(max_examples=60, deadline=None)
@given(finite, finite, angle)
def test_round_trip_and_matrix(x: float, y: float, heading: float) -> None:
    pose = BasePose(x, y, heading)
    pts = np.random.default_rng(7).uniform(-50, 50, (3, 4, 3))
    np.testing.assert_allclose(pose.crane_from_site(pose.site_from_crane(pts)), pts, rtol=0, atol=1e-9)
    np.testing.assert_allclose(pose.site_from_crane(pose.crane_from_site(pts)), pts, rtol=0, atol=1e-9)
    homog = np.concatenate([pts, np.ones((3, 4, 1))], axis=-1)
    np.testing.assert_allclose((homog @ pose.crane2site().T)[..., :3], pose.site_from_crane(pts), atol=1e-9)
    np.testing.assert_allclose(pose.site2crane() @ pose.crane2site(), np.eye(4), atol=1e-12)
    # Heights are shared; horizontal distances to the slew axis are preserved.
    np.testing.assert_allclose(pose.site_from_crane(pts)[..., 2], pts[..., 2])
    moved = pose.site_from_crane(pts)
    np.testing.assert_allclose(np.hypot(moved[..., 0] - x, moved[..., 1] - y), np.hypot(pts[..., 0], pts[..., 1]),
                               atol=1e-9)


def test_frozen_and_validated() -> None:
    pose = BasePose(1, 2, 0)
    assert isinstance(pose.x, float)
    with pytest.raises(AttributeError):
        pose.x = 3.0  # type: ignore[misc]
    with pytest.raises(InvalidInputError, match="BasePose.heading must be finite"):
        BasePose(0.0, 0.0, float("nan"))
    with pytest.raises(InvalidInputError, match="BasePose.y must be a number"):
        BasePose(0.0, "1", 0.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="points has 2 values but 3 are expected"):
        pose.crane_from_site([1.0, 2.0])
    src = np.array([1.0, 2.0, 3.0])
    pose.crane_from_site(src)
    np.testing.assert_array_equal(src, [1.0, 2.0, 3.0])  # inputs are not mutated
