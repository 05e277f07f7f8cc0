"""Bad input to the lifting environments: one InvalidInputError naming the argument, and no change of state.

Every refused call is made on one environment while a twin that never saw it takes the same valid calls;
afterwards both must step on identically (observations, rewards and flags bit for bit).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from robocrane.env import CraneLiftEnv, Scenario, make_vec
from robocrane.env.vector_env import CraneLiftVectorEnv
from robocrane.errors import InvalidInputError

# Case 1, setup 1 (robocrane/env/sites/case1.toml), as in test_crane_env.py
START = (4.0, -14.0, 5.0)
TARGET = (3.0, 1.25, 9.5)
OTHERS = ((12.0, -19.0, 1.5), (0.0, -19.0, 1.5))
ACTIONS = np.array([[0.3, -0.2, 1.0], [1.0, 0.4, 0.1], [-0.5, 1.0, 0.2], [0.0, 0.9, -0.3]])


@pytest.fixture(scope="module")
def pair() -> tuple[CraneLiftEnv, CraneLiftEnv]:
    return CraneLiftEnv(case=1, pool_size=32), CraneLiftEnv(case=1, pool_size=32)


@pytest.fixture(scope="module")
def vec_pair() -> tuple[CraneLiftVectorEnv, CraneLiftVectorEnv]:
    return make_vec(num_envs=3, pool_size=32), make_vec(num_envs=3, pool_size=32)


def _state(env: CraneLiftEnv) -> tuple[Any, ...]:
    return (env.hook, env.start, env.target, env.q, env.v_tdm, env.steps, env.d, env.d0, env.clear, env.setup_row,
            env.others.tolist(), env._done, env.episode_id, list(env.path), env.scenario_set.start.tolist(),
            env.np_random.bit_generator.state)


def _same_rollout(env: Any, twin: Any, actions: np.ndarray) -> None:
    for action in actions:
        got, want = env.step(action), twin.step(action)
        for g, w in zip(got[:4], want[:4], strict=True):
            np.testing.assert_array_equal(g, w)
        if isinstance(env, CraneLiftEnv) and (got[2] or got[3]):
            break


def _refused(call: Callable[[], object], match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        call()


BAD_RESETS: dict[str, tuple[dict[str, Any], str]] = {
    "start at target": ({"options": {"scenario": Scenario(1, START, START, OTHERS)}}, "at least 1.0 m"),
    "options an int": ({"options": 5}, "options must be None or a dict"),
    "options a list": ({"options": ["scenario"]}, "options must be None or a dict"),
    "unknown option key": ({"options": {"scenari": 0}}, "options.*'scenari'.*accepted.*'scenario'"),
    "others None": ({"options": {"scenario": Scenario(1, START, TARGET, None)}}, "scenario.others"),  # type: ignore[arg-type]
    "others 5": ({"options": {"scenario": Scenario(1, START, TARGET, 5)}}, "scenario.others"),  # type: ignore[arg-type]
    "start text": ({"options": {"scenario": Scenario(1, ("4", "-14", "5"), TARGET, OTHERS)}},  # type: ignore[arg-type]
                   "scenario.start"),
    "setup a float": ({"options": {"scenario": Scenario(1.5, START, TARGET, OTHERS)}}, "scenario.setup"),  # type: ignore[arg-type]
    "variant text": ({"options": {"scenario": Scenario(1, START, TARGET, OTHERS, "x")}}, "scenario.variant"),  # type: ignore[arg-type]
    "target outside the workspace": ({"options": {"scenario": Scenario(1, START, (1e6, 1e6, 1e6), OTHERS)}},
                                     r"scenario.target .* outside the site's workspace"),
    "start outside the workspace": ({"options": {"scenario": Scenario(1, (4.0, -14.0, 1e3), TARGET, OTHERS)}},
                                    r"scenario.start .* outside the site's workspace"),
    "seed negative": ({"seed": -1}, "seed must be None or a non-negative integer"),
    "seed text": ({"seed": "a"}, "seed must be None or a non-negative integer"),
    "seed float": ({"seed": 1.5}, "seed must be None or a non-negative integer"),
    "seed bool": ({"seed": True}, "seed must be None or a non-negative integer"),
    "seed numpy negative": ({"seed": np.int64(-3)}, "seed must be None or a non-negative integer"),
    "bad seed with a good scenario": ({"seed": -1, "options": {"scenario": 0}}, "seed"),
}


@pytest.mark.parametrize("name", list(BAD_RESETS))
def test_a_refused_reset_changes_nothing(pair: tuple[CraneLiftEnv, CraneLiftEnv], name: str) -> None:
    env, twin = pair
    kwargs, match = BAD_RESETS[name]
    for e in pair:
        e.reset(seed=11)
        e.step(ACTIONS[0])
    before = _state(env)
    _refused(lambda: env.reset(**kwargs), match)
    assert _state(env) == before
    _same_rollout(env, twin, ACTIONS[1:])
    for e in pair:  # the next draws of the generator are the same too
        e.reset()
    _same_rollout(env, twin, ACTIONS)


def test_numpy_integer_seeds_are_seeds(pair: tuple[CraneLiftEnv, CraneLiftEnv]) -> None:
    env, twin = pair
    obs, _ = env.reset(seed=np.int64(4))
    want, _ = twin.reset(seed=4)
    np.testing.assert_array_equal(obs, want)
    _same_rollout(env, twin, ACTIONS)


BAD_ACTIONS: dict[str, Any] = {
    "str array": np.array(["1", "2", "3"]),
    "object array with None": np.array([None, 0, 0], dtype=object),
    "object array with text": np.array(["1", 0, 0], dtype=object),
    "complex array": np.zeros(3, dtype=complex),
    "complex list": [np.complex128(1j), 0.0, 0.0],
    "datetime64 array": np.array(["2020-01-01"] * 3, dtype="datetime64[D]"),
    "timedelta64 array": np.zeros(3, dtype="timedelta64[s]"),
    "numeric text list": ["1", "2", "3"],
    "nan": np.array([np.nan, 0.0, 0.0]),
    "inf": np.array([0.0, np.inf, 0.0], dtype=np.float32),
    "2 values": [0.0, 0.0],
    "dict": {"x": 1},
    "None": None,
}


@pytest.mark.parametrize("name", list(BAD_ACTIONS))
def test_a_refused_action_changes_nothing(pair: tuple[CraneLiftEnv, CraneLiftEnv], name: str) -> None:
    env, twin = pair
    for e in pair:
        e.reset(seed=5)
        e.step(ACTIONS[0])
    before = _state(env)
    _refused(lambda: env.step(BAD_ACTIONS[name]), "action")
    assert _state(env) == before
    _same_rollout(env, twin, ACTIONS[1:])


def test_integer_and_float32_actions_step_as_float64(pair: tuple[CraneLiftEnv, CraneLiftEnv]) -> None:
    env, twin = pair
    for e in pair:
        e.reset(seed=6)
    for ints in ([0, 1, 1], [1, 0, 0], [0, 0, 1]):
        got, want = env.step(np.array(ints)), twin.step(np.array(ints, dtype=np.float64))
        for g, w in zip(got[:4], want[:4], strict=True):
            np.testing.assert_array_equal(g, w)
        if got[2] or got[3]:
            break
    for e in pair:
        e.reset(seed=6)
    _same_rollout(env, twin, ACTIONS.astype(np.float32))


def test_gym_make_refuses_text_actions() -> None:
    env = gym.make("robocrane/CraneLift-v2", case=1, pool_size=32)
    env.reset(seed=0)
    env.step(np.zeros(3, dtype=np.float32))  # past the passive checker's first step
    _refused(lambda: env.step(np.array(["a", "b", "c"])), "action")
    _refused(lambda: env.step(np.zeros(3, dtype=complex)), "action")
    env.close()


@pytest.mark.parametrize("pool_seed", ["a", math.nan, None, -1, 1.5, True, np.float64(0.0), "0"])
def test_bad_pool_seeds(pool_seed: Any) -> None:
    _refused(lambda: CraneLiftEnv(case=1, pool_size=32, pool_seed=pool_seed), "pool_seed must be a non-negative")


def test_bad_pool_seed_of_the_vector_env_and_numpy_pool_seeds() -> None:
    _refused(lambda: make_vec(num_envs=3, pool_size=32, pool_seed="x"), "pool_seed must be a non-negative")
    env = CraneLiftEnv(case=1, pool_size=32, pool_seed=np.int64(0))
    np.testing.assert_array_equal(env.pool.start, CraneLiftEnv(case=1, pool_size=32, pool_seed=0).pool.start)


BAD_VECTOR_ACTIONS: dict[str, tuple[Any, str]] = {
    "text": ([["a"] * 3] * 3, "actions must be real numbers"),
    "numeric text": ([["1"] * 3] * 3, "actions must be real numbers"),
    "ragged": ([[0.0, 0.0, 0.0], [0.0, 0.0], [0.0, 0.0, 0.0]], "actions must be"),
    "dict": ({"a": 1}, "actions must be"),
    "complex": (np.zeros((3, 3), dtype=complex), "actions must be real numbers"),
    "datetime64": (np.zeros((3, 3), dtype="datetime64[s]"), "actions must be real numbers"),
    "object with None": (np.array([[None] * 3] * 3, dtype=object), "actions must be"),
    "wrong shape": (np.zeros((2, 3)), r"actions must have shape \(3, 3\).*got shape \(2, 3\)"),
    "nan": (np.full((3, 3), np.nan), r"actions must be finite.*\[0, 0\]"),
    "inf in a list": ([[0.0] * 3, [0.0, 0.0, math.inf], [0.0] * 3], r"actions must be finite.*\[1, 2\]"),
}


@pytest.mark.parametrize("name", list(BAD_VECTOR_ACTIONS))
def test_a_refused_vector_step_changes_nothing(vec_pair: tuple[CraneLiftVectorEnv, CraneLiftVectorEnv],
                                               name: str) -> None:
    v, twin = vec_pair
    actions, match = BAD_VECTOR_ACTIONS[name]
    for e in vec_pair:
        e.reset(seed=2)
    with pytest.raises(InvalidInputError, match=match) as caught:
        v.step(actions)
    if name == "nan":
        assert "got shape (3, 3)" not in str(caught.value)
    _same_rollout(v, twin, np.repeat(ACTIONS[:, None], 3, axis=1))


BAD_VECTOR_RESETS: dict[str, tuple[dict[str, Any], str]] = {
    "seed negative": ({"seed": -5}, "seed must be None, a non-negative integer"),
    "seed float": ({"seed": 1.5}, "seed must be None, a non-negative integer"),
    "seeds text": ({"seed": ["a", "b", "c"]}, r"seed\[0\] must be None or a non-negative integer"),
    "seeds negative": ({"seed": [-1, 0, 1]}, r"seed\[0\] must be None or a non-negative integer"),
    "seeds float": ({"seed": [0, 0, 1.5]}, r"seed\[2\] must be None or a non-negative integer"),
    "seeds too few": ({"seed": [1]}, "seed must be"),
    "options an int": ({"options": 5}, "the vector environment's only reset option is 'scenario'"),
    "options another key": ({"options": {"scenari": [0, 1, 2]}}, "only reset option is 'scenario'"),
    "scenario one index": ({"options": {"scenario": 0}}, r"options\['scenario'\] must be 3 pool indices in \[0, 32\)"),
    "scenario too few": ({"options": {"scenario": [0, 1]}}, r"must be 3 pool indices"),
    "scenario beyond the pool": ({"options": {"scenario": [0, 1, 32]}}, r"must be 3 pool indices"),
    "scenario negative": ({"options": {"scenario": [0, -1, 2]}}, r"must be 3 pool indices"),
    "scenario floats": ({"options": {"scenario": [0.0, 1.0, 2.0]}}, r"must be 3 pool indices"),
}


@pytest.mark.parametrize("name", list(BAD_VECTOR_RESETS))
def test_a_refused_vector_reset_changes_nothing(vec_pair: tuple[CraneLiftVectorEnv, CraneLiftVectorEnv],
                                                name: str) -> None:
    v, twin = vec_pair
    kwargs, match = BAD_VECTOR_RESETS[name]
    for e in vec_pair:
        e.reset(seed=[3, 0, 4])
        e.step(np.zeros((3, 3)))
    _refused(lambda: v.reset(**kwargs), match)
    _same_rollout(v, twin, np.repeat(ACTIONS[:, None], 3, axis=1))


def test_make_vec_refuses_a_negative_seed() -> None:
    _refused(lambda: make_vec(num_envs=3, pool_size=32, seed=-1), "seed must be None or a non-negative integer")
    _refused(lambda: make_vec(num_envs=3, pool_size=32, seed="a"), "seed must be None or a non-negative integer")


def test_make_vec_refuses_an_unknown_argument() -> None:
    _refused(lambda: make_vec(num_envs=3, pool_size=32, bogus=1), "unknown argument.*bogus.*accepts.*max_steps")
