"""Each PPOConfig switch changes exactly what it says, seen through the real trainer (issue 20).

A tiny run (2 environments x 16 steps, one epoch, 8-unit networks) of :class:`PPOTrainer` is watched
from outside: the advantages handed to the clipped surrogate, the rewards handed to GAE, the
gradients and learning rate at every optimizer step, the observations fed to the networks. Two runs
that differ in one switch start from one seed, so everything else is equal. The expected values are
computed here from the definitions (docs/rl.md, section 3.4 of the paper), not by the trainer's code.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from gymnasium.vector import AutoresetMode, SyncVectorEnv  # noqa: E402

import robocrane.rl.ppo as ppo  # noqa: E402
from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.ppo import PPOTrainer  # noqa: E402

#: Every switch off, on tiny networks: the tests turn one switch on at a time.
BASE = PPOConfig.ppo().replace(num_envs=2, num_steps=16, num_minibatches=2, update_epochs=1, hidden=8,
                               learning_rate=1e-3)
ENVS, STEPS = BASE.num_envs, BASE.num_steps


@dataclass
class Trace:
    """What one run showed from outside the trainer."""

    trainer: PPOTrainer
    loss_advantages: list[torch.Tensor] = field(default_factory=list)
    gae_rewards: list[np.ndarray] = field(default_factory=list)
    gae_advantages: list[np.ndarray] = field(default_factory=list)
    grads: list[dict[str, torch.Tensor]] = field(default_factory=list)
    step_lrs: list[float] = field(default_factory=list)
    raw_rewards: list[np.ndarray] = field(default_factory=list)
    raw_dones: list[np.ndarray] = field(default_factory=list)
    raw_obs: list[np.ndarray] = field(default_factory=list)
    net_obs: list[torch.Tensor] = field(default_factory=list)


def run(make_point_env: Any, monkeypatch: pytest.MonkeyPatch, config: PPOConfig, updates: int = 1,
        total_steps: int | None = None, seed: int = 0) -> Trace:
    """``updates`` updates of a SAME_STEP run (every transition valid), watched."""
    envs = SyncVectorEnv([functools.partial(make_point_env, max_steps=5)] * config.num_envs,
                         autoreset_mode=AutoresetMode.SAME_STEP)
    trainer = PPOTrainer(envs, config, seed)
    trace = Trace(trainer)
    real_loss, real_gae = ppo.clipped_surrogate_loss, ppo.compute_gae

    def loss(log_ratio: torch.Tensor, advantages: torch.Tensor, clip_coef: float) -> Any:
        trace.loss_advantages.append(advantages.detach().clone())
        return real_loss(log_ratio, advantages, clip_coef)

    def gae(rewards: np.ndarray, *args: Any) -> Any:
        out = real_gae(rewards, *args)
        trace.gae_rewards.append(np.array(rewards))
        trace.gae_advantages.append(out[0].copy())
        return out

    monkeypatch.setattr(ppo, "clipped_surrogate_loss", loss)
    monkeypatch.setattr(ppo, "compute_gae", gae)
    names = [name for name, _ in trainer.policy.model.named_parameters()]

    def before_step(optimizer: torch.optim.Optimizer, *_: Any) -> None:
        params = optimizer.param_groups[0]["params"]
        trace.grads.append({n: p.grad.detach().clone() for n, p in zip(names, params, strict=True)})
        trace.step_lrs.append(optimizer.param_groups[0]["lr"])

    trainer.optimizer.register_step_pre_hook(before_step)
    tracker_step, env_step = trainer.tracker.step, trainer.envs.step
    trace.raw_obs.append(np.array(trainer.obs))

    def watch_tracker(reward: np.ndarray, done: np.ndarray, valid: np.ndarray, info: dict[str, Any]) -> None:
        trace.raw_rewards.append(np.array(reward))
        trace.raw_dones.append(np.array(done))
        tracker_step(reward, done, valid, info)

    def watch_env(action: np.ndarray) -> Any:
        out = env_step(action)
        trace.raw_obs.append(np.array(out[0]))
        return out

    trainer.tracker.step = watch_tracker  # type: ignore[method-assign]
    trainer.envs.step = watch_env  # type: ignore[method-assign]
    model_evaluate = trainer.policy.model.evaluate

    def watch_evaluate(obs: torch.Tensor, actions: torch.Tensor) -> Any:
        trace.net_obs.append(obs.detach().clone())
        return model_evaluate(obs, actions)

    trainer.policy.model.evaluate = watch_evaluate  # type: ignore[method-assign]
    total = updates * config.batch_size if total_steps is None else total_steps
    for _ in range(updates):
        trainer.step_update(total)
    return trace


def sorted_values(tensors: list[torch.Tensor]) -> np.ndarray:
    return np.sort(torch.cat(tensors).double().numpy())


# -- norm_adv ---------------------------------------------------------------------------------------
def test_norm_adv_on_feeds_the_loss_batch_normalized_advantages(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE.replace(norm_adv=True))
    seen = torch.cat(trace.loss_advantages).double()
    assert seen.numel() == ENVS * STEPS  # the minibatches of the one epoch partition the batch
    assert float(seen.mean()) == pytest.approx(0.0, abs=1e-6)
    assert float(seen.std()) == pytest.approx(1.0, abs=1e-6)
    raw = trace.gae_advantages[0].reshape(-1).astype(np.float32).astype(np.float64)
    expected = (raw - raw.mean()) / (raw.std(ddof=1) + 1e-8)
    np.testing.assert_allclose(sorted_values(trace.loss_advantages), np.sort(expected), atol=1e-5)


def test_norm_adv_off_feeds_the_loss_the_raw_advantages(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE)
    raw = trace.gae_advantages[0].reshape(-1)
    assert abs(raw.mean()) > 0.05 or abs(raw.std(ddof=1) - 1.0) > 0.05  # normalizing would show
    np.testing.assert_allclose(sorted_values(trace.loss_advantages), np.sort(raw.astype(np.float32)), rtol=0, atol=0)


# -- entropy_bonus ----------------------------------------------------------------------------------
def test_entropy_bonus_adds_minus_ent_coef_to_the_log_std_gradient_only(make_point_env, monkeypatch):
    # The Gaussian's entropy is sum(log_std) + const, so -ent_coef * entropy adds exactly -ent_coef to
    # d loss / d log_std_i and nothing to any other parameter.
    on = run(make_point_env, monkeypatch, BASE.replace(entropy_bonus=True, ent_coef=0.25))
    off = run(make_point_env, monkeypatch, BASE.replace(ent_coef=0.25))
    for name, grad in on.grads[0].items():
        expected = off.grads[0][name] - (0.25 if name == "log_std" else 0.0)
        torch.testing.assert_close(grad, expected, rtol=0, atol=1e-6)


def test_ent_coef_is_ignored_without_the_entropy_bonus(make_point_env, monkeypatch):
    a = run(make_point_env, monkeypatch, BASE.replace(ent_coef=0.25))
    b = run(make_point_env, monkeypatch, BASE.replace(ent_coef=0.0))
    for name, grad in a.grads[0].items():
        assert torch.equal(grad, b.grads[0][name])


# -- grad_clip --------------------------------------------------------------------------------------
def global_norm(grads: dict[str, torch.Tensor]) -> float:
    return math.sqrt(sum(float(g.double().square().sum()) for g in grads.values()))


def test_grad_clip_scales_the_gradient_to_max_grad_norm(make_point_env, monkeypatch):
    off = run(make_point_env, monkeypatch, BASE.replace(max_grad_norm=1e-3))
    on = run(make_point_env, monkeypatch, BASE.replace(grad_clip=True, max_grad_norm=1e-3))
    raw_norm = global_norm(off.grads[0])
    assert raw_norm > 0.1  # far above the bound, so the clip must act
    assert global_norm(on.grads[0]) == pytest.approx(1e-3, rel=1e-4)
    scale = 1e-3 / (raw_norm + 1e-6)  # torch's clip_grad_norm_ factor
    for name, grad in on.grads[0].items():
        torch.testing.assert_close(grad, off.grads[0][name] * scale, rtol=1e-4, atol=1e-9)


def test_grad_clip_leaves_a_gradient_below_the_bound_alone(make_point_env, monkeypatch):
    off = run(make_point_env, monkeypatch, BASE)
    on = run(make_point_env, monkeypatch, BASE.replace(grad_clip=True, max_grad_norm=1e6))
    for name, grad in on.grads[0].items():
        assert torch.equal(grad, off.grads[0][name])


# -- anneal_lr ---------------------------------------------------------------------------------------
def test_anneal_lr_decays_linearly_to_zero_over_the_requested_updates(make_point_env, monkeypatch):
    # 2.5 batches round up to 3 updates: 1, 2/3 and 1/3 of the rate (docs/rl.md: linear decay to 0).
    trace = run(make_point_env, monkeypatch, BASE.replace(anneal_lr=True), updates=3,
                total_steps=5 * BASE.batch_size // 2)
    expected = [1e-3, 2e-3 / 3, 1e-3 / 3]
    assert [r.learning_rate for r in trace.trainer.history] == pytest.approx(expected, rel=1e-12)
    per_update = BASE.num_minibatches * BASE.update_epochs
    assert trace.step_lrs == pytest.approx([lr for lr in expected for _ in range(per_update)], rel=1e-12)


def test_without_anneal_lr_the_rate_stays(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE, updates=3)
    assert [r.learning_rate for r in trace.trainer.history] == [1e-3] * 3
    assert trace.step_lrs == [1e-3] * 6


# -- reward_scaling -----------------------------------------------------------------------------------
def scaled_by_hand(rewards: np.ndarray, dones: np.ndarray, gamma: float) -> tuple[np.ndarray, np.ndarray]:
    """Engstrom et al.'s scaling from its definition: r_t / std(every discounted return R seen so far)."""
    returns, seen, out = np.zeros(rewards.shape[1]), [], np.zeros_like(rewards)
    for t in range(rewards.shape[0]):
        returns = gamma * returns + rewards[t]
        seen.extend(returns.tolist())
        out[t] = np.clip(rewards[t] / np.sqrt(np.var(seen) + 1e-8), -10.0, 10.0)
        returns = np.where(dones[t], 0.0, returns)
    return out, np.array(seen)


