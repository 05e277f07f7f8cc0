"""PPO / PPO-I on torch, importable: ``train(env, config, steps, seed) -> TrainResult``.

Reads top to bottom like cleanrl's ``ppo_continuous_action.py``: seed, build the vector env and
the networks, then per update collect a rollout, compute GAE (equations 10-11), and optimize the
clipped surrogate (equation 9) plus the critic's MSE (equation 13) for a few epochs. Each PPO-I
improvement is a :class:`~robocrane.rl.config.PPOConfig` switch.

Gymnasium 1.x vector environments reset finished sub-environments on the *next* ``step`` call by
default (``AutoresetMode.NEXT_STEP``): that call ignores the action and returns the first
observation of the new episode with reward 0. Such transitions are not part of any episode, so
they are masked out of the loss, of the reward statistics and of the advantage recursion.
``AutoresetMode.SAME_STEP`` environments (final observation in ``info["final_obs"]``) work too.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np
import numpy.typing as npt
import torch
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv

from robocrane.errors import InvalidInputError
from robocrane.rl.config import PPOConfig
from robocrane.rl.curriculum import SetupCurriculum
from robocrane.rl.demos import clone, record_scripted
from robocrane.rl.episodes import EpisodeTracker, autoreset_mode
from robocrane.rl.losses import clipped_surrogate_loss, compute_gae
from robocrane.rl.networks import Policy
from robocrane.rl.normalization import RewardScaler

__all__ = ["PPOTrainer", "TrainResult", "UpdateRecord", "compute_gae", "seed_everything", "train"]

EnvLike = VectorEnv | Callable[[], gym.Env]


def seed_everything(seed: int, torch_threads: int = 1) -> None:
    """The one place randomness is seeded: torch's global RNG (weights, sampling) and its thread count.

    Environments are seeded by ``reset(seed=seed)`` (gymnasium gives sub-environment ``i`` seed
    ``seed + i``) and minibatch shuffling by a ``torch.Generator`` seeded from ``seed``.
    """
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    torch.manual_seed(seed)
    torch.set_num_threads(torch_threads)


@dataclass(frozen=True)
class UpdateRecord:
    """What one PPO update saw and did (one row of the training history)."""

    update: int
    """1-based update index."""
    global_step: int
    """Environment steps (vector steps x environments) taken so far."""
    episodes: int
    """Episodes that ended during this update's rollout."""
    episode_return: float
    """Mean raw (unscaled) return of those episodes, NaN if none ended."""
    episode_length: float
    """Mean length [steps] of those episodes, NaN if none ended."""
    success: float
    """Fraction of those episodes with ``info["is_success"]``, NaN if none ended."""
    actor_loss: float
    """Mean clipped-surrogate loss (negated equation 9) over the update's minibatches."""
    critic_loss: float
    """Mean critic MSE (equation 13) over the update's minibatches."""
    entropy: float
    """Mean policy entropy [nats]."""
    approx_kl: float
    """Mean ``(ratio - 1) - log ratio`` estimate of KL(old || new)."""
    clip_fraction: float
    """Fraction of samples whose ratio left [1 - eps, 1 + eps]."""
    learning_rate: float
    """Learning rate used in this update."""
    action_std: float
    """Mean policy std over action dimensions (action units)."""
    train_time_s: float
    """Cumulative rollout + update wall time [s] (callbacks excluded)."""
    train_cpu_s: float = float("nan")
    """Cumulative rollout + update CPU time of this process [s]; on one torch thread it is the wall
    time an unloaded core would take, so it stays comparable when other jobs share the machine."""


@dataclass
class TrainResult:
    """The trained policy and its per-update history."""

    policy: Policy
    history: list[UpdateRecord]
    global_step: int
    train_time_s: float
    """Rollout + update wall time [s], callbacks (evaluation, checkpoints) excluded."""
    train_cpu_s: float = float("nan")
    """Rollout + update CPU time of this process [s] (see :attr:`UpdateRecord.train_cpu_s`)."""
    extras: dict[str, Any] = field(default_factory=dict)

    def normalized_returns(self) -> npt.NDArray[np.float64]:
        """Figure 8a's normalized cumulative reward: per-update mean returns min-max scaled to [0, 1]."""
        returns = np.array([r.episode_return for r in self.history], dtype=np.float64)
        finite = returns[np.isfinite(returns)]
        if finite.size == 0 or finite.max() == finite.min():
            return np.zeros_like(returns)
        return (returns - finite.min()) / (finite.max() - finite.min())


