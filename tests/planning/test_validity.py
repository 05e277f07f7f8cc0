"""The env's rules on joint paths: a motion through a wall is refused, the reduced coordinates' split, the codes."""

from __future__ import annotations

import numpy as np

from robocrane.planning.problem import LiftProblem, padded_setups
from robocrane.planning.validity import COLLIDES, LIMITS, VALID, joints, motion_code, path_code, state_code
from tests.planning.conftest import CRANE, container_overlaps, site_hook

FAR = np.full((2, 3), -1000.0)  # the other two containers, out of the way


def _args(world):  # noqa: ANN001, ANN202
    return world.geometry, world.params, padded_setups(world), 0, FAR, FAR + 1.0


def test_a_motion_through_a_thin_wall_is_refused(walled) -> None:  # noqa: ANN001
    w = walled.world
    # the reference: the container swept along the motion (dense FK samples) does cross the wall ...
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    hooks = [site_hook(w, 0, q) for q in walled.q0 + s * (walled.q1 - walled.q0)]
    crossing = [container_overlaps(w, h, walled.lo, walled.hi) for h in hooks]
    assert any(crossing) and not crossing[0] and not crossing[-1]
    # ... both ends are valid configurations, the motion between them is not
    assert state_code(*_args(w), walled.q0) == VALID
    assert state_code(*_args(w), walled.q1) == VALID
    assert motion_code(*_args(w), walled.q0, walled.q1) == COLLIDES
    assert tuple(path_code(*_args(w), np.stack([walled.q0, walled.q1]))) == (COLLIDES, 1)
    # and with the wall lifted 30 m the same motion is free
    w.setups = w.setups.copy()
    w.setups["box_lo"][:, -1, 2] += 30.0
    w.setups["box_hi"][:, -1, 2] += 30.0
    assert motion_code(*_args(w), walled.q0, walled.q1) == VALID


def test_a_joint_beyond_its_limit_is_refused(walled) -> None:  # noqa: ANN001
    q = walled.q0.copy()
    q[1] = CRANE.limits.upper[1] + 1e-6
    assert state_code(*_args(walled.world), q) == LIMITS


def test_reduced_coordinates_split_the_extension_sequentially() -> None:
    # d4 spans 3.2-5.8 m, d5..d7 0-2.6 m: 6.2 m in all is d4 at its end and 0.4 m of d5 (by hand)
    x = np.array([[0.1, -0.2, 0.3, 6.2], [0.0, 0.0, 0.0, 3.2], [0.0, 0.0, 0.0, 13.6]])
    q = joints(CRANE.geometry, x, np.empty((3, 7)))
    np.testing.assert_allclose(q[0], [0.1, -0.2, 0.3, 5.8, 0.4, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(q[1, 3:], [3.2, 0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(q[2, 3:], [5.8, 2.6, 2.6, 2.6], atol=1e-12)


def test_the_published_starts_are_valid_and_their_hooks_the_scenarios() -> None:
    from robocrane.planning import benchmark_scenarios
    from robocrane.planning.plan import lift_env

    for case in (1, 2, 3, 4):
        env, lifts = lift_env(case), benchmark_scenarios(case)
        for i in range(3):
            problem = LiftProblem(env.world, lifts.scenarios[i], 0.5)
            assert problem.state_code(problem.q_start) == VALID
            np.testing.assert_allclose(problem.q_start, lifts.q_start[i], atol=1e-12)  # the file's is the env's
            row = problem.row
            np.testing.assert_allclose(site_hook(env.world, row, problem.q_start), lifts.scenarios[i].start,
                                       atol=1e-9)


def test_issue16_planning_kernels_agree_with_the_env_s_in_every_case_of_one_process() -> None:
    # numba names compiled functions after a per-process counter of record types: with one record type per site,
    # case 3's checks loaded from the cache after case 1's saw other boxes. The planning kernels take one padded
    # record type; their clearance equals the env's own kernel's for random poses of every case, in one process.
    from robocrane.env.sweep import gaps_many
    from robocrane.planning import benchmark_scenarios
    from robocrane.planning.plan import lift_env
    from robocrane.planning.validity import path_clearance

    rng = np.random.default_rng(16)
    lo, hi = CRANE.limits.lower, CRANE.limits.upper
    for case in (1, 3, 2, 4, 1):
        env = lift_env(case)
        problem = LiftProblem(env.world, benchmark_scenarios(case).scenarios[0], 0.5)
        w = env.world
        q = lo + rng.random((64, 7)) * (hi - lo)
        n = len(q)
        env_gaps = gaps_many(w.geometry, w.params, w.setups, np.full(n, problem.row), q,
                             np.broadcast_to(problem.others_lo, (n, 2, 3)).copy(),
                             np.broadcast_to(problem.others_hi, (n, 2, 3)).copy(), np.empty((n, 3))).min(axis=1)
        mine = [path_clearance(w.geometry, w.params, problem.setups, problem.row, problem.others_lo,
                               problem.others_hi, q[i:i + 1], 0.02) for i in range(n)]
        np.testing.assert_array_equal(mine, env_gaps)
