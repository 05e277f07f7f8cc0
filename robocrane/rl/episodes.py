"""Episode bookkeeping over a gymnasium vector env: returns, lengths, success, autoreset mode."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from gymnasium.vector import AutoresetMode, VectorEnv

from robocrane.errors import InvalidInputError

__all__ = ["EpisodeStats", "EpisodeTracker", "autoreset_mode", "ending_flag", "info_flag"]


def autoreset_mode(envs: VectorEnv) -> AutoresetMode:
    """The vector env's autoreset mode (gymnasium's default, NEXT_STEP, when unspecified).

    Raises:
        InvalidInputError: For ``AutoresetMode.DISABLED``, which training cannot use.
    """
    mode = AutoresetMode(envs.metadata.get("autoreset_mode", AutoresetMode.NEXT_STEP))
    if mode is AutoresetMode.DISABLED:
        raise InvalidInputError("the vector env has autoreset disabled; use NEXT_STEP or SAME_STEP")
    return mode


def info_flag(info: dict[str, Any], key: str, num_envs: int) -> npt.NDArray[np.bool_]:
    """A boolean per environment from a vector-env info dict (False where the key is absent)."""
    if key not in info:
        return np.zeros(num_envs, dtype=bool)
    values = np.asarray(info[key]).astype(bool).reshape(num_envs)
    mask = np.asarray(info.get(f"_{key}", np.ones(num_envs, dtype=bool)), dtype=bool).reshape(num_envs)
    return values & mask


def ending_flag(info: dict[str, Any], key: str, num_envs: int) -> npt.NDArray[np.bool_]:
    """A flag of the step each environment just took, also where that step ended an episode.

    In ``AutoresetMode.SAME_STEP`` gymnasium resets a finished sub-environment within the step and
    returns the *reset's* info in its place; the ending step's info moves to ``info["final_info"]``
    (marked by ``info["_final_info"]``). Read there for those environments, as :func:`info_flag`
    everywhere else (next-step autoreset has no ``final_info``).
    """
    flags = info_flag(info, key, num_envs)
    final = info.get("final_info")
    if isinstance(final, dict):
        ended = np.asarray(info.get("_final_info", np.ones(num_envs, dtype=bool)), dtype=bool).reshape(num_envs)
        flags = np.where(ended, info_flag(final, key, num_envs), flags)
    return flags


@dataclass(frozen=True)
class EpisodeStats:
    """Episodes finished since the last :meth:`EpisodeTracker.pop`."""

    count: int
    mean_return: float
    mean_length: float
    success: float


class EpisodeTracker:
    """Accumulates raw returns and lengths per environment and records finished episodes.

    Args:
        num_envs: Number of parallel environments.
    """

    def __init__(self, num_envs: int):
        self.num_envs = num_envs
        self.returns = np.zeros(num_envs, dtype=np.float64)
        self.lengths = np.zeros(num_envs, dtype=np.int64)
        self._done_returns: list[float] = []
        self._done_lengths: list[int] = []
        self._done_success: list[bool] = []

    def step(self, rewards: npt.ArrayLike, dones: npt.ArrayLike, valid: npt.ArrayLike, info: dict[str, Any]) -> None:
        """Account one vector step (``valid`` False marks next-step autoreset transitions)."""
        r = np.asarray(rewards, dtype=np.float64)
        d = np.asarray(dones, dtype=bool)
        ok = np.asarray(valid, dtype=bool)
        if r.shape != (self.num_envs,):
            raise InvalidInputError(f"expected {self.num_envs} rewards, got shape {r.shape}")
        self.returns += np.where(ok, r, 0.0)
        self.lengths += ok
        finished = d & ok
        if finished.any():
            success = ending_flag(info, "is_success", self.num_envs)
            for i in np.flatnonzero(finished):
                self._done_returns.append(float(self.returns[i]))
                self._done_lengths.append(int(self.lengths[i]))
                self._done_success.append(bool(success[i]))
            self.returns[finished] = 0.0
            self.lengths[finished] = 0

    def pop(self) -> EpisodeStats:
        """Statistics of the episodes finished since the last call (NaN means when none)."""
        count = len(self._done_returns)
        if count == 0:
            stats = EpisodeStats(0, float("nan"), float("nan"), float("nan"))
        else:
            stats = EpisodeStats(
                count,
                float(np.mean(self._done_returns)),
                float(np.mean(self._done_lengths)),
                float(np.mean(self._done_success)),
            )
        self._done_returns, self._done_lengths, self._done_success = [], [], []
        return stats