class PPOTrainer:
    """The state of one training run: vector env, networks, optimizer, statistics, history.

    Use :func:`train`; the trainer is what callbacks receive (``global_step``, ``history``,
    ``policy``, ``state_dict()`` for checkpoints).
    """

    def __init__(self, env: EnvLike, config: PPOConfig, seed: int):
        seed_everything(seed, config.torch_threads)
        self.config, self.seed = config, seed
        self.envs = env if isinstance(env, VectorEnv) else SyncVectorEnv([env] * config.num_envs)
        self.mode = autoreset_mode(self.envs)
        obs_space, act_space = self.envs.single_observation_space, self.envs.single_action_space
        if not (isinstance(obs_space, gym.spaces.Box) and isinstance(act_space, gym.spaces.Box)):
            raise InvalidInputError("PPO needs Box observation and action spaces")
        self.num_envs = self.envs.num_envs
        self.obs_dim, self.act_dim = int(np.prod(obs_space.shape)), int(np.prod(act_space.shape))
        self.act_low, self.act_high = act_space.low.astype(np.float32), act_space.high.astype(np.float32)
        self.policy = Policy.new(self.obs_dim, self.act_dim, config)
        # foreach: one call per step over all parameters instead of a Python loop over them, with the same
        # arithmetic in the same order (issue 17: the weights equal the plain loop's, tests/rl/test_ppo.py).
        self.optimizer = torch.optim.Adam(self.policy.model.parameters(), lr=config.learning_rate, eps=config.adam_eps,
                                          foreach=True)
        self.reward_scaler = RewardScaler(self.num_envs, config.gamma)
        self.shuffle = torch.Generator().manual_seed(seed)
        self.global_step, self.update, self.train_time_s, self.train_cpu_s = 0, 0, 0.0, 0.0
        self.history: list[UpdateRecord] = []
        self.tracker = EpisodeTracker(self.num_envs)
        self.curriculum = SetupCurriculum(self.envs, seed) if config.curriculum else None
        self.obs, _ = self.envs.reset(seed=seed)
        self.prev_done = np.zeros(self.num_envs, dtype=bool)

    # -- demonstrations ---------------------------------------------------------------------------
    def clone_demonstrations(self) -> dict[str, float]:
        """Fit the networks to ``config.demos`` scripted episodes (robocrane.rl.demos) before the first update.

        The demonstrations start the reward scaler's statistics, so the critic's targets are in the units
        PPO goes on with; their steps count in ``global_step``. Returns the cloning's figures.
        """
        cfg = self.config
        start, start_cpu = time.perf_counter(), time.process_time()
        demos = record_scripted(self.envs, cfg.demos, self.seed)
        scaler = None
        if cfg.reward_scaling:
            self.reward_scaler.rms.update(demos.tracked_returns(cfg.gamma))
            scaler = self.reward_scaler
        returns = demos.returns(cfg.gamma, scaler)
        actor_loss, critic_loss = clone(self.policy, demos, returns, cfg.demo_epochs, self.shuffle)
        self.global_step += demos.steps
        self.obs, _ = self.envs.reset(seed=self.seed)
        self.prev_done = np.zeros(self.num_envs, dtype=bool)
        self.train_time_s += time.perf_counter() - start
        self.train_cpu_s += time.process_time() - start_cpu
        return {"demo_episodes": float(len(demos.success)), "demo_success": float(demos.success.mean()),
                "demo_steps": float(demos.steps), "demo_actor_loss": actor_loss, "demo_critic_loss": critic_loss}

    # -- one update -------------------------------------------------------------------------------
    def step_update(self, total_steps: int) -> UpdateRecord:
        """Collect one rollout and optimize on it; append and return the history record."""
        start, start_cpu = time.perf_counter(), time.process_time()
        self.update += 1
        lr = self._learning_rate(total_steps)
        for group in self.optimizer.param_groups:
            group["lr"] = lr
        batch = self._rollout()
        if self.curriculum is not None:
            self.curriculum.update()
        losses = self._optimize(batch)
        self.train_time_s += time.perf_counter() - start
        self.train_cpu_s += time.process_time() - start_cpu
        episodes = self.tracker.pop()
        record = UpdateRecord(
            update=self.update,
            global_step=self.global_step,
            episodes=episodes.count,
            episode_return=episodes.mean_return,
            episode_length=episodes.mean_length,
            success=episodes.success,
            learning_rate=lr,
            action_std=float(self.policy.std.mean()),
            train_time_s=self.train_time_s,
            train_cpu_s=self.train_cpu_s,
            **losses,
        )
        self.history.append(record)
        return record

    def _learning_rate(self, total_steps: int) -> float:
        if not self.config.anneal_lr:
            return self.config.learning_rate
        num_updates = max(1, math.ceil(total_steps / (self.num_envs * self.config.num_steps)))
        frac = max(0.0, 1.0 - (self.update - 1) / num_updates)
        return frac * self.config.learning_rate

    def _rollout(self) -> dict[str, torch.Tensor]:
        """Step the vector env ``num_steps`` times with the stochastic policy; GAE on the result."""
        cfg, T, N = self.config, self.config.num_steps, self.num_envs
        obs_buf = np.zeros((T, N, self.obs_dim), dtype=np.float32)
        act_buf = np.zeros((T, N, self.act_dim), dtype=np.float32)
        logp_buf, val_buf, next_val_buf, rew_buf = (np.zeros((T, N), dtype=np.float32) for _ in range(4))
        term_buf, done_buf, valid_buf = (np.zeros((T, N), dtype=bool) for _ in range(3))
        model, normalizer = self.policy.model, self.policy.obs_normalizer
        final_values: dict[int, tuple[npt.NDArray[np.bool_], npt.NDArray[np.float32]]] = {}
        for t in range(T):
            valid = ~self.prev_done if self.mode is AutoresetMode.NEXT_STEP else np.ones(N, dtype=bool)
            if normalizer is not None:
                normalizer.update(self.obs[valid])
            obs_buf[t], valid_buf[t] = self.policy.normalize(self.obs), valid
            with torch.inference_mode():
                action, logp, value = model.act(torch.from_numpy(obs_buf[t]))
            act_buf[t], logp_buf[t], val_buf[t] = action.numpy(), logp.numpy(), value.numpy()
            next_obs, reward, terminated, truncated, info = self.envs.step(
                np.clip(act_buf[t], self.act_low, self.act_high)
            )
            done = np.logical_or(terminated, truncated)
            reward = np.asarray(reward, dtype=np.float64)
            self.tracker.step(reward, done, valid, info)
            if self.curriculum is not None:
                self.curriculum.record(done, valid, info)
            rew_buf[t] = self.reward_scaler(reward, done, valid) if cfg.reward_scaling else reward
            term_buf[t], done_buf[t] = terminated, done
            if self.mode is AutoresetMode.SAME_STEP and done.any():
                final_values[t] = self._final_values(done, info)
            self.obs, self.prev_done = next_obs, done
            self.global_step += N
        # V(s_{t+1}): the next step's value (in NEXT_STEP mode the state after an episode's end is its
        # final state, returned by the step itself), then the state after the rollout.
        next_val_buf[:-1] = val_buf[1:]
        with torch.inference_mode():
            next_val_buf[-1] = model.value(torch.from_numpy(self.policy.normalize(self.obs))).numpy()
        for t, (mask, values) in final_values.items():
            next_val_buf[t, mask] = values
        advantages, returns = compute_gae(rew_buf, val_buf, next_val_buf, term_buf, done_buf, cfg.gamma, cfg.gae_lambda)
        keep = valid_buf.reshape(-1)
        return {
            "obs": torch.as_tensor(obs_buf.reshape(T * N, -1)[keep]),
            "actions": torch.as_tensor(act_buf.reshape(T * N, -1)[keep]),
            "logp": torch.as_tensor(logp_buf.reshape(-1)[keep]),
            "advantages": torch.as_tensor(advantages.reshape(-1)[keep], dtype=torch.float32),
            "returns": torch.as_tensor(returns.reshape(-1)[keep], dtype=torch.float32),
        }

    @torch.inference_mode()
    def _final_values(
        self, done: npt.NDArray[np.bool_], info: dict[str, Any]
    ) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.float32]]:
        """SAME_STEP autoreset: V of the final states in ``info["final_obs"]`` (the step returned resets)."""
        mask = done & np.asarray(info.get("_final_obs", done), dtype=bool)
        final = np.stack([np.asarray(info["final_obs"][i], dtype=np.float64) for i in np.flatnonzero(mask)])
        return mask, self.policy.model.value(torch.from_numpy(self.policy.normalize(final))).numpy()

    def _optimize(self, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        """``update_epochs`` passes of minibatch Adam on the clipped surrogate + critic MSE."""
        cfg, model = self.config, self.policy.model
        n = batch["obs"].shape[0]
        advantages = batch["advantages"]
        if cfg.norm_adv and n > 1:
            # The paper normalizes over the whole batch (section 3.4), not per minibatch.
            advantages = (advantages - advantages.mean()) / (advantages.std() + 1e-8)
        mb_size = max(1, n // cfg.num_minibatches)
        sums = {"actor_loss": 0.0, "critic_loss": 0.0, "entropy": 0.0, "approx_kl": 0.0, "clip_fraction": 0.0}
        count = 0
        columns = (batch["obs"], batch["actions"], batch["logp"], advantages, batch["returns"])
        for _ in range(cfg.update_epochs):
            # One gather per column and epoch, then views of it: the minibatches of the per-minibatch gathers.
            order = torch.randperm(n, generator=self.shuffle)[: mb_size * cfg.num_minibatches]
            minibatches = zip(*(column[order].split(mb_size) for column in columns), strict=True)
            for obs, actions, logp_old, mb_advantages, returns in minibatches:
                logp, entropy, value = model.evaluate(obs, actions)
                log_ratio = logp - logp_old
                actor_loss, clip_fraction = clipped_surrogate_loss(log_ratio, mb_advantages, cfg.clip_coef)
                critic_loss = ((value - returns) ** 2).mean()
                loss = actor_loss + cfg.vf_coef * critic_loss
                if cfg.entropy_bonus:
                    loss = loss - cfg.ent_coef * entropy.mean()
                self.optimizer.zero_grad()
                loss.backward()
                if cfg.grad_clip:
                    torch.nn.utils.clip_grad_norm_(model.parameters(), cfg.max_grad_norm, foreach=True)
                self.optimizer.step()
                with torch.no_grad():
                    ratio = log_ratio.exp()
                    sums["approx_kl"] += float(((ratio - 1) - log_ratio).mean())
                sums["actor_loss"] += actor_loss.item()
                sums["critic_loss"] += critic_loss.item()
                sums["entropy"] += entropy.mean().item()
                sums["clip_fraction"] += clip_fraction
                count += 1
        return {key: value / max(count, 1) for key, value in sums.items()}

    # -- checkpoint state -------------------------------------------------------------------------
    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume: weights, optimizer, statistics, counters, history, RNG."""
        normalizer = self.policy.obs_normalizer
        return {
            "model": self.policy.model.state_dict(),
            "optimizer": self.optimizer.state_dict(),
            "obs_rms": None if normalizer is None else normalizer.rms.state_dict(),
            "reward_scaler": self.reward_scaler.state_dict(),
            "global_step": self.global_step,
            "update": self.update,
            "train_time_s": self.train_time_s,
            "train_cpu_s": self.train_cpu_s,
            "history": [record.__dict__ for record in self.history],
            "torch_rng": torch.get_rng_state(),
            "shuffle_rng": self.shuffle.get_state(),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Resume from :meth:`state_dict` output (environments restart on fresh episodes)."""
        self.policy.model.load_state_dict(state["model"])
        self.optimizer.load_state_dict(state["optimizer"])
        for group in self.optimizer.param_groups:  # a checkpoint's groups replace ours: keep the foreach step
            group["foreach"] = True
        if self.policy.obs_normalizer is not None and state.get("obs_rms") is not None:
            self.policy.obs_normalizer.rms.load_state_dict(state["obs_rms"])
        self.reward_scaler.load_state_dict(state["reward_scaler"])
        self.global_step, self.update = int(state["global_step"]), int(state["update"])
        self.train_time_s = float(state["train_time_s"])
        self.train_cpu_s = float(state.get("train_cpu_s", 0.0))
        self.history = [UpdateRecord(**record) for record in state["history"]]
        torch.set_rng_state(state["torch_rng"])
        self.shuffle.set_state(state["shuffle_rng"])
        # Fresh episodes from a seed derived from the resume point (the old env state is not saved).
        self.obs, _ = self.envs.reset(seed=self.seed + 7919 * self.update)
        self.prev_done = np.zeros(self.num_envs, dtype=bool)


def train(
    env: EnvLike,
    config: PPOConfig | None = None,
    steps: int = 300_000,
    seed: int = 0,
    callback: Callable[[PPOTrainer], bool | None] | None = None,
    resume: dict[str, Any] | None = None,
) -> TrainResult:
    """Train a Gaussian actor-critic with PPO / PPO-I.

    Args:
        env: A gymnasium vector env, or a factory of single envs (stepped by ``config.num_envs``
            copies in a ``SyncVectorEnv``). Observations and actions must be ``Box`` spaces.
        config: Hyperparameters and improvement switches; default :meth:`PPOConfig.default`.
        steps: Environment steps to train for (rounded up to whole updates); with ``resume``, the
            total including the steps already done.
        seed: Seeds torch, the environments and minibatch shuffling (see :func:`seed_everything`).
        callback: Called after every update with the trainer; returning ``True`` stops training.
        resume: A trainer ``state_dict()`` (from a checkpoint) to continue from.

    Returns:
        The policy, the per-update history and the training time.

    Raises:
        InvalidInputError: For a non-positive ``steps``, a bad seed or non-Box spaces.
    """
    config = PPOConfig.default() if config is None else config
    if not isinstance(steps, int) or isinstance(steps, bool) or steps < 1:
        raise InvalidInputError(f"steps must be a positive integer, got {steps!r}")
    trainer = PPOTrainer(env, config, seed)
    extras: dict[str, Any] = {}
    if resume is not None:
        trainer.load_state_dict(resume)
    elif config.demos:
        extras = trainer.clone_demonstrations()
    while trainer.global_step < steps:
        trainer.step_update(steps)
        if callback is not None and callback(trainer):
            break
    return TrainResult(trainer.policy, trainer.history, trainer.global_step, trainer.train_time_s, trainer.train_cpu_s,
                       extras)
