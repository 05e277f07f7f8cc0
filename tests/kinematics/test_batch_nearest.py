"""The batched "nearest" IK (robocrane.kinematics.batch_nearest) equals the scalar closed forms.

The references are the two scalar implementations: the inlined ``fast.solve_point`` and the general
``scalar.solve`` / ``scalar.choose_luff`` (plain Python, one target at a time). The batch is used by
``batch.solve_arrays`` (so ``Crane.ik_batch``) and by the lifting environment's vector step.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import batch, planar, scalar
from robocrane.kinematics.batch_nearest import LARGE, SCALAR_MAX, STACKED_MAX, nearest_solver
from robocrane.kinematics.fast import solve_point

DEG = math.pi / 180.0


def _tips_and_starts(crane: robocrane.Crane, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Random in-limit starts; tips near them (the env's moves), far away, out of reach, on the slew axis."""
    q0 = crane.random_configurations(n, rng)
    near = crane.position(q0)
    tips = near + np.concatenate([rng.uniform(-1, 1, (n // 2, 3)), rng.uniform(-12, 12, (n - n // 2, 3))])
    tips[:40, :2] = 0.0  # on the slew axis
    tips[40] = (0.0, 0.0, crane.l1)  # at the inner-boom pivot
    tips[41:80] *= 3.0  # mostly out of reach
    q0[80:120] = crane.home  # one shared start, as Crane.ik_batch's default
    return tips, q0


def _compare_with_scalar(crane: robocrane.Crane, tips: np.ndarray, q0: np.ndarray, q: np.ndarray, ok: np.ndarray,
                         rows: np.ndarray) -> None:
    for i in rows:
        one = solve_point(crane, *tips[i].tolist(), q0[i].tolist())
        assert (one is None) == (not ok[i]), i
        if one is not None:
            np.testing.assert_allclose(one, q[i], rtol=0, atol=1e-12)


@pytest.mark.parametrize("window", [None, (15 * DEG, 150 * DEG)])
def test_batch_equals_the_scalar_solver(window: tuple[float, float] | None, rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    if window is not None:
        crane = crane.with_outer_boom_window(*window)
    tips, q0 = _tips_and_starts(crane, rng, 6000)
    q, ok = batch.solve_arrays(planar.constants(crane), tips, q0)
    assert 0.2 < ok.mean() < 0.95
    check = np.concatenate([np.arange(130), rng.choice(np.arange(130, 6000), 500, replace=False)])
    _compare_with_scalar(crane, tips, q0, q, ok, check)
    # the far side of the slew axis is picked in some rows (the slew moves by more than 90 deg)
    assert np.sum(ok & (np.abs(q[:, 0] - q0[:, 0]) > 0.5 * math.pi)) > 20


@pytest.mark.parametrize("chunk", [STACKED_MAX // 2, (STACKED_MAX + LARGE) // 2])
def test_batch_sizes_agree_bit_for_bit(chunk: int, rng: np.random.Generator) -> None:
    # the three code paths (both sides stacked; near side first, completed before the shortcut test; near
    # side first, tested first) give the same answers
    crane = robocrane.copma510()
    tips, q0 = _tips_and_starts(crane, rng, 3 * LARGE)
    solver = nearest_solver(planar.constants(crane))
    q_all, ok_all = solver.solve(tips, q0)
    parts = [solver.solve(tips[i:i + chunk], q0[i:i + chunk]) for i in range(0, len(tips), chunk)]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), q_all)
    np.testing.assert_array_equal(np.concatenate([p[1] for p in parts]), ok_all)
    _compare_with_scalar(crane, tips, q0, q_all, ok_all, rng.choice(len(tips), 300, replace=False))


@pytest.mark.parametrize("n", [64, 256])
def test_the_environment_uses_it(n: int, rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    q0 = crane.random_configurations(n, rng)
    tips = crane.position(q0) + rng.uniform(-1, 1, (n, 3))
    q, ok = nearest_solver(planar.constants(crane)).solve_mixed(tips, q0)
    _compare_with_scalar(crane, tips, q0, q, ok, np.arange(n))


def test_synchronous_telescoping_equals_the_general_scalar_path(rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    k = planar.constants(crane)
    tips, q0 = _tips_and_starts(crane, rng, 1500)
    q, ok = batch.solve_arrays(k, tips, q0, telescoping="synchronous")
    for i in np.concatenate([np.arange(130), rng.choice(np.arange(130, 1500), 200, replace=False)]):
        one = scalar.solve(k, *tips[i].tolist(), q0[i].tolist(), telescoping="synchronous")
        assert (one is None) == (not ok[i])
        if one is not None:
            np.testing.assert_allclose(one, q[i], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(q[~ok], q0[~ok])


def test_tips_on_target_within_limits_and_failures_keep_the_start(rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    tips, q0 = _tips_and_starts(crane, rng, 4000)
    q, ok = nearest_solver(planar.constants(crane)).solve(tips, q0)
    np.testing.assert_allclose(crane.position(q[ok]), tips[ok], rtol=0, atol=1e-9)
    crane.check_limits(q[ok])
    np.testing.assert_array_equal(q[~ok], q0[~ok])
    np.testing.assert_array_equal(ok, crane.reachable(tips))


def test_planar_luff_equals_scalar_choose_luff(rng: np.random.Generator) -> None:
    k = planar.constants(robocrane.copma510())
    lim = k.lim
    n = 3000
    p_r = rng.uniform(-14, 14, n)
    p_z = rng.uniform(-12, 12, n)
    t2_0 = rng.uniform(lim.t2_lo, lim.t2_hi, n)
    t2, good = batch.choose_luff(lim, p_r, p_z, t2_0, "nearest")
    assert 0.2 < good.mean() < 0.95
    for i in range(n):
        one = scalar.choose_luff(lim, float(p_r[i]), float(p_z[i]), float(t2_0[i]), "nearest")
        assert (one is None) == (not good[i])
        if one is not None:
            assert abs(one - t2[i]) <= 1e-12


def test_empty_batch() -> None:
    crane = robocrane.copma510()
    q, ok = batch.solve_arrays(planar.constants(crane), np.zeros((0, 3)), np.asarray(crane.home))
    assert q.shape == (0, 7)
    assert ok.shape == (0,)


@pytest.mark.parametrize("n", [1, 17, 64, 256])
@pytest.mark.parametrize("spread", [0.3, 5.0])  # small moves: mostly the shortcut; large: many rows off it
@pytest.mark.parametrize("scalar_max", [2, SCALAR_MAX, 1000])  # batched near search + few scalar rows; scalar rows
def test_solve_mixed_equals_solve(n: int, spread: float, scalar_max: int, rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    solver = nearest_solver(planar.constants(crane))
    q0 = crane.random_configurations(n, rng)
    tips = crane.position(q0) + rng.uniform(-spread, spread, (n, 3))
    kept = (tips.copy(), q0.copy())
    q_ref, ok_ref = solver.solve(tips, q0)
    q, ok = solver.solve_mixed(tips, q0, scalar_max=scalar_max)
    np.testing.assert_array_equal(ok, ok_ref)
    np.testing.assert_allclose(q, q_ref, rtol=0, atol=1e-12)
    # with no scalar rows, the rows off the shortcut go through the batched search and solve(): bit for bit
    q_batch, ok_batch = solver.solve_mixed(tips, q0, scalar_max=0)
    np.testing.assert_array_equal(q_batch, q_ref)
    np.testing.assert_array_equal(ok_batch, ok_ref)
    np.testing.assert_array_equal(tips, kept[0])  # inputs untouched
    np.testing.assert_array_equal(q0, kept[1])


def test_solve_mixed_rows_off_the_shortcut_are_the_scalar_solvers(rng: np.random.Generator) -> None:
    crane = robocrane.copma510()
    solver = nearest_solver(planar.constants(crane))
    q0 = crane.random_configurations(40, rng)
    tips = crane.position(q0) + rng.uniform(-5, 5, (40, 3))
    q, ok = solver.solve_mixed(tips, q0, scalar_max=40)
    q_batch, _ = solver.solve_mixed(tips, q0, scalar_max=0)
    scalar_rows = np.flatnonzero(np.any(q != q_batch, axis=1))
    assert scalar_rows.size  # some answer differs from the batch in rounding: it came from the scalar solver
    for i in scalar_rows:
        assert tuple(q[i]) == solve_point(crane, *tips[i], q0[i])  # exactly the scalar answer
    for i in np.flatnonzero(~ok):
        assert solve_point(crane, *tips[i], q0[i]) is None
        np.testing.assert_array_equal(q[i], q0[i])


@pytest.mark.parametrize("scalar_max", [0, SCALAR_MAX])
def test_solve_mixed_fails_targets_that_are_not_finite(scalar_max: int) -> None:
    crane = robocrane.copma510()
    solver = nearest_solver(planar.constants(crane))
    q0 = np.tile(crane.home, (5, 1))
    tips = crane.position(q0)
    tips[1] = np.nan
    tips[2, 0] = np.inf
    tips[3, 2] = -np.inf
    q, ok = solver.solve_mixed(tips, q0, scalar_max=scalar_max)
    np.testing.assert_array_equal(ok, [True, False, False, False, True])
    np.testing.assert_array_equal(q[~ok], q0[~ok])
    np.testing.assert_array_equal(ok, solver.solve(tips, q0)[1])


def test_solve_mixed_empty() -> None:
    solver = nearest_solver(planar.constants(robocrane.copma510()))
    q, ok = solver.solve_mixed(np.zeros((0, 3)), np.zeros((0, 7)))
    assert q.shape == (0, 7) and ok.shape == (0,)
