"""The env's own planners on a lift: the shipped PPO-I policy and the scripted planner, rolled out in the env.

Both act on the hook (``CraneLiftEnv`` steps); the crane's configurations the env moves through are the
joint path. Planning time is the rollout's wall time from the reset state on (for the scripted planner
including its search for the variant that solves the scenario, :func:`robocrane.env.planner.solve_variant`),
the time a planner needs to produce the whole joint path. The reset itself (the scenario's checks, the start
configuration and its clearance) comes before the clock, as the same work does in
:class:`~robocrane.planning.problem.LiftProblem` for the OMPL planners; a later attempt's reset
(:func:`retried`) is on the clock.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np

from robocrane.env.distances import FloatArray

__all__ = ["retried", "rollout"]


def rollout(env: Any, start: tuple[Any, dict[str, Any]], act: Callable[[Any], Any], time_limit: float,
            t0: float) -> tuple[bool, FloatArray, str]:
    """Run ``act`` (observation -> action) in ``env`` from its reset state until the episode ends or
    ``time_limit`` seconds have passed since ``t0`` (``time.perf_counter()``).

    Args:
        env: The env, just reset to the lift.
        start: What that ``reset`` returned, ``(observation, info)``.
        act: The planner.
        time_limit: The budget [s].
        t0: The clock's start.

    Returns:
        ``(success, q_path (N, 7), reason)``: the configurations the crane moved through, the start first.
    """
    obs, info = start
    rows = [info["q"]]
    while True:
        if time.perf_counter() - t0 > time_limit:
            return False, _moves(rows), f"stopped at the time limit ({time_limit:g} s) after {env.steps} steps"
        obs, _, terminated, truncated, info = env.step(act(obs))
        rows.append(info["q"])
        if terminated or truncated:
            break
    path = _moves(rows)
    if info["is_success"]:
        return True, path, f"reached the target in {env.steps} steps"
    if info["collision"]:
        return False, path, f"collision at step {env.steps}"
    if info["out_of_workspace"]:
        return False, path, f"left the working space at step {env.steps} (a move the crane cannot make)"
    return False, path, f"no arrival within the step limit ({env.steps} steps)"


def retried(env: Any, scenario: Any, start: tuple[Any, dict[str, Any]], first: Callable[[Any], Any],
            again: Callable[[Any], Any] | None, time_limit: float, t0: float) -> tuple[bool, FloatArray, str]:
    """:func:`rollout` of ``first``; while it fails before ``time_limit``, ``again`` (when given) from the
    lift's start (``env`` reset to ``scenario`` again, on the clock), until one reaches the target or the time
    is up.

    PPO-I's planner: ``first`` is the policy's mean, ``again`` its Gaussian sampled (docs/planning.md). The
    answer is the last rollout's; its reason says which attempt it was and how the first one ended.
    """
    success, path, reason = rollout(env, start, first, time_limit, t0)
    first_reason, attempt = reason, 1
    while again is not None and not success and time.perf_counter() - t0 <= time_limit:
        attempt += 1
        success, path, reason = rollout(env, env.reset(options={"scenario": scenario}), again, time_limit, t0)
    if attempt > 1:
        reason = f"{reason} (attempt {attempt}: the first one ended with {first_reason})"
    return success, path, reason


def _moves(rows: list[FloatArray]) -> FloatArray:
    """The configurations ``rows`` as ``(N, 7)``, each one the same as its predecessor left out (a refused step
    leaves the crane where it was): compared once per rollout rather than once per step."""
    q = np.array(rows, dtype=np.float64)
    keep = np.ones(len(q), dtype=bool)
    keep[1:] = np.any(q[1:] != q[:-1], axis=1)
    out: FloatArray = q[keep]
    return out
