"""Fixtures for the RL tests: a tiny point-mass goal-reaching env (gymnasium, real spaces).

The env mirrors the lifting task's interface (observation float32 (14,), action Box(-1, 1, (3,)),
``info["is_success"]``, terminated on success or leaving the box, truncated at the step limit) so the
algorithm can be tested in seconds without the crane.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import pytest


class PointReachEnv(gym.Env[np.ndarray, np.ndarray]):
    """Move a point in the cube [-1, 1]^3 to a random goal within ``tolerance``.

    Observation (14): position (3), goal (3), unit vector to the goal (3), unit vector from the start to
    the goal (3), distance ratio (1), distance to the nearest cube face (1). Action: displacement of
    ``step_size`` times the action per axis. Reward: 5 x progress towards the goal - 0.05 per step,
    +10 on success, -10 when leaving the cube.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, tolerance: float = 0.2, step_size: float = 0.2, max_steps: int = 40):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (14,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.tolerance, self.step_size, self.max_steps = tolerance, step_size, max_steps

    def _obs(self) -> np.ndarray:
        to_goal = self.goal - self.pos
        dist = float(np.linalg.norm(to_goal))
        unit = to_goal / max(dist, 1e-9)
        face = float(np.min(1.0 - np.abs(self.pos)))
        return np.concatenate([self.pos, self.goal, unit, self.start_dir, [dist / self.start_dist, face]]).astype(
            np.float32
        )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.pos = self.np_random.uniform(-0.8, 0.8, 3)
        self.goal = self.np_random.uniform(-0.8, 0.8, 3)
        while np.linalg.norm(self.goal - self.pos) < 0.5:
            self.goal = self.np_random.uniform(-0.8, 0.8, 3)
        self.start_dist = float(np.linalg.norm(self.goal - self.pos))
        self.start_dir = (self.goal - self.pos) / self.start_dist
        self.steps = 0
        return self._obs(), {"is_success": False}

    def step(self, action: np.ndarray):
        before = float(np.linalg.norm(self.goal - self.pos))
        self.pos = self.pos + self.step_size * np.clip(action, -1.0, 1.0)
        self.steps += 1
        after = float(np.linalg.norm(self.goal - self.pos))
        reward = 5.0 * (before - after) - 0.05
        success = after < self.tolerance
        outside = bool(np.any(np.abs(self.pos) > 1.0))
        if success:
            reward += 10.0
        elif outside:
            reward -= 10.0
        terminated = success or outside
        truncated = (not terminated) and self.steps >= self.max_steps
        info = {"is_success": success, "working_space": outside, "collision": False}
        return self._obs(), reward, terminated, truncated, info


@pytest.fixture(scope="session")
def make_point_env() -> type[PointReachEnv]:
    """A factory of PointReachEnv instances (the class itself)."""
    return PointReachEnv


class ScriptedEnv(gym.Env[np.ndarray, np.ndarray]):
    """Episodes of a fixed length with hand-countable rewards and a fixed ending, for bookkeeping tests.

    Observation ``[env_id, k, episode]`` (``k`` steps taken in the current episode, ``episode`` the
    0-based episode index since construction); action Box(-1, 1, (3,)), ignored. Step ``k`` (1-based)
    pays ``reward_scale * k``; the episode ends at ``k == length`` with ``ending``: "success" and
    "collision" and "out_of_workspace" terminate (with that info flag), "timeout" truncates.
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, env_id: int = 0, length: int = 3, reward_scale: float = 1.0, ending: str = "success"):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (3,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.env_id, self.length, self.reward_scale, self.ending = env_id, length, reward_scale, ending
        self.episode = -1

    def _obs(self) -> np.ndarray:
        return np.array([self.env_id, self.k, self.episode], dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.k, self.episode = 0, self.episode + 1
        return self._obs(), {"is_success": False}

    def step(self, action: np.ndarray):
        self.k += 1
        end = self.k == self.length
        info = {"is_success": end and self.ending == "success", "collision": end and self.ending == "collision",
                "out_of_workspace": end and self.ending == "out_of_workspace"}
        terminated = end and self.ending != "timeout"
        truncated = end and self.ending == "timeout"
        return self._obs(), self.reward_scale * self.k, terminated, truncated, info


@pytest.fixture(scope="session")
def make_scripted_env() -> type[ScriptedEnv]:
    """A factory of ScriptedEnv instances (the class itself)."""
    return ScriptedEnv
