"""The scripted planner: it solves 100 seeded scenarios of every case, and pools hold only solvable ones."""

from __future__ import annotations

import numpy as np
import pytest

import robocrane
from robocrane.env import CraneLiftEnv, Scenario, ScriptedPlanner
from robocrane.env.planner import VARIANTS, solve_variant, waypoints
from robocrane.env.render import run_episode
from robocrane.env.scenarios import from_scenario
from robocrane.env.sites import builtin_site
from robocrane.env.step import LiftDynamics
from robocrane.env.world import LiftWorld

START = (4.0, -14.0, 5.0)
OTHERS = ((12.0, -19.0, 1.5), (0.0, -19.0, 1.5))


@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_planner_solves_100_seeded_scenarios(case: int) -> None:
    env = CraneLiftEnv(case=case)
    planner = ScriptedPlanner(env)
    results = [run_episode(env, planner, seed=seed) for seed in range(100)]
    assert all(r["success"] for r in results), [i for i, r in enumerate(results) if not r["success"]]
    assert max(r["steps"] for r in results) < env.dynamics.max_steps
    setups = {env.reset(seed=s)[1]["setup"] for s in range(100)}
    assert setups == set(env.world.site.case_setups)  # every setup of the case comes up


def test_pool_rows_are_planner_verified() -> None:
    env = CraneLiftEnv(case=2)
    stats = env.pool_stats
    assert stats.solved >= len(env.pool) and stats.valid <= stats.drawn
    assert np.all(env.pool.variant >= 0) and np.all(env.pool.variant < len(VARIANTS))
    assert sum(stats.variants) == len(env.pool)


def test_unsolvable_scenario_is_rejected() -> None:
    world = LiftWorld(builtin_site(1), robocrane.copma510())
    # the target's container would sit inside the storey-2 modules: no path ends there without contact
    bad = from_scenario(world, Scenario(1, START, (9.0, 6.0, 6.0), OTHERS))
    # 0.5 m off the slot centre: clear of the module placed diagonally next to the slot
    good = from_scenario(world, Scenario(1, START, (2.5, 0.75, 9.5), OTHERS))
    assert solve_variant(world, LiftDynamics(), bad)[0] == -1
    assert solve_variant(world, LiftDynamics(), good)[0] >= 0


def test_waypoints_lift_traverse_lower() -> None:
    world = LiftWorld(builtin_site(1), robocrane.copma510())
    scen = from_scenario(world, Scenario(1, START, (3.0, 1.25, 9.5), OTHERS))
    for v, (kind, extra) in enumerate(VARIANTS):
        path = waypoints(world, scen, np.array([v]), 1.0)[0]
        assert path[0].tolist() == pytest.approx([4.0, -14.0, 9.5 + extra])  # straight up first
        assert path[-1].tolist() == pytest.approx([3.0, 1.25, 9.5])  # down onto the target last
        traverse = path[1:-1][np.any(path[1:-1] != path[-1], axis=1)]  # without the padding (the target)
        assert np.all(traverse[:, 2] == 9.5 + extra)
        if kind != "line":  # arcs are sampled within one step per axis
            assert np.abs(np.diff(np.vstack([path[:1], traverse]), axis=0)).max() <= 1.0
