"""Scripted demonstrations: the scripted planner's episodes, recorded in the training env and cloned.

``PPOConfig.demos`` episodes of the training pool are rolled out by the scripted planner
(:mod:`robocrane.env.planner`: up, across at a safe height or around the slew axis, down) in the training
env itself, so their observations and rewards are the ones PPO will see. Before the first update the
actor's mean is fitted to the planner's actions and the critic to the demonstrations' discounted returns
(in the reward scaler's units, whose statistics the demonstrations start), ``PPOConfig.demo_epochs`` passes
of minibatch Adam. PPO then improves the cloned policy. The demonstration steps are environment steps and
count in the run's ``global_step``.

The planner reads the scenario (its solving variant, stored with every pool scenario), not the
observation; the cloned policy acts on the observation alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
import torch

from robocrane.env.planner import planner_actions, waypoints
from robocrane.errors import InvalidInputError
from robocrane.rl.losses import compute_gae
from robocrane.rl.normalization import RewardScaler

__all__ = ["Demonstrations", "clone", "record_scripted"]

#: Minibatch size of the cloning passes [transitions].
CLONE_MINIBATCH = 256
#: Adam learning rate of the cloning passes.
CLONE_LEARNING_RATE = 1e-3


@dataclass(frozen=True)
class Demonstrations:
    """Recorded scripted episodes, one row per transition."""

    obs: npt.NDArray[np.float32]
    """Observations, ``(n, obs_dim)``."""
    actions: npt.NDArray[np.float64]
    """The planner's actions, ``(n, 3)``, in [-1, 1], as the env was given them."""
    rewards: npt.NDArray[np.float64]
    """The env's raw rewards, ``(n,)``."""
    episode: npt.NDArray[np.intp]
    """Episode index of each transition, ``(n,)``; an episode's transitions are consecutive."""
    success: npt.NDArray[np.bool_]
    """Whether each episode reached its target, ``(episodes,)``."""
    steps: int
    """Environment steps taken to record them (transitions plus the autoreset steps between batches)."""

    def tracked_returns(self, gamma: float) -> npt.NDArray[np.float64]:
        """The reward scaler's tracked return after each transition, ``R_t = gamma R_{t-1} + r_t``, restarted at
        each episode's start: what :class:`~robocrane.rl.normalization.RewardScaler` would have seen."""
        out = np.zeros_like(self.rewards)
        running = 0.0
        for i, r in enumerate(self.rewards):
            if i == 0 or self.episode[i] != self.episode[i - 1]:
                running = 0.0
            running = gamma * running + r
            out[i] = running
        return out

    def returns(self, gamma: float, scaler: RewardScaler | None = None) -> npt.NDArray[np.float64]:
        """Discounted returns of the rewards (as ``scaler`` scales them, if given), each episode ending at its
        last row."""
        scaled = self.rewards if scaler is None else scaler.scale(self.rewards)
        last = np.append(self.episode[1:] != self.episode[:-1], True)  # each episode's last row ends it
        no_values = np.zeros_like(scaled)
        _, out = compute_gae(scaled, no_values, no_values, last, last, gamma, 1.0)  # lambda 1, V = 0: the returns
        return out


