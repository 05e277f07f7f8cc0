"""The native vector env: equal to N single envs, gymnasium's next-step autoreset, seeding and spaces."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

from robocrane.env import CraneLiftEnv, CraneLiftVectorEnv, make_vec
from robocrane.errors import InvalidInputError


@pytest.mark.parametrize("case", [2, 3])
def test_vector_env_equals_single_envs(case: int) -> None:
    n, seed = 6, 40
    envs = make_vec(case, n, seed=seed)
    singles = [CraneLiftEnv(case=case) for _ in range(n)]
    obs, info = envs.reset()
    for i, single in enumerate(singles):
        s_obs, s_info = single.reset(seed=seed + i)
        np.testing.assert_allclose(obs[i], s_obs, rtol=0, atol=1e-6)
        assert info["setup"][i] == s_info["setup"]
    rng = np.random.default_rng(case)
    ended_before = np.zeros(n, dtype=bool)
    resets = 0
    for _ in range(150):
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        actions[:, 2] = np.abs(actions[:, 2])  # mostly upward, so that episodes last a few steps
        obs, reward, terminated, truncated, info = envs.step(actions)
        for i, single in enumerate(singles):
            if ended_before[i]:  # next-step autoreset: this step was a reset
                s_obs, _ = single.reset()
                s_reward, s_term, s_trunc = 0.0, False, False
                resets += 1
            else:
                s_obs, s_reward, s_term, s_trunc, s_info = single.step(actions[i])
                np.testing.assert_allclose(info["q"][i], s_info["q"], rtol=0, atol=1e-9)
                assert info["is_success"][i] == s_info["is_success"]
                assert info["collision"][i] == s_info["collision"]
            np.testing.assert_allclose(obs[i], s_obs, rtol=0, atol=1e-6)
            assert reward[i] == pytest.approx(s_reward, abs=1e-9)
            assert (terminated[i], truncated[i]) == (s_term, s_trunc)
        ended_before = terminated | truncated
    assert resets >= 3



def test_many_envs_equal_single_envs() -> None:
    # 384 environments: the batched paths of the step's IK run (more than 16 rows off the closed form's
    # shortcut take one batched search; more than 12 stage-2 rows are solved as arrays), the few-row paths
    # of the small test above do not
    n, seed, case = 384, 11, 3
    envs = make_vec(case, n, seed=seed)
    singles = [CraneLiftEnv(case=case) for _ in range(n)]
    envs.reset()
    for i, single in enumerate(singles):
        single.reset(seed=seed + i)
    rng = np.random.default_rng(5)
    ended = np.zeros(n, dtype=bool)
    for _ in range(40):
        actions = rng.uniform(-1, 1, (n, 3)).astype(np.float32)
        obs, reward, terminated, truncated, info = envs.step(actions)
        for i, single in enumerate(singles):
            if ended[i]:
                s_obs, _ = single.reset()
                s_reward, s_term, s_trunc = 0.0, False, False
            else:
                s_obs, s_reward, s_term, s_trunc, s_info = single.step(actions[i])
                np.testing.assert_allclose(info["q"][i], s_info["q"], rtol=0, atol=1e-9)
            np.testing.assert_allclose(obs[i], s_obs, rtol=0, atol=1e-6)
            assert reward[i] == pytest.approx(s_reward, abs=1e-9)
            assert (terminated[i], truncated[i]) == (s_term, s_trunc)
        ended = terminated | truncated


def test_every_step_is_a_command_the_crane_can_execute() -> None:
    # 256 environments under random actions (every path of the step's IK and of its second stage runs): the
    # joint values of info are within the limits, and the closed-form FK of them, taken to the site by the
    # setup's frame, puts the boom tip rope_length above the hook; a refused move leaves hook and joints.
    n, case = 256, 3
    envs = make_vec(case, n, seed=3)
    world = envs.world
    crane = world.crane
    lower, upper = crane.limits.lower, crane.limits.upper
    _, info = envs.reset()
    rng = np.random.default_rng(8)
    ended = np.zeros(n, dtype=bool)
    hook, q = envs.state["hook"].copy(), info["q"]
    moved_rows = 0
    for _ in range(60):
        obs, _, terminated, truncated, info = envs.step(rng.uniform(-1, 1, (n, 3)).astype(np.float32))
        assert np.all(info["q"] >= lower) and np.all(info["q"] <= upper)
        stepped = ~ended
        refused = stepped & info["out_of_workspace"]
        np.testing.assert_array_equal(info["q"][refused], q[refused])
        np.testing.assert_array_equal(envs.state["hook"][refused], hook[refused])
        moved = stepped & ~info["out_of_workspace"]
        moved_rows += int(moved.sum())
        for i in np.flatnonzero(stepped):
            setup = world.site.setups[world.setup_ids.index(info["setup"][i])]
            tip = setup.base.site_from_crane(crane.position(info["q"][i]))
            np.testing.assert_allclose(tip, envs.state["hook"][i] + [0.0, 0.0, world.rope_length], rtol=0, atol=1e-9)
        ended = terminated | truncated
        hook, q = envs.state["hook"].copy(), info["q"]
    assert moved_rows > 0.8 * 60 * n


def test_autoreset_is_next_step() -> None:
    envs = make_vec(1, 2, seed=0)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    envs.reset()
    down = np.array([[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]], dtype=np.float32)
    _, reward, terminated, _, info = envs.step(down)  # env 0: 1 m above the ground, now on it
    assert terminated[0] and info["collision"][0] and not terminated[1]
    obs, reward, terminated, truncated, _ = envs.step(down)
    assert reward[0] == 0.0 and not terminated[0] and not truncated[0]  # the reset step
    assert obs[0, 12] == 1.0  # a fresh episode: distance ratio 1
    assert envs.state["steps"][0] == 0


def test_spaces_and_info_masks() -> None:
    envs = make_vec(4, 3, seed=1)
    single = CraneLiftEnv(case=4)
    assert envs.single_observation_space == single.observation_space
    assert envs.single_action_space == single.action_space
    assert envs.observation_space.shape == (3, 14) and envs.action_space.shape == (3, 3)
    obs, info = envs.reset()
    assert obs.dtype == np.float32 and envs.observation_space.contains(obs)
    assert info["q"].shape == (3, 7) and info["_q"].all() and info["_is_success"].all()


def test_seeding() -> None:
    a = make_vec(1, 4, seed=7)
    b = CraneLiftVectorEnv(4, case=1)
    np.testing.assert_array_equal(a.reset()[0], b.reset(seed=7)[0])
    assert not np.array_equal(b.reset(seed=8)[0], b.reset(seed=7)[0])
    np.testing.assert_array_equal(b.reset(seed=[7, 8, 9, 10])[0], a.reset(seed=7)[0])  # seed + i


def test_gymnasium_make_vec_entry_point() -> None:
    envs = gym.make_vec("robocrane/CraneLift-v2", num_envs=2, vectorization_mode="vector_entry_point", case=1)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 14)


def test_errors() -> None:
    envs = make_vec(1, 2)
    with pytest.raises(InvalidInputError, match="before reset"):
        envs.step(np.zeros((2, 3)))
    envs.reset(seed=0)
    with pytest.raises(InvalidInputError, match=r"shape \(2, 3\)"):
        envs.step(np.zeros((3, 3)))
    with pytest.raises(InvalidInputError, match="num_envs"):
        CraneLiftVectorEnv(0)
    with pytest.raises(InvalidInputError, match="seed must be"):
        envs.reset(seed=[1])


def test_held_out_pool() -> None:
    from robocrane.env.pool import scenario_pool

    train, held = make_vec(1, 4, seed=0), make_vec(1, 4, seed=0, pool_seed=7)
    assert not np.array_equal(train.reset()[0], held.reset()[0])
    swapped = make_vec(1, 4, seed=0)
    swapped.pool, swapped.pool_stats = scenario_pool(swapped.world, swapped.dynamics, len(swapped.pool), seed=7)
    np.testing.assert_array_equal(swapped.reset()[0], held.reset(seed=0)[0])  # assigning a pool repacks it


def test_no_joint_moves_more_than_its_velocity_limit_in_a_step() -> None:
    # issue 15: 10,048 random steps of 64 environments of case 2 (the wall): between two consecutive steps of
    # one episode no joint moves more than its velocity limit times step_time; some move close to it
    envs = make_vec(2, 64, seed=7)
    reach = envs.world.velocity_limits * envs.step_time
    _, info = envs.reset()
    q = info["q"]
    rng = np.random.default_rng(8)
    ended = np.zeros(64, dtype=bool)
    largest = np.zeros(7)
    for _ in range(157):
        _, _, terminated, truncated, info = envs.step(rng.uniform(-1, 1, (64, 3)))
        moved = np.abs(info["q"] - q)[~ended]  # a row that ended on the previous step was reset instead
        assert np.all(moved <= reach)
        largest = np.maximum(largest, moved.max(axis=0))
        q, ended = info["q"], terminated | truncated
    assert np.all(largest[:4] > 0.5 * reach[:4])
