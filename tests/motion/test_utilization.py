"""The load chart along a path: radius and utilization against hand computations."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError
from robocrane.motion import radius, utilization


def test_radius_and_utilization_by_hand(crane: robocrane.Crane) -> None:
    home = crane.home  # the outer boom vertical: R = l3 cos(45 deg) = 3.96 m, inside the chart's first 4 m
    reach = np.array([0.7, 0.0, math.pi / 2, 5.8, 2.6, 2.6, 2.6])  # both booms horizontal: 5.6 + 13.6 = 19.2 m
    mid = np.array([-1.2, 0.0, math.pi / 2, 3.2, 1.2, 0.0, 0.0])   # 5.6 + 4.4 = 10 m
    r = radius(crane, [home, reach, mid])
    # equations 4-6 by hand: R = D sin(theta2 + theta3) + l3 cos(theta2)
    np.testing.assert_allclose(r, [3.2 * math.sin(0.0) + 5.6 * math.cos(-math.pi / 4), 19.2, 10.0], atol=1e-12)
    u = utilization(crane, [home, reach, mid], 2700.0)
    np.testing.assert_allclose(u, [2700 / 12500, 2700 / 2100, 2700 / 4750], rtol=1e-12)
    assert utilization(crane, reach, 2700.0).shape == ()


def test_bad_mass(crane: robocrane.Crane) -> None:
    with pytest.raises(InvalidInputError, match="mass_kg must be a finite non-negative number of kilograms"):
        utilization(crane, crane.home, -1.0)
