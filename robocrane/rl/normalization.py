"""Running statistics: observation normalization and reward scaling (numpy only, float64).

Reward scaling follows Engstrom et al. (2020), "Implementation matters in deep policy gradients":
each environment keeps its discounted return ``R_t = gamma * R_{t-1} + r_t`` (reset to 0 at an
episode end), a running variance of ``R_t`` is kept over all environments and steps, and the
reward fed to the learner is ``clip(r_t / sqrt(var(R) + eps), -clip, clip)``. The mean is not
subtracted, so the reward's sign (and thus what "good" means) is kept.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from robocrane.errors import InvalidInputError

__all__ = ["ObsNormalizer", "RewardScaler", "RunningMeanStd"]

FloatArray = npt.NDArray[np.float64]


class RunningMeanStd:
    """Mean and (population) variance of a stream of vectors, merged batch by batch.

    The merge is Chan et al.'s parallel algorithm, exact up to rounding: after any sequence of
    :meth:`update` calls, ``mean`` and ``var`` equal ``np.mean`` / ``np.var`` of all rows seen.

    Args:
        shape: Shape of one sample (``()`` for scalars).
    """

    def __init__(self, shape: tuple[int, ...] = ()):
        self.mean: FloatArray = np.zeros(shape, dtype=np.float64)
        self.var: FloatArray = np.ones(shape, dtype=np.float64)
        self.count = 0

    @property
    def shape(self) -> tuple[int, ...]:
        """Shape of one sample."""
        return tuple(self.mean.shape)

    def update(self, batch: npt.ArrayLike) -> None:
        """Merge a batch of samples, shape ``(n, *shape)``; an empty batch changes nothing."""
        x = np.asarray(batch, dtype=np.float64).reshape((-1, *self.shape))
        n = x.shape[0]
        if n == 0:
            return
        batch_mean = x.mean(axis=0)
        batch_var = x.var(axis=0)
        if self.count == 0:
            self.mean, self.var, self.count = batch_mean, batch_var, n
            return
        total = self.count + n
        delta = batch_mean - self.mean
        m2 = self.var * self.count + batch_var * n + delta**2 * self.count * n / total
        self.mean = self.mean + delta * n / total
        self.var = m2 / total
        self.count = total

    def state_dict(self) -> dict[str, Any]:
        """Plain lists and ints (safe for ``torch.load(weights_only=True)`` and JSON)."""
        return {"mean": self.mean.tolist(), "var": self.var.tolist(), "count": int(self.count)}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`state_dict` output.

        Raises:
            InvalidInputError: If the shapes differ or the values are not finite.
        """
        mean = np.asarray(state["mean"], dtype=np.float64)
        var = np.asarray(state["var"], dtype=np.float64)
        if mean.shape != self.shape or var.shape != self.shape:
            raise InvalidInputError(f"running statistics have shape {mean.shape}/{var.shape}, expected {self.shape}")
        if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)):
            raise InvalidInputError("running statistics contain non-finite or negative-variance values")
        self.mean, self.var, self.count = mean, var, int(state["count"])


class ObsNormalizer:
    """``clip((obs - mean) / sqrt(var + eps), -clip, clip)`` with running statistics.

    Args:
        obs_dim: Observation length.
        clip: Bound of the normalized values.
        eps: Added to the variance.
    """

    def __init__(self, obs_dim: int, clip: float = 10.0, eps: float = 1e-8):
        self.rms = RunningMeanStd((obs_dim,))
        self.clip = clip
        self.eps = eps

    def update(self, obs: npt.ArrayLike) -> None:
        """Merge observations, shape ``(n, obs_dim)``."""
        self.rms.update(obs)

    def __call__(self, obs: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """Normalize ``obs`` (any leading shape) with the current statistics; float32 out."""
        x = np.asarray(obs, dtype=np.float64)
        z = (x - self.rms.mean) / np.sqrt(self.rms.var + self.eps)
        return np.clip(z, -self.clip, self.clip).astype(np.float32)


class RewardScaler:
    """Divide rewards by the running std of each environment's discounted return.

    Args:
        num_envs: Number of parallel environments.
        gamma: Discount of the tracked return (the learner's gamma).
        clip: Bound of the scaled rewards (guards the first steps, when the variance is tiny).
        eps: Added to the variance.
    """

    def __init__(self, num_envs: int, gamma: float, clip: float = 10.0, eps: float = 1e-8):
        self.returns: FloatArray = np.zeros(num_envs, dtype=np.float64)
        self.rms = RunningMeanStd(())
        self.gamma = gamma
        self.clip = clip
        self.eps = eps

    def __call__(self, rewards: npt.ArrayLike, dones: npt.ArrayLike, valid: npt.ArrayLike | None = None) -> FloatArray:
        """Scale one step of rewards and advance the tracked returns.

        Args:
            rewards: Raw rewards, shape ``(num_envs,)``.
            dones: Whether each episode ended at this step (terminated or truncated); the return restarts.
            valid: Which entries are real transitions (``False`` for gymnasium's next-step autoreset
                step, whose reward is not part of any episode); default all.

        Returns:
            The scaled rewards, shape ``(num_envs,)``.
        """
        r = np.asarray(rewards, dtype=np.float64)
        d = np.asarray(dones, dtype=bool)
        mask = np.ones_like(d) if valid is None else np.asarray(valid, dtype=bool)
        if r.shape != self.returns.shape or d.shape != self.returns.shape or mask.shape != self.returns.shape:
            raise InvalidInputError(f"expected arrays of shape {self.returns.shape}, got {r.shape} and {d.shape}")
        self.returns = np.where(mask, self.returns * self.gamma + r, self.returns)
        self.rms.update(self.returns[mask])
        scaled = self.scale(r)
        self.returns = np.where(d & mask, 0.0, self.returns)
        return scaled

    def scale(self, rewards: npt.ArrayLike) -> FloatArray:
        """Rewards (any shape) scaled by the current statistics, without advancing them."""
        r = np.asarray(rewards, dtype=np.float64)
        out: FloatArray = np.clip(r / np.sqrt(self.rms.var + self.eps), -self.clip, self.clip)
        return out

    def state_dict(self) -> dict[str, Any]:
        """Tracked returns and statistics as plain lists."""
        return {"returns": self.returns.tolist(), "rms": self.rms.state_dict()}

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`state_dict` (the tracked returns only if the env count matches)."""
        self.rms.load_state_dict(state["rms"])
        returns = np.asarray(state["returns"], dtype=np.float64)
        if returns.shape == self.returns.shape:
            self.returns = returns
