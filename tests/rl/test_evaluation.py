"""evaluate_vector on constructed episodes: xi_ac, success and the failure breakdown by hand (issue 20).

Four scripted environments, one scenario each, driven by a scripted actor whose actions depend on
(environment, step) only. Every action is a binary fraction, so the float32 actions are exact and the
hand-computed figures below hold to rounding:

=====  =======  ===========================================  ==========================  ===========
env    steps    actions                                      mean |a| per step            outcome
=====  =======  ===========================================  ==========================  ===========
0      2        [0.5, -0.25, 0], [1, 1, -1]                  0.25, 1 -> 0.625             success
1      4        [0.25, 0.5, -0.75] x 4                       0.5 x 4 -> 0.5               timeout
2      1        [0, 0, 0.75]                                 0.25 -> 0.25                 collision
3      3        [0.125] x 3, [0.5] x 3, [0.75, 0, 0]          0.125, 0.5, 0.25 -> 7/24     working space
=====  =======  ===========================================  ==========================  ===========

xi_ac (the mean over scenarios of each scenario's mean, in metres) = (0.625 + 0.5 + 0.25 + 7/24) / 4
= 5/12 per unit action; the pooled reading 1/(sum n) * sum |a| would give (0.25 + 1 + 2 + 0.25 + 0.875) / 10.
After its episode, an environment keeps being stepped (the others run on) with actions of 1 on every
axis: they must not count.
"""

from __future__ import annotations

import functools
import math
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

pytest.importorskip("torch")

from gymnasium.vector import AutoresetMode, SyncVectorEnv  # noqa: E402

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.rl.evaluation import EvalResult, evaluate, evaluate_vector  # noqa: E402

SCRIPT = {
    0: [[0.5, -0.25, 0.0], [1.0, 1.0, -1.0]],
    1: [[0.25, 0.5, -0.75]] * 4,
    2: [[0.0, 0.0, 0.75]],
    3: [[0.125] * 3, [0.5] * 3, [0.75, 0.0, 0.0]],
}
ENDINGS = {0: "success", 1: "timeout", 2: "collision", 3: "out_of_workspace"}
XI_AC_PER_UNIT = (0.625 + 0.5 + 0.25 + 7 / 24) / 4