def test_reward_scaling_divides_by_the_running_std_of_the_discounted_return(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE.replace(reward_scaling=True), updates=2)
    rewards, dones = np.array(trace.raw_rewards), np.array(trace.raw_dones)
    assert dones.sum() >= 4  # episodes end (5-step limit), so the returns restart
    expected, seen = scaled_by_hand(rewards, dones, BASE.gamma)
    fed = np.concatenate(trace.gae_rewards)
    np.testing.assert_allclose(fed, expected.astype(np.float32), rtol=1e-6)
    assert not np.allclose(fed, rewards, rtol=0.05)
    stats = trace.trainer.reward_scaler.rms
    assert stats.count == seen.size
    assert stats.var == pytest.approx(np.var(seen), rel=1e-12)


def test_without_reward_scaling_gae_gets_the_raw_rewards(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE, updates=2)
    np.testing.assert_array_equal(np.concatenate(trace.gae_rewards), np.array(trace.raw_rewards, dtype=np.float32))
    assert trace.trainer.reward_scaler.rms.count == 0


# -- obs_norm -----------------------------------------------------------------------------------------
def test_obs_norm_feeds_the_networks_running_standardized_observations(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE.replace(obs_norm=True))
    raw = np.array(trace.raw_obs[:STEPS], dtype=np.float64)  # the observations acted on: reset + 15 steps
    expected = []
    for t in range(STEPS):
        history = raw[: t + 1].reshape(-1, raw.shape[-1])
        z = (raw[t] - history.mean(axis=0)) / np.sqrt(history.var(axis=0) + 1e-8)
        expected.append(np.clip(z, -10.0, 10.0))
    stats = trace.trainer.policy.obs_normalizer.rms
    np.testing.assert_allclose(stats.mean, raw.reshape(-1, raw.shape[-1]).mean(axis=0), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(stats.var, raw.reshape(-1, raw.shape[-1]).var(axis=0), rtol=1e-9, atol=1e-12)
    fed = np.sort(torch.cat(trace.net_obs).double().numpy(), axis=0)
    np.testing.assert_allclose(fed, np.sort(np.array(expected).reshape(-1, raw.shape[-1]), axis=0), atol=1e-5)


def test_without_obs_norm_the_networks_see_raw_observations(make_point_env, monkeypatch):
    trace = run(make_point_env, monkeypatch, BASE)
    assert trace.trainer.policy.obs_normalizer is None
    raw = np.array(trace.raw_obs[:STEPS], dtype=np.float32).reshape(-1, 14)
    fed = torch.cat(trace.net_obs).numpy()
    np.testing.assert_array_equal(np.sort(fed, axis=0), np.sort(raw, axis=0))


# -- adam_eps, activation, and the loss weights -----------------------------------------------------
@pytest.mark.parametrize("eps", [1e-8, 1e-5])
def test_adam_eps_reaches_the_optimizer(make_point_env, monkeypatch, eps):
    trace = run(make_point_env, monkeypatch, BASE.replace(adam_eps=eps))
    assert trace.trainer.optimizer.param_groups[0]["eps"] == eps
    assert isinstance(trace.trainer.optimizer, torch.optim.Adam)


@pytest.mark.parametrize("activation, module", [("tanh", torch.nn.Tanh), ("relu", torch.nn.ReLU)])
def test_activation_is_the_hidden_layers_nonlinearity(make_point_env, monkeypatch, activation, module):
    model = run(make_point_env, monkeypatch, BASE.replace(activation=activation)).trainer.policy.model
    for net in (model.actor, model.critic):
        kinds = [type(layer) for layer in net]
        assert kinds == [torch.nn.Linear, module, torch.nn.Linear, module, torch.nn.Linear]


def test_vf_coef_scales_the_critic_gradient_and_leaves_the_actor_alone(make_point_env, monkeypatch):
    half = run(make_point_env, monkeypatch, BASE.replace(vf_coef=0.5))
    one = run(make_point_env, monkeypatch, BASE.replace(vf_coef=1.0))
    for name, grad in one.grads[0].items():
        factor = 2.0 if name.startswith("critic.") else 1.0
        torch.testing.assert_close(grad, half.grads[0][name] * factor, rtol=1e-5, atol=1e-7)
