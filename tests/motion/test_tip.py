"""tip_motion: equations 4-6 differentiated, against the DH chain's Jacobian and finite differences."""

from __future__ import annotations

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError
from robocrane.motion import tip_motion


def test_position_and_velocity_match_the_fk_and_the_jacobian(crane: robocrane.Crane,
                                                            rng: np.random.Generator) -> None:
    q = crane.random_configurations(200, rng)
    qd = rng.normal(size=(200, 7)) * crane.velocity_limits
    qdd = rng.normal(size=(200, 7)) * crane.acceleration_limits
    p, v, _ = tip_motion(crane, q, qd, qdd)
    np.testing.assert_allclose(p, crane.position(q), atol=1e-12)
    jacobian = crane.jacobian(q)[:, :3, :]  # the generic DH chain's geometric Jacobian, linear rows
    np.testing.assert_allclose(v, np.einsum("nij,nj->ni", jacobian, qd), atol=1e-12)


def test_acceleration_matches_second_differences_of_the_fk(crane: robocrane.Crane,
                                                          rng: np.random.Generator) -> None:
    # q(t) = q0 + A sin(w t + c): qd and qdd in closed form, the tip's acceleration by central differences
    q0 = (crane.limits.lower + crane.limits.upper) / 2
    amp = (crane.limits.upper - crane.limits.lower) * 0.2
    w, c = rng.uniform(0.2, 1.0, 7), rng.uniform(0, 2 * np.pi, 7)
    t = np.linspace(0.0, 10.0, 41)[:, None]
    q = q0 + amp * np.sin(w * t + c)
    qd = amp * w * np.cos(w * t + c)
    qdd = -amp * w**2 * np.sin(w * t + c)
    _, v, a = tip_motion(crane, q, qd, qdd)
    h = 1e-4
    pos = [crane.position(q0 + amp * np.sin(w * (t + k * h) + c)) for k in (-1, 0, 1)]
    np.testing.assert_allclose(a, (pos[0] - 2 * pos[1] + pos[2]) / h**2, atol=2e-5)
    np.testing.assert_allclose(v, (pos[2] - pos[0]) / (2 * h), atol=1e-7)


def test_shapes_must_agree(crane: robocrane.Crane) -> None:
    with pytest.raises(InvalidInputError, match=r"q, qd and qdd must have one shape, got \(7,\), \(2, 7\) and \(7,\)"):
        tip_motion(crane, crane.home, np.zeros((2, 7)), np.zeros(7))