def record_scripted(envs: Any, count: int, seed: int) -> Demonstrations:
    """The scripted planner on ``count`` scenarios of the lifting vector env's pool, in batches of its size.

    Args:
        envs: The lifting vector env (:class:`robocrane.env.CraneLiftVectorEnv`); it is reset afterwards by
            the caller (its sub-environments end in the middle of new episodes).
        count: Episodes to record (drawn from the pool without repeats while it lasts).
        seed: Seeds the draw of the scenarios.

    Raises:
        InvalidInputError: For an env without a scenario pool, or a count below 1.
    """
    pool, world, dynamics = (getattr(envs, name, None) for name in ("pool", "world", "dynamics"))
    if pool is None or world is None or dynamics is None:
        raise InvalidInputError("PPOConfig.demos needs the lifting env (robocrane.env.make_vec), "
                                f"got {type(envs).__name__}")
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise InvalidInputError(f"the demonstration count must be a positive integer, got {count!r}")
    rng = np.random.default_rng([seed, 31415])
    rows = rng.permutation(len(pool))
    rows = np.resize(rows, count)  # repeats only when more episodes than scenarios are asked for
    n = envs.num_envs
    obs_rows, act_rows, rew_rows, ep_rows, success = [], [], [], [], []
    steps = 0
    for first in range(0, count, n):
        batch = np.resize(rows[first:first + n], n)  # the last batch is padded with repeats, not recorded
        keep = np.arange(n) < min(n, count - first)
        obs, _ = envs.reset(seed=seed + first, options={"scenario": batch})
        chosen = pool.take(batch)
        path = waypoints(world, chosen, np.maximum(chosen.variant, 0), dynamics.step_size)
        index = np.zeros(n, dtype=np.intp)
        running = keep.copy()
        reached = np.zeros(n, dtype=bool)
        episode = first + np.arange(n)
        while running.any():
            actions = planner_actions(path, index, envs.state["hook"].copy(), dynamics.step_size)
            next_obs, reward, terminated, truncated, info = envs.step(actions)
            steps += n
            obs_rows.append(obs[running])
            act_rows.append(actions[running])
            rew_rows.append(np.asarray(reward, dtype=np.float64)[running])
            ep_rows.append(episode[running])
            done = np.asarray(terminated) | np.asarray(truncated)
            reached |= running & done & np.asarray(info["is_success"], dtype=bool)
            running &= ~done
            obs = next_obs
        success.append(reached[keep])
    order = np.argsort(np.concatenate(ep_rows), kind="stable")  # each episode's rows together, in order
    return Demonstrations(
        obs=np.concatenate(obs_rows)[order].astype(np.float32),
        actions=np.concatenate(act_rows)[order],
        rewards=np.concatenate(rew_rows)[order],
        episode=np.concatenate(ep_rows)[order].astype(np.intp),
        success=np.concatenate(success),
        steps=steps,
    )


def clone(policy: Any, demos: Demonstrations, returns: npt.NDArray[np.float64], epochs: int,
          generator: torch.Generator) -> tuple[float, float]:
    """Fit the actor's mean to the demonstrated actions and the critic to ``returns`` (MSE, Adam).

    Args:
        policy: The :class:`robocrane.rl.networks.Policy` to fit (its observation normalizer, if any, is
            updated with the demonstrations first).
        demos: The demonstrations.
        returns: Critic targets, ``(n,)`` (:meth:`Demonstrations.returns`).
        epochs: Passes over the transitions.
        generator: Shuffles the minibatches.

    Returns:
        The last epoch's mean actor and critic losses.
    """
    if policy.obs_normalizer is not None:
        policy.obs_normalizer.update(demos.obs)
    model = policy.model
    obs = torch.as_tensor(policy.normalize(demos.obs))
    actions = torch.as_tensor(demos.actions, dtype=torch.float32)
    targets = torch.as_tensor(returns, dtype=torch.float32)
    params = [p for name, p in model.named_parameters() if name != "log_std"]
    optimizer = torch.optim.Adam(params, lr=CLONE_LEARNING_RATE)
    n = len(obs)
    actor_loss = critic_loss = float("nan")
    for _ in range(epochs):
        order = torch.randperm(n, generator=generator)
        sums, count = [0.0, 0.0], 0
        for idx in order.split(CLONE_MINIBATCH):
            mean = model.actor(obs[idx])
            a_loss = ((mean - actions[idx]) ** 2).mean()
            c_loss = ((model.value(obs[idx]) - targets[idx]) ** 2).mean()
            optimizer.zero_grad()
            (a_loss + c_loss).backward()
            optimizer.step()
            sums[0] += a_loss.item()
            sums[1] += c_loss.item()
            count += 1
        actor_loss, critic_loss = sums[0] / count, sums[1] / count
    return actor_loss, critic_loss
