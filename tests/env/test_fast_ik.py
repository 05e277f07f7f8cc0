"""The vector env's lean "nearest" IK equals the closed form (batched and scalar) on random targets and starts."""

from __future__ import annotations

import numpy as np

import robocrane
from robocrane.env._kinematics import CraneKinematics
from robocrane.kinematics import batch, planar
from robocrane.kinematics.backends.closed_form import solve_point


def test_lean_ik_equals_solve_arrays(rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    kin = CraneKinematics(crane)
    n = 20000
    q0 = crane.random_configurations(n, rng)
    # small moves from the current tip (the env's case), large ones, unreachable ones and the slew axis
    tips = crane.position(q0) + np.concatenate([rng.uniform(-1, 1, (n // 2, 3)), rng.uniform(-12, 12, (n // 2, 3))])
    tips[:50, :2] = 0.0
    tips[50:100] *= 3.0
    ref_q, ref_ok = batch.solve_arrays(planar.constants(crane), tips, q0)
    q, ok = kin.solve_batch(tips, q0)
    assert 0.2 < ok.mean() < 1.0
    np.testing.assert_array_equal(ok, ref_ok)
    np.testing.assert_array_equal(q, ref_q)
    for i in rng.choice(n, 400, replace=False):
        one = solve_point(crane, *tips[i].tolist(), q0[i].tolist())
        assert (one is None) == (not ok[i])
        if one is not None:
            np.testing.assert_allclose(one, q[i], rtol=0, atol=1e-12)


def test_lean_ik_puts_the_tip_on_the_target(rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    q0 = crane.random_configurations(2000, rng)
    tips = crane.position(q0) + rng.uniform(-1, 1, (2000, 3))
    q, ok = CraneKinematics(crane).solve_batch(tips, q0)
    np.testing.assert_allclose(crane.position(q[ok]), tips[ok], atol=1e-9)
    crane.check_limits(q[ok])
    np.testing.assert_array_equal(q[~ok], q0[~ok])  # failures keep the start
