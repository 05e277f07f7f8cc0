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
