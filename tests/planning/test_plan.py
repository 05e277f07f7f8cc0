"""``plan``: every planner on a few published lifts of every case, and its bad input as one clear error."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from robocrane.errors import InvalidInputError
from robocrane.planning import PLANNERS, benchmark_scenarios, plan
from robocrane.planning.plan import lift_env
from robocrane.planning.problem import LiftProblem
from robocrane.planning.validity import VALID

pytest.importorskip("torch")

LIMITS = {"ppo-i": 5.0, "scripted": 5.0, "rrtconnect": 0.5, "rrtstar": 0.3, "bitstar": 0.3}


@pytest.mark.parametrize("planner", PLANNERS)
def test_each_planner_on_two_lifts_per_case(planner: str) -> None:
    if planner in ("rrtconnect", "rrtstar", "bitstar"):
        pytest.importorskip("ompl")
    for case in (1, 2, 3, 4):
        env, lifts = lift_env(case), benchmark_scenarios(case)
        for i in range(2):
            result = plan(case, i, planner, LIMITS[planner], seed=0)
            problem = LiftProblem(env.world, lifts.scenarios[i], env.dynamics.goal_tolerance)
            assert result.planner == planner and result.case == case
            assert result.q_path.shape[1] == 7 and result.hook_path.shape == (len(result.q_path), 3)
            np.testing.assert_allclose(result.q_path[0], lifts.q_start[i], atol=1e-12)
            assert 0.0 < result.planning_time_s < LIMITS[planner] * 1.2 + 2.0
            if result.success:
                assert problem.path_code(result.q_path) == (VALID, -1) and problem.arrives(result.q_path)
            if planner == "scripted":  # every published lift was solved by the scripted planner when drawn
                assert result.success, result.reason


def test_ppo_i_follows_the_env_rollout_of_the_shipped_policy() -> None:
    from robocrane.env import CraneLiftEnv
    from robocrane.rl.shipped import shipped_policy

    policy = shipped_policy(3)
    env = CraneLiftEnv(case=3, observation=policy.config.observation)  # the states the policy was trained on
    scenario = benchmark_scenarios(3).scenarios[4]
    obs, info = env.reset(options={"scenario": scenario})
    rows = [info["q"]]
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy.act(obs))
        rows.append(info["q"])
        done = terminated or truncated
    expected = np.array(rows)
    expected = expected[np.concatenate([[True], np.any(expected[1:] != expected[:-1], axis=1)])]
    result = plan(3, 4, "ppo-i")
    np.testing.assert_array_equal(result.q_path, expected)
    assert result.success == bool(info["is_success"])


def test_ppo_i_samples_its_policy_again_after_the_mean_fails_and_repeats_for_a_seed() -> None:
    from robocrane.planning.rollout import rollout
    from robocrane.rl.shipped import shipped_policy

    policy = shipped_policy(2)
    env = lift_env(2, policy.config.observation)
    scenario = benchmark_scenarios(2).scenarios[26]  # the lift the policy's mean collides on
    mean_alone = rollout(env, env.reset(options={"scenario": scenario}), policy.act, 5.0, time.perf_counter())
    assert not mean_alone[0] and mean_alone[2].startswith("collision")
    result = plan(2, 26, "ppo-i", seed=0)
    assert result.success and "(attempt " in result.reason and mean_alone[2] in result.reason
    problem = LiftProblem(env.world, scenario, env.dynamics.goal_tolerance)
    assert problem.path_code(result.q_path) == (VALID, -1) and problem.arrives(result.q_path)
    np.testing.assert_array_equal(plan(2, 26, "ppo-i", seed=0).q_path, result.q_path)
    assert not np.array_equal(plan(2, 26, "ppo-i", seed=5).q_path, result.q_path)


def test_ppo_i_stops_its_attempts_at_the_time_limit() -> None:
    result = plan(2, 26, "ppo-i", time_limit=1e-4)
    assert not result.success and "stopped at the time limit (0.0001 s)" in result.reason
    assert result.planning_time_s < 0.05


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"planner": "rrt"}, "unknown planner 'rrt'; the planners are ppo-i, scripted, rrtconnect, rrtstar, bitstar"),
    ({"time_limit": -1.0}, "time_limit must be a positive finite number of seconds, got -1.0"),
    ({"time_limit": 0}, "time_limit must be a positive finite number of seconds, got 0"),
    ({"time_limit": math.nan}, "time_limit must be a positive finite number of seconds, got nan"),
    ({"time_limit": math.inf}, "time_limit must be a positive finite number of seconds, got inf"),
    ({"time_limit": True}, "time_limit must be a positive finite number of seconds, got True"),
    ({"case": 5}, "unknown case 5; the cases are 1, 2, 3, 4"),
    ({"case": True}, "unknown case True; the cases are 1, 2, 3, 4"),
    ({"case": "1"}, "unknown case '1'; the cases are 1, 2, 3, 4"),
    ({"scenario": 100}, "scenario must be an index in [0, 100) of case 1's lifts, got 100"),
    ({"scenario": "0"}, "scenario must be a Scenario or an index of the benchmark's lifts, got '0'"),
    ({"seed": -1}, "seed must be None or a non-negative integer, got -1"),
])
def test_bad_input_is_one_clear_error(kwargs: dict, message: str) -> None:
    args = {"case": 1, "scenario": 0, "planner": "scripted", "time_limit": 1.0, "seed": 0, **kwargs}
    with pytest.raises(InvalidInputError) as err:
        plan(**args)
    assert str(err.value) == message
