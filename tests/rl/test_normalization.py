"""Running statistics and reward scaling against direct numpy computations."""

from __future__ import annotations

import numpy as np
import pytest

from robocrane.errors import InvalidInputError
from robocrane.rl.normalization import ObsNormalizer, RewardScaler, RunningMeanStd


def test_running_mean_std_equals_numpy_over_all_batches(rng):
    rms = RunningMeanStd((4,))
    batches = [rng.normal(3.0, 2.0, size=(n, 4)) for n in (1, 7, 0, 30, 2)]
    for batch in batches:
        rms.update(batch)
    everything = np.concatenate(batches)
    np.testing.assert_allclose(rms.mean, everything.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(rms.var, everything.var(axis=0), rtol=1e-12)
    assert rms.count == len(everything)


def test_obs_normalizer_standardizes_and_clips(rng):
    norm = ObsNormalizer(3, clip=2.0)
    data = rng.normal([1.0, -5.0, 10.0], [0.1, 3.0, 20.0], size=(500, 3))
    norm.update(data)
    z = norm(data).astype(np.float64)
    assert np.all(np.abs(z) <= 2.0)
    inner = np.all(np.abs(z) < 2.0, axis=1)
    expected = (data - data.mean(axis=0)) / np.sqrt(data.var(axis=0) + 1e-8)
    np.testing.assert_allclose(z[inner], expected[inner], rtol=1e-5, atol=1e-5)


def test_reward_scaler_divides_by_the_std_of_the_discounted_return(rng):
    num_envs, steps, gamma = 3, 60, 0.9
    rewards = rng.normal(2.0, 3.0, size=(steps, num_envs))
    dones = rng.random((steps, num_envs)) < 0.1
    valid = rng.random((steps, num_envs)) > 0.05
    scaler = RewardScaler(num_envs, gamma, clip=1e9)
    returns = np.zeros(num_envs)
    seen: list[float] = []
    for t in range(steps):
        scaled = scaler(rewards[t], dones[t], valid[t])
        for i in range(num_envs):  # plain loop: the discounted return of each env, restarted after an end
            if valid[t, i]:
                returns[i] = gamma * returns[i] + rewards[t, i]
                seen.append(returns[i])
        np.testing.assert_allclose(scaled, rewards[t] / np.sqrt(np.var(seen) + 1e-8), rtol=1e-10)
        returns[dones[t] & valid[t]] = 0.0


def test_reward_scaler_clips_and_checks_shapes():
    scaler = RewardScaler(2, 0.99, clip=5.0)
    out = scaler([1.0, 1.0 + 1e-6], [False, False])  # tiny variance: the unclipped values would be huge
    assert np.all(np.abs(out) == 5.0)
    with pytest.raises(InvalidInputError, match="shape"):
        scaler([1.0, 2.0, 3.0], [False, False, False])


def test_state_dict_round_trip_and_shape_check(rng):
    rms = RunningMeanStd((2,))
    rms.update(rng.normal(size=(10, 2)))
    other = RunningMeanStd((2,))
    other.load_state_dict(rms.state_dict())
    np.testing.assert_array_equal(other.mean, rms.mean)
    with pytest.raises(InvalidInputError, match="shape"):
        RunningMeanStd((3,)).load_state_dict(rms.state_dict())
