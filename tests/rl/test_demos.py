"""Scripted demonstrations: recorded in the real lifting env, replayed in a single env, cloned by the networks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

pytest.importorskip("torch")
pytest.importorskip("gymnasium")

import torch  # noqa: E402

from robocrane.env import CraneLiftEnv, make_vec  # noqa: E402
from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.rl import PPOConfig, train  # noqa: E402
from robocrane.rl.demos import Demonstrations, clone, record_scripted  # noqa: E402
from robocrane.rl.networks import Policy  # noqa: E402
from robocrane.rl.normalization import RewardScaler  # noqa: E402

POOL = 64


@pytest.fixture(scope="module")
def recorded() -> tuple[Demonstrations, list[int]]:
    envs = make_vec(1, 4, seed=0, pool_size=POOL, observation="crane")
    demos = record_scripted(envs, 6, seed=3)  # two batches of four, the second padded with two repeats
    rows = np.resize(np.random.default_rng([3, 31415]).permutation(POOL), 6).tolist()
    return demos, rows


def test_every_recorded_episode_replays_in_a_single_env_to_its_target(recorded):
    demos, rows = recorded
    assert demos.success.shape == (6,) and demos.success.all()  # pool scenarios are the planner's solved ones
    env = CraneLiftEnv(case=1, pool_size=POOL, observation="crane")
    for episode, row in enumerate(rows):
        mine = demos.episode == episode
        obs, _ = env.reset(seed=0, options={"scenario": row})
        for t, (o, a) in enumerate(zip(demos.obs[mine], demos.actions[mine], strict=True)):
            np.testing.assert_allclose(o, obs, atol=1e-6)  # the observation the action was chosen on
            obs, reward, terminated, truncated, info = env.step(a)
            assert reward == pytest.approx(demos.rewards[mine][t], abs=1e-5)
            assert terminated == (t == mine.sum() - 1)  # the episode ends at its last recorded row
        assert info["is_success"]


def test_actions_are_within_the_action_space_and_steps_count_every_vector_step(recorded):
    demos, _ = recorded
    assert np.all(np.abs(demos.actions) <= 1.0 + 1e-12)
    assert demos.steps >= len(demos.obs) and demos.steps % 4 == 0


def test_returns_by_hand():
    demos = Demonstrations(obs=np.zeros((5, 1), np.float32), actions=np.zeros((5, 3)),
                           rewards=np.array([1.0, 2.0, 3.0, 10.0, 20.0]), episode=np.array([0, 0, 0, 1, 1]),
                           success=np.ones(2, bool), steps=5)
    g = 0.5
    np.testing.assert_allclose(demos.returns(g), [1 + g * 2 + g * g * 3, 2 + g * 3, 3, 10 + g * 20, 20])
    np.testing.assert_allclose(demos.tracked_returns(g), [1, g * 1 + 2, g * (g + 2) + 3, 10, g * 10 + 20])
    scaler = RewardScaler(1, g)
    scaler.rms.update(np.array([1.0, 3.0, 5.0]))  # var 8/3 (RunningMeanStd starts from a tiny prior count)
    r = np.clip(demos.rewards / np.sqrt(scaler.rms.var + scaler.eps), -10.0, 10.0)  # 20 / 1.63 clips to 10
    np.testing.assert_allclose(demos.returns(g, scaler), [r[0] + g * r[1] + g * g * r[2], r[1] + g * r[2], r[2],
                                                          r[3] + g * r[4], r[4]])


def test_the_scaler_scales_a_step_as_its_scale_method_does():
    scaler = RewardScaler(3, 0.9)
    for step in range(5):
        rewards = np.array([1.0, -2.0, 0.5]) * (step + 1)
        want = np.clip(rewards / np.sqrt(_var_after(scaler, rewards) + scaler.eps), -10, 10)
        np.testing.assert_allclose(scaler(rewards, np.zeros(3, bool)), want)
        np.testing.assert_allclose(scaler.scale(rewards), want)


def _var_after(scaler: RewardScaler, rewards: np.ndarray) -> float:
    probe = RewardScaler(3, 0.9)
    probe.load_state_dict(scaler.state_dict())
    probe.rms.update(probe.returns * probe.gamma + rewards)
    return float(probe.rms.var)


def test_cloning_fits_the_actor_to_the_actions_and_leaves_the_std(recorded):
    demos, _ = recorded
    torch.manual_seed(0)
    policy = Policy.new(demos.obs.shape[1], 3, PPOConfig.default())
    obs = torch.as_tensor(demos.obs)

    def actor_mse() -> float:
        with torch.no_grad():
            return float(((policy.model.actor(obs) - torch.as_tensor(demos.actions, dtype=torch.float32)) ** 2).mean())

    before, std = actor_mse(), policy.std.copy()
    returns = demos.returns(0.99)
    clone(policy, demos, returns, 300, torch.Generator().manual_seed(0))  # one minibatch an epoch
    assert actor_mse() < 0.25 * before
    with torch.no_grad():
        value_mse = float(((policy.model.value(obs) - torch.as_tensor(returns, dtype=torch.float32)) ** 2).mean())
    assert value_mse < 0.25 * float(np.mean((returns - 0.0) ** 2))
    np.testing.assert_array_equal(policy.std, std)


def test_training_with_demonstrations_counts_their_steps_and_clones_first():
    cfg = replace(PPOConfig.default(), demos=8, demo_epochs=2, num_envs=4, num_steps=16)
    result = train(make_vec(1, 4, seed=0, pool_size=POOL, observation="crane"), cfg, steps=1, seed=0)
    assert result.history == []  # the demonstrations' steps alone exceed the budget
    assert result.global_step == result.extras["demo_steps"] > 0
    assert result.extras["demo_episodes"] == 8 and result.extras["demo_success"] == 1.0
    more = train(make_vec(1, 4, seed=0, pool_size=POOL, observation="crane"), cfg,
                 steps=int(result.global_step) + 64, seed=0)
    assert len(more.history) == 1 and more.history[0].global_step == result.global_step + 64


def test_bad_demonstration_settings_are_refused():
    with pytest.raises(InvalidInputError, match="demos must be an integer >= 0"):
        replace(PPOConfig.default(), demos=-1)
    with pytest.raises(InvalidInputError, match="demo_epochs must be a positive integer"):
        replace(PPOConfig.default(), demo_epochs=0)
    with pytest.raises(InvalidInputError, match="needs the lifting env"):
        record_scripted(object(), 4, 0)
    with pytest.raises(InvalidInputError, match="positive integer"):
        record_scripted(make_vec(1, 2, seed=0, pool_size=POOL), 0, 0)
