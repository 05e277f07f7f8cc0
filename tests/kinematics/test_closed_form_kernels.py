"""The compiled kernels of robocrane.kinematics.closed_form: each against the same function run uncompiled
(``py_func``), the batched loops against the scalar call, and the solver against the workspace test."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import closed_form as cf

DEG = math.pi / 180.0


@pytest.fixture(scope="module", params=["copma510", "window", "narrow-slew"])
def crane(request: pytest.FixtureRequest) -> robocrane.Crane:
    base = robocrane.copma510()
    if request.param == "window":
        return base.with_outer_boom_window(20 * DEG, 100 * DEG)
    if request.param == "narrow-slew":
        from dataclasses import replace

        lower, upper = base.spec.lower.copy(), base.spec.upper.copy()
        lower[0], upper[0] = -115 * DEG, 115 * DEG
        return robocrane.Crane(replace(base.spec, lower=lower, upper=upper))
    return base


def _cases(crane: robocrane.Crane, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    reach = crane.position(crane.random_configurations(n // 2, rng))
    box = rng.uniform([-21, -21, -12], [21, 21, 24], (n - n // 2, 3))
    return np.concatenate([reach, box]), crane.random_configurations(n, rng)


@pytest.mark.parametrize("policy, value, knuckle", [(cf.NEAREST, 0.0, cf.ANY), (cf.MIN_EXTENSION, 0.0, cf.ANY),
                                                    (cf.EXTENSION, 8.0, cf.ANY), (cf.EXTENSION, 8.0, cf.UP),
                                                    (cf.EXTENSION, 8.0, cf.DOWN), (cf.LUFF, -0.6, cf.ANY)])
def test_compiled_solve_equals_the_uncompiled_code(crane: robocrane.Crane, policy: int, value: float,
                                                   knuckle: int) -> None:
    points, starts = _cases(crane, 300, 1)
    g = cf.unpack(crane.geometry)
    uncompiled = getattr(cf.solve, "py_func", cf.solve)  # under NUMBA_DISABLE_JIT=1 the function is not compiled
    compiled, plain = np.empty(7), np.empty(7)
    for p, q0 in zip(points, starts, strict=True):
        for tele in (cf.SEQUENTIAL, cf.SYNCHRONOUS):
            a = cf.solve(g, *p, q0, policy, value, knuckle, tele, compiled)
            b = uncompiled(g, *p, q0, policy, value, knuckle, tele, plain)
            assert a == b
            if a:
                np.testing.assert_allclose(compiled, plain, rtol=0, atol=1e-12)


def test_batched_loops_equal_the_scalar_calls(crane: robocrane.Crane) -> None:
    points, starts = _cases(crane, 2000, 2)
    g = crane.geometry
    n = len(points)
    q, solved, verdict, error = np.empty((n, 7)), np.empty(n, bool), np.empty(n, np.int64), np.empty(n)
    cf.solve_many(g, points, starts, cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, q, solved, verdict, error)
    reach = np.empty(n, bool)
    cf.reachable_many(g, points, reach)
    one = np.empty(7)
    k = cf.unpack(g)
    for i in range(0, n, 7):  # (every seventh: a call from Python unboxes the geometry)
        one[:] = starts[i]
        ok, v, e = cf.solve_checked(g, *points[i], cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, one)
        assert (ok, v) == (solved[i], verdict[i]) and (e == error[i] or not ok)
        np.testing.assert_array_equal(one, q[i])
        assert reach[i] == cf.reachable(k, *points[i])
    np.testing.assert_array_equal(solved, reach)  # the solver succeeds exactly where the workspace test says
    assert 0.3 < reach.mean() < 0.9
    assert (verdict[solved] == 0).all() and error[solved].max() < 1e-9
    np.testing.assert_allclose(crane.chain.fk(q[solved])[:, :3, 3], points[solved], atol=1e-9)  # independent FK
    assert crane.limits.contains(q[solved]).all()


def test_recheck_flags_and_clips(crane: robocrane.Crane) -> None:
    g = cf.unpack(crane.geometry)
    start = np.array([0.0, -45 * DEG, 100 * DEG, 3.2, 0.0, 0.0, 0.0])  # within every crane's limits and window
    x, y, z = crane.position(start).tolist()
    out = np.empty(7)
    assert cf.recheck(g, x, y, z, start, out) == (0, pytest.approx(0.0, abs=1e-12))
    nudged = start.copy()
    nudged[3] = crane.limits.lower[3] - 0.5e-9  # rounding: clipped, not flagged
    verdict, _ = cf.recheck(g, x, y, z, nudged, out)
    assert verdict == 0 and out[3] == crane.limits.lower[3]
    nudged[3] = crane.limits.lower[3] - 2e-9  # beyond LIMIT_TOL
    assert cf.recheck(g, x, y, z, nudged, out)[0] == cf.OUT_OF_LIMITS
    bad = start.copy()
    bad[2] = math.nan
    assert cf.recheck(g, x, y, z, bad, out) == (cf.NOT_FINITE, math.inf)
    off = start.copy()
    off[4] += 1e-6  # the tip moves 1e-6 m along the outer boom
    verdict, error = cf.recheck(g, x, y, z, off, out)
    assert verdict == 0 and error == pytest.approx(1e-6, rel=1e-6)


def test_uncompiled_kernels_run_under_disabled_jit() -> None:
    import os
    import subprocess
    import sys

    code = ("import robocrane; c = robocrane.copma510(); r = c.ik([6.0, 2.0, 8.0]); "
            "b = c.ik_batch([[6.0, 2.0, 8.0], [30.0, 0.0, 5.0]]); "
            "print(r.success, b.success.tolist(), round(b.position_error[1], 6))")
    env = dict(os.environ, NUMBA_DISABLE_JIT="1")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "[True,", "False]", "10.866593"]


def test_within_reach_is_the_triangle_inequality_of_the_booms() -> None:
    # COPMA 510 by hand: l3 = 5.6 m, D in [3.2, 13.6] m, so the tip is 0 (5.6 - 5.6 with D = 5.6) to 19.2 m from
    # the pivot; a telescope range that starts beyond l3 keeps the tip at least d_min - l3 away.
    g = robocrane.copma510().geometry
    assert cf.within_reach(g, 19.2) and cf.within_reach(g, 0.0)
    assert not cf.within_reach(g, 19.2 + 1e-6) and not cf.within_reach(g, math.inf)
    assert not cf.reachable_planar(g, 19.2 + 1e-6, 0.0) and cf.reachable_planar(g, 19.2 * math.cos(0.1),
                                                                               -19.2 * math.sin(0.1))


def test_beyond_the_booms_reach_every_policy_fails_and_just_within_it_solves() -> None:
    # By hand: the COPMA 510's tip is at most l3 + d_max = 5.6 + 13.6 = 19.2 m from the pivot (0, 0, l1 = 3), and
    # reaches (19.2, 0, 3) with the booms straight out (luff -90 deg + fold; tests/kinematics/test_closed_form.py).
    crane = robocrane.copma510()
    g, q0 = cf.unpack(crane.geometry), crane.home
    out = np.empty(7)
    assert cf.solve(g, 19.2 - 1e-7, 0.0, 3.0, q0, cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, out)
    np.testing.assert_allclose(crane.chain.fk(out)[:3, 3], [19.2 - 1e-7, 0.0, 3.0], atol=1e-9)
    for x, y, z in ((19.2 + 1e-6, 0.0, 3.0), (0.0, -19.2 - 1e-6, 3.0), (0.0, 0.0, 3.0 - 19.2 - 1e-6), (3e200, 0, 0)):
        for policy, value, knuckle in ((cf.NEAREST, 0.0, cf.ANY), (cf.MIN_EXTENSION, 0.0, cf.ANY),
                                       (cf.EXTENSION, 13.6, cf.ANY), (cf.LUFF, -0.6, cf.ANY)):
            out[:] = 7.0
            assert not cf.solve(g, x, y, z, q0, policy, value, knuckle, cf.SEQUENTIAL, out)
            assert (out == 7.0).all()  # left as it was
            assert not cf.reachable(g, x, y, z)
