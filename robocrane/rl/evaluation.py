"""Deterministic evaluation: success ratio, the action coordination ratio xi_ac, failure breakdown.

The scenario set is fixed by the seed: one vector environment with one sub-environment per
episode, reset with ``seed`` (gymnasium gives sub-environment ``i`` seed ``seed + i``), and only
each sub-environment's first episode counts. The same seed therefore gives the same scenarios to
every policy, and another seed a fresh set.

The action coordination ratio is the paper's second equation numbered 11 (section 5.1),

    xi_ac = 1 / (n N) sum_j sum_i (|a_x| + |a_y| + |a_z|) / 3,

read as the mean over the N scenarios of each scenario's mean over its n_j steps (n varies per
scenario), with actions in metres (the policy's output in [-1, 1] times the env's step size).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
from gymnasium.vector import VectorEnv

from robocrane.errors import InvalidInputError
from robocrane.rl.episodes import autoreset_mode, ending_flag
from robocrane.rl.networks import Policy

__all__ = ["HELDOUT_POOL_SEED", "HELDOUT_SEED", "EvalResult", "evaluate", "evaluate_vector", "heldout_vec"]


class Actor(Protocol):
    """Anything that maps a batch of observations to actions (:class:`Policy`, or an adapter around another library)."""

    def act(self, obs: Any, deterministic: bool = True) -> Any:
        """Actions in [-1, 1], shape ``(n, act_dim)``, for observations of shape ``(n, obs_dim)``."""
        ...


#: Seed of the held-out scenario set used by training's periodic evaluation and the docs' tables;
#: far from the small training seeds, whose sub-environments use seeds ``seed + i``.
HELDOUT_SEED = 1_000_000

#: Seed of the scenario pool the held-out evaluation draws from. The lifting env draws every reset
#: from a fixed pool of solvable scenarios (pool seed 0 in training); evaluating on a pool drawn
#: with another seed keeps the evaluation scenarios out of the training pool.
HELDOUT_POOL_SEED = 1

#: Info keys that name why a terminated, unsuccessful episode ended.
COLLISION_KEY = "collision"
WORKING_SPACE_KEY = "out_of_workspace"


@dataclass(frozen=True)
class EvalResult:
    """Outcome of :func:`evaluate` over a fixed scenario set (ratios over ``episodes``)."""

    case: int | None
    """Case study 1-4 (``None`` for a custom environment)."""
    episodes: int
    """Scenarios evaluated (one episode each)."""
    success: float
    """Fraction of episodes that reached the target."""
    xi_ac: float
    """Action coordination ratio [m per axis per step]."""
    collision: float
    """Fraction that ended in a collision."""
    working_space: float
    """Fraction that left the allowable working space."""
    timeout: float
    """Fraction that hit the step limit."""
    mean_length: float
    """Mean episode length [steps]."""

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (for ``--json``)."""
        return asdict(self)


def _unwrap_step_size(envs: VectorEnv) -> float:
    """Metres per unit action: ``envs.dynamics.step_size`` (the lifting env), ``envs.step_size``, else 1."""
    dynamics = getattr(envs, "dynamics", None)
    step_size = getattr(dynamics, "step_size", None) if dynamics is not None else getattr(envs, "step_size", None)
    return 1.0 if step_size is None else float(np.mean(step_size))


def evaluate_vector(
    policy: Actor, envs: VectorEnv, seed: int, step_size: float | None = None, case: int | None = None
) -> EvalResult:
    """Run the deterministic policy for one episode in every sub-environment of ``envs``.

    Args:
        policy: The policy (its Gaussian mean is used).
        envs: A vector env; its ``num_envs`` is the number of scenarios.
        seed: Reset seed, which fixes the scenario set.
        step_size: Metres per unit action for xi_ac; default the env's ``dynamics.step_size``, else 1.
        case: Recorded in the result.

    Returns:
        Success ratio, xi_ac and the failure breakdown.
    """
    n = envs.num_envs
    autoreset_mode(envs)  # finished sub-environments are ignored afterwards, in either autoreset mode
    step_m = _unwrap_step_size(envs) if step_size is None else float(step_size)
    obs, _ = envs.reset(seed=seed)
    running = np.ones(n, dtype=bool)
    abs_action_sum, steps = np.zeros(n), np.zeros(n, dtype=np.int64)
    outcome = np.full(n, "", dtype=object)
    while running.any():
        action = np.asarray(policy.act(obs, deterministic=True), dtype=np.float32)
        obs, _, terminated, truncated, info = envs.step(action)
        abs_action_sum += np.where(running, np.abs(action).mean(axis=1) * step_m, 0.0)
        steps += running
        ended = running & np.logical_or(terminated, truncated)
        if ended.any():
            success = ending_flag(info, "is_success", n)
            collision = ending_flag(info, COLLISION_KEY, n)
            working = ending_flag(info, WORKING_SPACE_KEY, n)
            for i in np.flatnonzero(ended):
                outcome[i] = _classify(bool(success[i]), bool(terminated[i]), bool(collision[i]), bool(working[i]))
            running &= ~ended
    return EvalResult(
        case=case,
        episodes=n,
        success=float(np.mean(outcome == "success")),
        xi_ac=float(np.mean(abs_action_sum / np.maximum(steps, 1))),
        collision=float(np.mean(outcome == "collision")),
        working_space=float(np.mean(outcome == "working_space")),
        timeout=float(np.mean(outcome == "timeout")),
        mean_length=float(np.mean(steps)),
    )


def _classify(success: bool, terminated: bool, collision: bool, working_space: bool) -> str:
    if success:
        return "success"
    if not terminated:
        return "timeout"
    if collision:
        return "collision"
    if working_space:
        return "working_space"
    return "other"


def heldout_vec(case: int, num_envs: int, seed: int, pool_seed: int = HELDOUT_POOL_SEED) -> VectorEnv:
    """A lifting vector env of ``case`` whose resets draw from the held-out scenario pool.

    Raises:
        InvalidInputError: For an unknown case or a bad count.
    """
    from robocrane.env import make_vec  # lazy: gymnasium and the site files load only here

    envs: VectorEnv = make_vec(case, num_envs, seed, pool_seed=pool_seed)
    return envs


def evaluate(policy: Policy, case: int, episodes: int = 100, seed: int = HELDOUT_SEED) -> EvalResult:
    """Evaluate ``policy`` on ``episodes`` held-out scenarios of case study ``case`` (Table 6).

    Args:
        policy: The policy.
        case: Case study 1-4.
        episodes: Number of scenarios (the paper: 100).
        seed: Picks the scenarios from the held-out pool (default the set of docs/benchmarks.md).

    Raises:
        InvalidInputError: For a non-positive episode count or an unknown case.
    """
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise InvalidInputError(f"episodes must be a positive integer, got {episodes!r}")
    envs = heldout_vec(case, episodes, seed)
    try:
        return evaluate_vector(policy, envs, seed, case=case)
    finally:
        envs.close()
