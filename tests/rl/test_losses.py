"""compute_gae against equation 10 summed explicitly; the clipped surrogate against hand values."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.rl.losses import clipped_surrogate_loss, compute_gae  # noqa: E402


def gae_by_explicit_sum(rewards, values, next_values, terminated, dones, gamma, lam):
    """Equation 10 as written: A_t = sum_i (gamma lambda)^i delta_{t+i}, stopping at the episode end."""
    T, N = rewards.shape
    adv = np.zeros((T, N))
    for n in range(N):
        for t in range(T):
            total, weight = 0.0, 1.0
            for k in range(t, T):
                bootstrap = 0.0 if terminated[k, n] else next_values[k, n]
                delta = rewards[k, n] + gamma * bootstrap - values[k, n]
                total += weight * delta
                if dones[k, n]:
                    break
                weight *= gamma * lam
            adv[t, n] = total
    return adv


@pytest.mark.parametrize("gamma, lam", [(0.99, 0.95), (0.9, 1.0), (1.0, 0.0), (0.5, 0.7)])
def test_compute_gae_matches_the_explicit_sum(rng, gamma, lam):
    T, N = 23, 5
    rewards = rng.normal(size=(T, N))
    values = rng.normal(size=(T, N))
    next_values = rng.normal(size=(T, N))
    truncated = rng.random((T, N)) < 0.08
    terminated = (rng.random((T, N)) < 0.12) & ~truncated
    dones = terminated | truncated
    adv, ret = compute_gae(rewards, values, next_values, terminated, dones, gamma, lam)
    expected = gae_by_explicit_sum(rewards, values, next_values, terminated, dones, gamma, lam)
    np.testing.assert_allclose(adv, expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ret, expected + values, rtol=1e-12, atol=1e-12)


def test_compute_gae_lambda_one_gives_discounted_returns_minus_values():
    # One episode of 4 steps ending in a terminal state: A_t + V_t = sum_k gamma^k r_{t+k}.
    rewards = np.array([[1.0], [2.0], [3.0], [4.0]])
    values = np.array([[0.5], [-1.0], [2.0], [0.25]])
    next_values = np.array([[-1.0], [2.0], [0.25], [99.0]])  # 99 must be ignored: terminal
    terminated = np.array([[False], [False], [False], [True]])
    _, ret = compute_gae(rewards, values, next_values, terminated, terminated, 0.5, 1.0)
    np.testing.assert_allclose(ret[:, 0], [1 + 1 + 0.75 + 0.5, 2 + 1.5 + 1.0, 3 + 2.0, 4.0])


def test_compute_gae_bootstraps_a_truncated_episode():
    # delta = r + gamma V(s_T) - V(s_{T-1}) when the time limit (not a terminal state) ends the episode.
    adv, _ = compute_gae([[1.0]], [[3.0]], [[10.0]], [[False]], [[True]], 0.9, 0.95)
    assert adv[0, 0] == pytest.approx(1.0 + 9.0 - 3.0)


def test_compute_gae_rejects_mismatched_shapes():
    with pytest.raises(InvalidInputError, match="one shape"):
        compute_gae(np.zeros((3, 2)), np.zeros((3, 2)), np.zeros((3, 1)), np.zeros((3, 2)), np.zeros((3, 2)), 0.9, 0.9)


def test_clipped_surrogate_matches_a_hand_computation():
    ratio = torch.tensor([0.5, 1.0, 1.5, 1.1, 0.5], dtype=torch.float64)
    adv = torch.tensor([1.0, -2.0, 3.0, -1.0, -1.0], dtype=torch.float64)
    log_ratio = ratio.log().requires_grad_(True)
    loss, clip_fraction = clipped_surrogate_loss(log_ratio, adv, 0.2)
    # min(0.5*1, 0.8*1)=0.5; min(-2,-2)=-2; min(4.5, 1.2*3)=3.6; min(-1.1,-1.1)=-1.1; min(-0.5, 0.8*-1)=-0.8
    assert loss.item() == pytest.approx(-(0.5 - 2.0 + 3.6 - 1.1 - 0.8) / 5)
    assert clip_fraction == pytest.approx(3 / 5)
    loss.backward()
    # d(-mean)/d log r: -r A / n where the unclipped term is the minimum, 0 where the clipped one is.
    expected = -np.array([0.5 * 1.0, -2.0, 0.0, 1.1 * -1.0, 0.0]) / 5
    np.testing.assert_allclose(log_ratio.grad.numpy(), expected, rtol=1e-12)


def test_compute_gae_of_integer_rewards_is_not_truncated():
    # Whole-number inputs (e.g. sparse +1 rewards) must give the same float advantages as floats do.
    rewards = np.array([[1], [0], [2]])
    values = np.array([[0.5], [0.25], [0.75]])
    term = np.zeros((3, 1), dtype=bool)
    done = np.array([[False], [False], [True]])
    adv, ret = compute_gae(rewards, values, values, term, done, 0.9, 0.8)
    adv_f, ret_f = compute_gae(rewards.astype(float), values, values, term, done, 0.9, 0.8)
    np.testing.assert_array_equal(adv, adv_f)
    np.testing.assert_array_equal(ret, ret_f)
    assert adv.dtype == np.float64 and adv[2, 0] == pytest.approx(2 + 0.9 * 0.75 - 0.75)


def test_a_ratio_exactly_at_the_clip_bound_is_not_clipped():
    # [1 - eps, 1 + eps] is closed: ratios 1.5 and 0.5 with eps 0.5 are inside, 2 is outside.
    log_ratio = torch.log(torch.tensor([1.5, 0.5, 2.0, 1.0], dtype=torch.float64))
    _, fraction = clipped_surrogate_loss(log_ratio, torch.ones(4, dtype=torch.float64), 0.5)
    assert fraction == 0.25
