"""CraneLiftEnv: gymnasium's checker, the 14 states by hand, episode ends, seeding, input errors."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import robocrane.env as renv
from robocrane.env import CraneLiftEnv, Scenario
from robocrane.errors import InvalidInputError

# Case 1, setup 1: the crane stands at (6, -4); numbers of robocrane/env/sites/case1.toml
CENTER = np.array([18.0, 7.5, 12.0])
SCALE = np.array([43.0, 32.5, 12.0])
START = (4.0, -14.0, 5.0)           # container bottom 2 m above the ground
TARGET = (3.0, 1.25, 9.5)           # over slot (row 5, column 0) of storey 3
OTHERS = ((12.0, -19.0, 1.5), (0.0, -19.0, 1.5))
SCENARIO = Scenario(setup=1, start=START, target=TARGET, others=OTHERS)


@pytest.fixture(scope="module")
def env() -> CraneLiftEnv:
    return CraneLiftEnv(case=1)


def test_check_env_passes_without_warnings() -> None:
    made = gym.make(renv.ENV_ID, case=1, disable_env_checker=True).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(made)
    assert [str(w.message) for w in caught] == []


def test_spaces(env: CraneLiftEnv) -> None:
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
    assert env.observation_space.shape == (14,) and env.observation_space.dtype == np.float32
    assert np.all(np.isfinite(env.observation_space.low)) and np.all(np.isfinite(env.observation_space.high))


def test_observation_is_the_14_states_by_hand(env: CraneLiftEnv) -> None:
    obs, info = env.reset(options={"scenario": SCENARIO})
    start, target = np.array(START), np.array(TARGET)
    u = (target - start) / np.linalg.norm(target - start)
    # nearest object: the ground, 2 m below the container (the container at (0, -19) is 2.5 m away in y)
    expected = np.concatenate([(start - CENTER) / SCALE, (target - CENTER) / SCALE, u, u, [1.0, 2.0 / 6.0]])
    np.testing.assert_allclose(obs, expected.astype(np.float32), rtol=0, atol=1e-7)
    assert obs.dtype == np.float32 and info["clearance"] == pytest.approx(2.0)
    obs, *_ = env.step(np.array([0.0, 0.0, 0.5], dtype=np.float32))
    hook = start + [0.0, 0.0, 0.5]
    d = np.linalg.norm(target - hook)
    expected = np.concatenate([(hook - CENTER) / SCALE, (target - CENTER) / SCALE, (target - hook) / d, u,
                               [d / np.linalg.norm(target - start), 2.5 / 6.0]])
    np.testing.assert_allclose(obs, expected.astype(np.float32), rtol=0, atol=1e-7)


def test_lidar_sees_the_nearest_other_container() -> None:
    # 2.5 m higher the ground is 4.5 m below; the container at (0, -19) overlaps in x and is 2.5 m off in y
    # and 1.5 m below (its top at 3 m, ours at 4.5 m); the one at (12, -19) is also 2 m off in x
    env = CraneLiftEnv(case=1, booms="none")  # the booms are nearer (next test)
    env.reset(options={"scenario": Scenario(1, (4.0, -14.0, 7.5), TARGET, OTHERS)})
    assert env.clear == pytest.approx(math.hypot(2.5, 1.5))
    assert env.observation()[13] == pytest.approx(math.hypot(2.5, 1.5) / 6.0, abs=1e-7)


def test_lidar_sees_the_booms(env: CraneLiftEnv, coal_segment_box_distance) -> None:
    # A start 4.5 m higher with both booms counted: the nearest object is now the crane's own boom (the
    # containers and the ground are farther than 4 m). Its distance is computed here from the joint values in
    # info, the closed-form FK and coal.
    _, info = env.reset(options={"scenario": Scenario(1, (4.0, -14.0, 12.0), TARGET, OTHERS)})
    w, q = env.world, info["q"]
    base = w.site.setups[0].base
    pivot = base.site_from_crane(np.array([0.0, 0.0, w.crane.l1]))
    knuckle = base.site_from_crane(w.crane.chain.frames(q)[3][:3, 3])  # DH frame 3 sits at the knuckle
    tip = np.array(env.hook) + [0.0, 0.0, w.rope_length]
    r = w.boom_half_width
    lo = np.array(env.hook) - [*w.half[:2], w.size[2]] - r
    hi = np.array(env.hook) + [*w.half[:2], 0.0] + r
    best = min(coal_segment_box_distance(pivot, knuckle, lo, hi), coal_segment_box_distance(knuckle, tip, lo, hi))
    assert 0.0 < best < 4.0
    assert env.clear == pytest.approx(best, abs=1e-6)
    assert env.observation()[13] == pytest.approx(best / 6.0, abs=1e-6)


def test_info_carries_an_executable_configuration(env: CraneLiftEnv) -> None:
    env.reset(options={"scenario": SCENARIO})
    _, _, _, _, info = env.step(np.array([0.3, -0.2, 0.4], dtype=np.float32))
    q = info["q"]
    assert q.shape == (7,)
    env.world.crane.check_limits(q)  # within the joint limits
    tip = env.world.site.setups[0].base.site_from_crane(env.world.crane.position(q))
    np.testing.assert_allclose(tip, np.array(env.hook) + [0.0, 0.0, env.world.rope_length], atol=1e-9)
    assert set(info) >= {"is_success", "q", "collision", "out_of_workspace", "clearance", "distance", "setup"}


def test_seeded_rollouts_are_identical() -> None:
    a, b = CraneLiftEnv(case=3), CraneLiftEnv(case=3)
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, (120, 3)).astype(np.float32)
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    np.testing.assert_array_equal(oa, ob)
    for act in actions:
        ra, rb = a.step(act), b.step(act)
        np.testing.assert_array_equal(ra[0], rb[0])
        assert ra[1:4] == rb[1:4]
        if ra[2] or ra[3]:
            oa, _ = a.reset()
            ob, _ = b.reset()
            np.testing.assert_array_equal(oa, ob)
    assert not np.array_equal(a.reset(seed=1)[0], a.reset(seed=2)[0])


def test_step_after_the_end_and_bad_actions(env: CraneLiftEnv) -> None:
    env.reset(options={"scenario": Scenario(1, (4.0, -14.0, 4.0), TARGET, OTHERS)})
    *_, terminated, _, info = env.step(np.array([0.0, 0.0, -1.0]))
    assert terminated and info["collision"]
    with pytest.raises(InvalidInputError, match="call reset"):
        env.step(np.zeros(3))
    env.reset(seed=0)
    with pytest.raises(InvalidInputError, match="finite"):
        env.step(np.array([np.nan, 0.0, 0.0]))
    with pytest.raises(InvalidInputError, match="3 numbers"):
        env.step([1.0, 2.0])


def test_bad_reset_options(env: CraneLiftEnv) -> None:
    with pytest.raises(InvalidInputError, match="pool index"):
        env.reset(options={"scenario": len(env.pool)})
    with pytest.raises(InvalidInputError, match="no setup 9"):
        env.reset(options={"scenario": Scenario(9, START, TARGET, OTHERS)})
    with pytest.raises(InvalidInputError, match="at least 1.0 m"):
        env.reset(options={"scenario": Scenario(1, START, START, OTHERS)})
    with pytest.raises(InvalidInputError, match="cannot reach the start"):
        env.reset(options={"scenario": Scenario(1, (60.0, 30.0, 5.0), TARGET, OTHERS)})


def test_constructor_errors() -> None:
    with pytest.raises(InvalidInputError, match="case must be one of 1, 2, 3, 4"):
        CraneLiftEnv(case=7)
    with pytest.raises(InvalidInputError, match="step_size"):
        CraneLiftEnv(step_size=0.0)
    with pytest.raises(InvalidInputError, match="max_steps"):
        CraneLiftEnv(max_steps=0)
    with pytest.raises(InvalidInputError, match="render_mode"):
        CraneLiftEnv(render_mode="human")


def test_render_rgb_array() -> None:
    env = CraneLiftEnv(case=2, render_mode="rgb_array")
    env.reset(seed=0)
    env.step(np.array([0.0, 0.0, 1.0]))
    image = env.render()
    assert image is not None and image.ndim == 3 and image.shape[2] == 3 and image.dtype == np.uint8
    assert image.std() > 10  # something was drawn


def test_registered_with_gymnasium() -> None:
    made = gym.make(renv.ENV_ID, case=4)
    obs, _ = made.reset(seed=0)
    assert obs.shape == (14,)
    assert isinstance(made.unwrapped, CraneLiftEnv) and made.unwrapped.world.site.case == 4


def test_scenario_set_is_the_episodes_scenario_after_each_kind_of_reset(env: CraneLiftEnv) -> None:
    for seed in (3, None, None):  # drawn from the pool: the set is the pool row the episode started
        _, info = env.reset(seed=seed)
        row = np.flatnonzero(np.all(env.pool.start == np.array(env.start), axis=1)
                             & np.all(env.pool.target == np.array(env.target), axis=1))
        assert row.size >= 1
        got = env.scenario_set
        np.testing.assert_array_equal(got.start, env.pool.start[row[:1]])
        np.testing.assert_array_equal(got.others, env.pool.others[row[:1]])
        np.testing.assert_array_equal(got.q_start[0], np.array(env.q))
        assert env.world.setup_ids[int(got.setup_row[0])] == info["setup"]
    env.reset(options={"scenario": SCENARIO})  # given: the set is that scenario's
    np.testing.assert_array_equal(env.scenario_set.start[0], START)
    np.testing.assert_array_equal(env.scenario_set.target[0], TARGET)
    env.reset(options={"scenario": 7})  # a pool index
    np.testing.assert_array_equal(env.scenario_set.start, env.pool.start[[7]])
