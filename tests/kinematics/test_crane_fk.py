"""Closed-form FK of the crane (equations 3-6) against the DH chain and a hand computation."""

from __future__ import annotations

import math

import numpy as np

import robocrane


def test_home_position_by_hand(crane: robocrane.Crane) -> None:
    # Home: inner boom raised 45 deg (theta2 = -45), outer boom vertical (theta2 + theta3 = 0), D = 3.2 m.
    # Tip radius = l3 cos 45, height = l1 + l3 sin 45 + D.
    expected = [5.6 * math.cos(math.pi / 4), 0.0, 3.0 + 5.6 * math.sin(math.pi / 4) + 3.2]
    np.testing.assert_allclose(crane.position(crane.home), expected, atol=1e-12)


def test_closed_form_equals_chain(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    q = crane.random_configurations(5000, rng)
    np.testing.assert_allclose(crane.fk(q), crane.chain.fk(q), atol=1e-12)
    np.testing.assert_allclose(crane.position(q), crane.chain.fk(q)[:, :3, 3], atol=1e-12)
