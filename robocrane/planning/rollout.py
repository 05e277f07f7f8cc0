"""The env's own planners on a lift: the shipped PPO-I policy and the scripted planner, rolled out in the env.

Both act on the hook (``CraneLiftEnv`` steps); the crane's configurations the env moves through are the
joint path. Planning time is the rollout's wall time (for the scripted planner including its search for
the variant that solves the scenario, :func:`robocrane.env.planner.solve_variant`), the time a planner
needs to produce the whole joint path.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from robocrane.env.distances import FloatArray
from robocrane.env.scenarios import Scenario

__all__ = ["rollout"]


def rollout(env: Any, scenario: Scenario, act: Callable[[Any], Any], time_limit: float,
            t0: float) -> tuple[bool, FloatArray, str]:
    """Run ``act`` (observation -> action) on ``scenario`` in ``env`` until the episode ends or ``time_limit``
    seconds have passed since ``t0`` (``time.perf_counter()``).

    Returns:
        ``(success, q_path (N, 7), reason)``: the configurations the crane moved through, the start first.
    """
    obs, info = env.reset(options={"scenario": scenario})
    rows = [np.asarray(info["q"], dtype=np.float64)]
    while True:
        if time.perf_counter() - t0 > time_limit:
            return False, np.array(rows), f"stopped at the time limit ({time_limit:g} s) after {env.steps} steps"
        obs, _, terminated, truncated, info = env.step(act(obs))
        q = np.asarray(info["q"], dtype=np.float64)
        if np.any(q != rows[-1]):  # a refused step leaves the crane where it was
            rows.append(q)
        if terminated or truncated:
            break
    path = np.array(rows)
    if info["is_success"]:
        return True, path, f"reached the target in {env.steps} steps"
    if info["collision"]:
        return False, path, f"collision at step {env.steps}"
    if info["out_of_workspace"]:
        return False, path, f"left the working space at step {env.steps} (a move the crane cannot make)"
    return False, path, f"no arrival within the step limit ({env.steps} steps)"
