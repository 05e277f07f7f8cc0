"""The equations of section 3.4: GAE (equations 10-11) and the clipped surrogate (equation 9).

The critic's MSE (equation 13) is one line in :mod:`robocrane.rl.ppo`.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import torch

from robocrane.errors import InvalidInputError

__all__ = ["clipped_surrogate_loss", "compute_gae"]


def compute_gae(
    rewards: npt.ArrayLike,
    values: npt.ArrayLike,
    next_values: npt.ArrayLike,
    terminated: npt.ArrayLike,
    dones: npt.ArrayLike,
    gamma: float,
    gae_lambda: float,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Generalized advantage estimates and returns over a rollout (equations 10-11).

    ``delta_t = r_t + gamma * V(s_{t+1}) * (1 - terminated_t) - V(s_t)`` (equation 11) and
    ``A_t = delta_t + gamma * lambda * (1 - done_t) * A_{t+1}`` (equation 10 written recursively,
    cut at episode ends and at the rollout's end). A truncated episode (time limit) still
    bootstraps from ``V(s_{t+1})``, the value of its last state; a terminated one does not.

    Args:
        rewards: ``r_t``, shape ``(T, ...)`` (e.g. ``(T, num_envs)``).
        values: ``V(s_t)``, same shape.
        next_values: ``V(s_{t+1})`` of the state step ``t`` reached (the final state of an episode
            that ended at ``t``), same shape.
        terminated: Episode ended in a terminal state at ``t`` (no bootstrap), same shape.
        dones: Episode ended at ``t`` for any reason (terminated or truncated), same shape.
        gamma: Discount factor in [0, 1].
        gae_lambda: GAE parameter lambda in [0, 1].

    Returns:
        ``(advantages, returns)`` with ``returns = advantages + values`` (the critic's target R_t).

    Raises:
        InvalidInputError: If the shapes differ.
    """
    r = np.asarray(rewards, dtype=np.float64)
    v = np.asarray(values, dtype=np.float64)
    v_next = np.asarray(next_values, dtype=np.float64)
    term = np.asarray(terminated, dtype=bool)
    done = np.asarray(dones, dtype=bool)
    shapes = {a.shape for a in (r, v, v_next, term, done)}
    if len(shapes) != 1 or r.ndim == 0:
        raise InvalidInputError(f"compute_gae needs arrays of one shape (T, ...), got {sorted(map(str, shapes))}")
    delta = r + gamma * v_next * (~term) - v
    advantages = np.zeros_like(r)
    running = np.zeros_like(r[0])
    for t in range(r.shape[0] - 1, -1, -1):
        running = delta[t] + gamma * gae_lambda * (~done[t]) * running
        advantages[t] = running
    return advantages, advantages + v


def clipped_surrogate_loss(
    log_ratio: torch.Tensor, advantages: torch.Tensor, clip_coef: float
) -> tuple[torch.Tensor, float]:
    """Negated mean of equation 9, ``-E[min(rho A, clip(rho, 1 - eps, 1 + eps) A)]``, to minimize.

    Args:
        log_ratio: ``log pi_new(a|s) - log pi_old(a|s)``, shape ``(b,)``.
        advantages: ``A_t``, shape ``(b,)``.
        clip_coef: epsilon.

    Returns:
        ``(loss, clip_fraction)``: the scalar loss and the fraction of ratios outside [1 - eps, 1 + eps].
    """
    ratio = log_ratio.exp()
    unclipped = ratio * advantages
    clipped = ratio.clamp(1.0 - clip_coef, 1.0 + clip_coef) * advantages
    loss = -torch.min(unclipped, clipped).mean()
    clip_fraction = float(((ratio - 1.0).abs() > clip_coef).float().mean())
    return loss, clip_fraction
