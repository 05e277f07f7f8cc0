"""``robocrane env check``: gymnasium's env checker plus a seeded rollout, with every warning collected."""

from __future__ import annotations

import math
import warnings
from typing import Any

import gymnasium as gym
from gymnasium.utils.env_checker import check_env

__all__ = ["check_case"]


def check_case(case: int, seed: int = 0, steps: int = 200) -> dict[str, Any]:
    """Check the environment of ``case``: ``check_env`` (render included) and ``steps`` random steps.

    Returns:
        ``{"case", "passed", "warnings", "steps", "episodes", "return", "pool_size", "pool_drawn"}``;
        ``passed`` is False when the checker raised or warned.
    """
    from robocrane.env import ENV_ID

    messages: list[str] = []
    passed = True
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env: Any = gym.make(ENV_ID, case=case, disable_env_checker=True).unwrapped
        try:
            check_env(env)
        except AssertionError as exc:  # the checker's way of failing
            passed = False
            messages.append(f"check_env: {exc}")
        env.action_space.seed(seed)
        env.reset(seed=seed)
        total, episodes = 0.0, 0
        for _ in range(steps):
            _, reward, terminated, truncated, info = env.step(env.action_space.sample())
            total += float(reward)
            if not math.isfinite(float(reward)) or not env.observation_space.contains(env.observation()):
                passed = False
                messages.append("rollout: a reward or an observation left its space")
            if terminated or truncated:
                episodes += 1
                env.reset()
        env.close()
    messages += [str(w.message) for w in caught]
    return {"case": case, "passed": passed and not caught, "warnings": messages, "steps": steps,
            "episodes": episodes, "return": total, "pool_size": len(env.pool), "pool_drawn": env.pool_stats.drawn}
