"""OMPL's planners through the env's rules: a real run around a wall, each planner on published lifts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.env.scenarios import Scenario
from robocrane.env.sweep import RESOLUTION_M
from robocrane.planning.problem import LiftProblem
from robocrane.planning.validity import VALID
from tests.planning.conftest import container_overlaps, site_hook

pytest.importorskip("ompl")

from robocrane.planning.ompl_planners import OMPL_PLANNERS, ompl_plan, prepare, reduced  # noqa: E402


def test_rrtconnect_goes_around_a_thin_wall_that_the_straight_motion_crosses(walled) -> None:  # noqa: ANN001
    w = walled.world
    h0, h1 = site_hook(w, 0, walled.q0), site_hook(w, 0, walled.q1)
    scenario = Scenario(setup=w.setup_ids[0], start=tuple(h0), target=tuple(h1), others=((-900.0, -900.0, 0.25),
                                                                                         (-950.0, -900.0, 0.25)))
    problem = LiftProblem(w, scenario, 0.5)
    prepare(problem)  # the kernels' first compile (a fresh clone's cache is empty) is not the planner's time
    success, q, _ = ompl_plan(problem, "rrtconnect", 2.0, 0)
    assert success
    assert problem.path_code(q) == (VALID, -1) and problem.arrives(q)
    # the reference: densely sampled containers of the planned path (FK, interval arithmetic) overlap the wall at
    # most where a corner is grazed, over less hook travel than the swept check's resolution (docs/env.md; the
    # planner's seed is the process's first, so which path it finds depends on the tests run before)
    s = np.linspace(0.0, 1.0, 2001)[:, None]
    for a, b in zip(q[:-1], q[1:], strict=True):
        hooks = np.array([site_hook(w, problem.row, qs) for qs in a + s * (b - a)])
        inside = np.array([container_overlaps(w, h, walled.lo, walled.hi) for h in hooks])
        runs = np.flatnonzero(np.diff(np.concatenate([[0], inside.astype(int), [0]])))
        for first, end in zip(runs[::2], runs[1::2], strict=True):
            travel = np.linalg.norm(np.diff(hooks[max(first - 1, 0):end + 1], axis=0), axis=1).sum()
            assert travel < RESOLUTION_M


@pytest.mark.parametrize("planner", list(OMPL_PLANNERS))
def test_each_ompl_planner_plans_published_lifts_that_replay_valid(planner: str) -> None:
    from robocrane.planning import benchmark_scenarios
    from robocrane.planning.plan import lift_env

    solved = 0
    for case in (1, 2, 3, 4):
        env, lifts = lift_env(case), benchmark_scenarios(case)
        problem = LiftProblem(env.world, lifts.scenarios[0], env.dynamics.goal_tolerance)
        prepare(problem)
        success, q, reason = ompl_plan(problem, planner, 0.4, 0)
        np.testing.assert_array_equal(q[0], problem.q_start)
        if success:
            solved += 1
            assert problem.path_code(q) == (VALID, -1) and problem.arrives(q), reason
        else:
            assert len(q) == 1 and "found no path" in reason
    assert solved >= 2


def test_reduced_coordinates_sum_the_telescopes() -> None:
    q = np.array([0.5, -0.25, 1.0, 4.0, 1.0, 0.5, 0.25])
    np.testing.assert_allclose(reduced(q), [0.5, -0.25, 1.0, 5.75])
    assert math.isclose(float(reduced(q[None])[0, 3]), 5.75)
