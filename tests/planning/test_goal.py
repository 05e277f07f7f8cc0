"""The goal set: valid configurations whose hook is on the target, by the kinematics' own FK."""

from __future__ import annotations

import numpy as np

from robocrane.planning import benchmark_scenarios
from robocrane.planning.plan import lift_env
from robocrane.planning.problem import LiftProblem
from robocrane.planning.validity import VALID
from tests.planning.conftest import CRANE, site_hook


def test_every_goal_puts_the_hook_on_the_target_within_the_limits() -> None:
    for case in (1, 2, 3, 4):
        env, lifts = lift_env(case), benchmark_scenarios(case)
        for i in range(5):
            problem = LiftProblem(env.world, lifts.scenarios[i], 0.5)
            goals = problem.goals()
            assert len(goals) >= 1
            for q in goals:
                np.testing.assert_allclose(site_hook(env.world, problem.row, q), problem.target, atol=1e-7)
                assert np.all(q >= CRANE.limits.lower) and np.all(q <= CRANE.limits.upper)
                assert problem.state_code(q) == VALID
                assert problem.arrives(q[None])
            # sequential telescoping: a telescope extends only once the one before it is out
            ext = goals[:, 3:] - CRANE.limits.lower[3:]
            span = CRANE.limits.upper[3:] - CRANE.limits.lower[3:]
            for j in range(1, 4):
                assert np.all((ext[:, j] == 0.0) | np.isclose(ext[:, j - 1], span[j - 1]))