class ScriptedActor:
    """Plays SCRIPT by (environment, step) in the first episode, full actions on every axis after it."""

    def act(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        assert deterministic
        out = []
        for env_id, k, episode in np.asarray(obs).astype(int):
            out.append(SCRIPT[env_id][k] if episode == 0 and k < len(SCRIPT[env_id]) else [1.0, 1.0, 1.0])
        return np.array(out, dtype=np.float32)


def scripted_envs(make_scripted_env, mode: AutoresetMode = AutoresetMode.NEXT_STEP,
                  cls: type[SyncVectorEnv] = SyncVectorEnv) -> SyncVectorEnv:
    return cls([functools.partial(make_scripted_env, i, len(SCRIPT[i]), 1.0, ENDINGS[i]) for i in SCRIPT],
               autoreset_mode=mode)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_xi_ac_and_outcomes_match_the_hand_computation(make_scripted_env, mode):
    result = evaluate_vector(ScriptedActor(), scripted_envs(make_scripted_env, mode), seed=0, step_size=2.0, case=3)
    assert result == EvalResult(case=3, episodes=4, success=0.25, xi_ac=pytest.approx(2.0 * XI_AC_PER_UNIT),
                                collision=0.25, working_space=0.25, timeout=0.25, mean_length=2.5)
    assert XI_AC_PER_UNIT == pytest.approx(5 / 12)


def test_xi_ac_reads_the_step_size_from_the_env(make_scripted_env):
    class WithStepSize(SyncVectorEnv):
        step_size = 0.5

    class WithDynamics(SyncVectorEnv):
        dynamics = SimpleNamespace(step_size=np.array([1.0, 2.0, 3.0]))  # the mean, 2 m, is used

    plain = evaluate_vector(ScriptedActor(), scripted_envs(make_scripted_env), seed=0)
    assert plain.xi_ac == pytest.approx(XI_AC_PER_UNIT)  # no step size: action units
    sized = evaluate_vector(ScriptedActor(), scripted_envs(make_scripted_env, cls=WithStepSize), seed=0)
    assert sized.xi_ac == pytest.approx(0.5 * XI_AC_PER_UNIT)
    dynamic = evaluate_vector(ScriptedActor(), scripted_envs(make_scripted_env, cls=WithDynamics), seed=0)
    assert dynamic.xi_ac == pytest.approx(2.0 * XI_AC_PER_UNIT)


def test_an_unexplained_termination_counts_in_no_failure_column(make_scripted_env):
    envs = SyncVectorEnv([functools.partial(make_scripted_env, 0, 2, 1.0, "other")])
    result = evaluate_vector(ScriptedActor(), envs, seed=0)
    assert (result.success, result.timeout, result.collision, result.working_space) == (0.0, 0.0, 0.0, 0.0)
    assert result.mean_length == 2.0


def test_to_dict_has_every_field(make_scripted_env):
    result = evaluate_vector(ScriptedActor(), scripted_envs(make_scripted_env), seed=0, case=1)
    assert list(result.to_dict()) == ["case", "episodes", "success", "xi_ac", "collision", "working_space",
                                      "timeout", "mean_length"]
    assert result.to_dict()["xi_ac"] == result.xi_ac


@pytest.mark.parametrize("episodes", [0, -1, True, 2.0, "10"])
def test_evaluate_refuses_a_bad_episode_count(episodes):
    with pytest.raises(InvalidInputError, match="episodes must be a positive integer"):
        evaluate(None, case=1, episodes=episodes)  # type: ignore[arg-type]


def test_xi_ac_of_a_zero_action_policy_is_zero(make_scripted_env):
    class Still:
        def act(self, obs: Any, deterministic: bool = True) -> np.ndarray:
            return np.zeros((len(obs), 3), dtype=np.float32)

    result = evaluate_vector(Still(), scripted_envs(make_scripted_env), seed=0, step_size=2.0)
    assert result.xi_ac == 0.0 and not math.isnan(result.mean_length)


def test_evaluate_runs_the_pools_first_scenarios_in_order_or_draws_them_by_seed():
    from robocrane.rl.evaluation import pool_vec
    from robocrane.rl.shipped import shipped_policy

    policy = shipped_policy(1)
    one = evaluate(policy, case=1, episodes=1, pool="validation")
    assert one.episodes == 1 and one.case == 1
    pair = evaluate(policy, case=1, episodes=2, pool="validation")
    assert pair == evaluate_vector(policy, pool_vec(1, 2, "validation", "crane"), None, case=1)
    envs = pool_vec(1, 2, "validation", "crane")
    envs.reset(seed=5, options={"scenario": np.arange(2)})
    assert np.array_equal(envs.state["target"], envs.pool.target[:2])  # in order: the pool's first two
    drawn = evaluate(policy, case=1, episodes=2, pool="validation", seed=11)
    assert drawn == evaluate_vector(policy, pool_vec(1, 2, "validation", "crane"), 11, case=1)


def test_evaluate_defaults_to_the_1000_scenarios_of_the_test_pool():
    import inspect

    parameters = inspect.signature(evaluate).parameters
    assert (parameters["episodes"].default, parameters["pool"].default, parameters["seed"].default) == \
        (1000, "test", None)


def test_evaluate_refuses_more_episodes_than_the_pool_holds_and_unknown_pools():
    from robocrane.rl.shipped import shipped_policy

    with pytest.raises(InvalidInputError, match="the test pool has 1000 scenarios"):
        evaluate(shipped_policy(1), case=1, episodes=1001)
    with pytest.raises(InvalidInputError, match="pool must be one of training, validation, test"):
        evaluate(shipped_policy(1), case=1, episodes=1, pool="held-out")


@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_the_three_pools_share_no_scenario(case):
    from robocrane.rl.evaluation import pool_vec
    from robocrane.rl.pools import POOL_SCENARIOS, POOLS, TRAINING_SCENARIOS

    pools = {name: pool_vec(case, 1, name).pool for name in POOLS}
    assert len(pools["training"]) == TRAINING_SCENARIOS
    assert len(pools["validation"]) == len(pools["test"]) == POOL_SCENARIOS
    rows = {name: {(int(p.setup_row[i]), *np.round(p.start[i], 9), *np.round(p.target[i], 9)) for i in range(len(p))}
            for name, p in pools.items()}
    assert all(len(r) == len(pools[name]) for name, r in rows.items())  # no repeats inside a pool
    assert not rows["training"] & rows["validation"]
    assert not rows["training"] & rows["test"]
    assert not rows["validation"] & rows["test"]
