"""Deterministic evaluation: success ratio, the action coordination ratio xi_ac, failure breakdown.

The scenarios come from one of three pools (:mod:`robocrane.rl.pools`: training, validation, test). An
evaluation of ``episodes`` scenarios runs the pool's first ``episodes`` scenarios, one per sub-environment of
one vector environment, and counts each sub-environment's first episode; with a ``seed`` it draws them from
the pool instead (gymnasium's seed ``seed + i`` for sub-environment ``i``).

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
from robocrane.rl.config import observation_of
from robocrane.rl.episodes import autoreset_mode, ending_flag
from robocrane.rl.networks import Policy
from robocrane.rl.pools import EVAL_SEED, POOL_SCENARIOS, POOLS, TRAINING_SCENARIOS

__all__ = ["EvalResult", "evaluate", "evaluate_vector", "pool_vec"]


class Actor(Protocol):
    """Anything that maps a batch of observations to actions (:class:`Policy`, or an adapter around another library)."""

    def act(self, obs: Any, deterministic: bool = True) -> Any:
        """Actions in [-1, 1], shape ``(n, act_dim)``, for observations of shape ``(n, obs_dim)``."""
        ...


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
    policy: Actor, envs: VectorEnv, seed: int | None = None, step_size: float | None = None, case: int | None = None
) -> EvalResult:
    """Run the deterministic policy for one episode in every sub-environment of ``envs``.

    Args:
        policy: The policy (its Gaussian mean is used).
        envs: A vector env; its ``num_envs`` is the number of scenarios.
        seed: None: sub-environment ``i`` runs pool scenario ``i`` (the lifting env's
            ``reset(options={"scenario": rows})``); else the reset seed, which draws the scenarios.
        step_size: Metres per unit action for xi_ac; default the env's ``dynamics.step_size``, else 1.
        case: Recorded in the result.

    Returns:
        Success ratio, xi_ac and the failure breakdown.
    """
    n = envs.num_envs
    autoreset_mode(envs)  # finished sub-environments are ignored afterwards, in either autoreset mode
    step_m = _unwrap_step_size(envs) if step_size is None else float(step_size)
    if seed is None:
        obs, _ = envs.reset(seed=EVAL_SEED, options={"scenario": np.arange(n)})
    else:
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


def pool_vec(case: int, num_envs: int, pool: str = "validation", observation: str = "paper") -> VectorEnv:
    """A lifting vector env of ``case`` whose resets draw from scenario pool ``pool`` ("training", "validation"
    or "test"; the training pool has 2,048 scenarios, the others :data:`POOL_SCENARIOS`), with the
    observation ``observation`` ("paper" or "crane", a policy's ``config.observation``).

    Raises:
        InvalidInputError: For an unknown case or pool, or a bad count.
    """
    from robocrane.env import make_vec  # lazy: gymnasium and the site files load only here

    if pool not in POOLS:
        raise InvalidInputError(f"pool must be one of {', '.join(POOLS)}, got {pool!r}")
    size = TRAINING_SCENARIOS if pool == "training" else POOL_SCENARIOS
    envs: VectorEnv = make_vec(case, num_envs, EVAL_SEED, pool_seed=POOLS[pool], pool_size=size,
                               observation=observation)
    return envs


def evaluate(policy: Policy, case: int, episodes: int = POOL_SCENARIOS, pool: str = "test",
             seed: int | None = None) -> EvalResult:
    """Evaluate ``policy`` on ``episodes`` scenarios of case study ``case``'s ``pool`` (Table 6).

    Args:
        policy: The policy.
        case: Case study 1-4.
        episodes: Number of scenarios: the pool's first ``episodes`` (the paper: 100; at most
            :data:`POOL_SCENARIOS` unless ``seed`` is given).
        pool: "test" (default: the reported results), "validation" (every choice) or "training".
        seed: None: the pool's first ``episodes`` scenarios; else the seed of ``episodes`` scenarios drawn
            from the pool (a fresh set per seed, with repeats).

    Raises:
        InvalidInputError: For a non-positive or too large episode count, an unknown pool or case.
    """
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes < 1:
        raise InvalidInputError(f"episodes must be a positive integer, got {episodes!r}")
    if seed is None and episodes > POOL_SCENARIOS:
        raise InvalidInputError(f"the {pool} pool has {POOL_SCENARIOS} scenarios, got episodes={episodes}; "
                                f"give a seed to draw more (with repeats)")
    envs = pool_vec(case, episodes, pool, observation_of(policy))
    try:
        return evaluate_vector(policy, envs, seed, case=case)
    finally:
        envs.close()
