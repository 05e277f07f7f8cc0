"""``plan``: one lift planned by one planner, the interface every planner of the benchmark shares."""

from __future__ import annotations

import gc
import math
import time
from typing import Any

import numpy as np

from robocrane._checks import check_seed, is_real
from robocrane.env.scenarios import Scenario
from robocrane.errors import InvalidInputError
from robocrane.planning.problem import LiftProblem
from robocrane.planning.result import PlanResult
from robocrane.planning.scenarios import benchmark_scenarios
from robocrane.rl.config import observation_of

__all__ = ["CASES", "PLANNERS", "check_case", "check_planner", "check_time_limit", "lift_env", "plan"]

#: Every planner :func:`plan` knows: the shipped PPO-I policies, the scripted planner, OMPL's RRT-Connect, RRT*
#: and BIT* (:mod:`robocrane.planning.ompl_planners`).
PLANNERS = ("ppo-i", "scripted", "rrtconnect", "rrtstar", "bitstar")

#: The case studies (section 5.1).
CASES = (1, 2, 3, 4)

_ENVS: dict[tuple[int, str], Any] = {}
_POLICIES: dict[int, Any] = {}


def lift_env(case: int, observation: str = "paper") -> Any:
    """The ``CraneLiftEnv`` of ``case`` the planners share in this process (default settings, the observation
    ``observation``; a small pool, since every lift is given explicitly)."""
    if (case, observation) not in _ENVS:
        from robocrane.env import CraneLiftEnv

        _ENVS[case, observation] = CraneLiftEnv(case=case, pool_size=64, observation=observation)
    return _ENVS[case, observation]


def check_planner(planner: Any) -> str:
    """``planner`` when it is a known planner name, else :class:`InvalidInputError` listing them."""
    if not isinstance(planner, str) or planner not in PLANNERS:
        raise InvalidInputError(f"unknown planner {planner!r}; the planners are {', '.join(PLANNERS)}")
    return planner


def check_time_limit(time_limit: Any) -> float:
    """``time_limit`` as a positive finite number of seconds, else :class:`InvalidInputError`."""
    if not is_real(time_limit) or not math.isfinite(time_limit) or time_limit <= 0:
        raise InvalidInputError(f"time_limit must be a positive finite number of seconds, got {time_limit!r}")
    return float(time_limit)


def check_case(case: Any) -> int:
    """``case`` when it is 1, 2, 3 or 4, else :class:`InvalidInputError`."""
    if isinstance(case, bool) or not isinstance(case, (int, np.integer)) or int(case) not in CASES:
        raise InvalidInputError(f"unknown case {case!r}; the cases are 1, 2, 3, 4")
    return int(case)


def plan(case: int, scenario: Scenario | int, planner: str = "rrtconnect", time_limit: float = 5.0,
         seed: int = 0) -> PlanResult:
    """Plan one lift of ``case`` with ``planner``.

    Args:
        case: The case study (1-4): site, crane setups and the env's rules.
        scenario: The lift: a :class:`~robocrane.env.scenarios.Scenario`, or an index into the benchmark's
            published lifts of the case (:func:`~robocrane.planning.scenarios.benchmark_scenarios`).
        planner: One of :data:`PLANNERS`.
        time_limit: The planner's budget [s]: OMPL's search time (path simplification takes up to a fifth of it
            more), the wall time after which a rollout stops.
        seed: OMPL's seed. OMPL takes its global seed only before its first sampler exists, so the first OMPL
            plan of the process sets it and fixes the random sequence of every OMPL plan after it; a later plan
            with another seed warns that it has no effect. PPO-I's sampled attempts draw from a torch generator
            seeded with it for each plan. The scripted planner is deterministic.

    Returns:
        The :class:`PlanResult`; a lift the planner could not plan is ``success=False`` with the reason.

    Raises:
        InvalidInputError: For an unknown case or planner, a time limit that is not a positive finite number, a
            negative seed, or a malformed scenario.
        BackendUnavailableError: Without the ``plan`` extra (OMPL) or the ``rl`` extra (PPO-I).
    """
    case = check_case(case)
    planner = check_planner(planner)
    limit = check_time_limit(time_limit)
    seed_value = check_seed(seed, "seed")
    if seed_value is None:
        raise InvalidInputError("seed must be a non-negative integer, got None")
    scen = _scenario(case, scenario)
    policy = _policy(case) if planner == "ppo-i" else None
    env = lift_env(case, observation_of(policy))  # the shipped policy observes what it was trained on
    act, again = _actor(planner, env, policy, seed_value)
    problem = LiftProblem(env.world, scen, env.dynamics.goal_tolerance)
    if act is None:
        from robocrane.planning.ompl_planners import prepare

        prepare(problem)  # OMPL's import and the compiled kernels' loading, before the clock starts
    else:
        from robocrane.planning.rollout import retried

        # the lift's start state (the checks, start configuration and clearance LiftProblem made for the OMPL
        # planners, made again by the env), before the clock starts as the LiftProblem is
        start = env.reset(options={"scenario": scen})
    t0, cpu0 = time.perf_counter(), time.process_time()
    if act is not None:
        success, q_path, reason = retried(env, scen, start, act, again, limit, t0)
    else:
        from robocrane.planning.ompl_planners import ompl_plan

        success, q_path, reason = ompl_plan(problem, planner, limit, seed_value)
    elapsed, cpu = time.perf_counter() - t0, time.process_time() - cpu0
    if act is None:
        gc.collect()  # OMPL's objects and the Python validators reference each other: free them, untimed
    return PlanResult(planner=planner, case=case, success=bool(success), q_path=q_path,
                      hook_path=problem.hooks(q_path), planning_time_s=elapsed, reason=reason,
                      planning_cpu_s=cpu)


def _scenario(case: int, scenario: Any) -> Scenario:
    if isinstance(scenario, Scenario):
        return Scenario(scenario.setup, scenario.start, scenario.target, scenario.others)  # no planner hint
    if isinstance(scenario, bool) or not isinstance(scenario, (int, np.integer)):
        raise InvalidInputError(f"scenario must be a Scenario or an index of the benchmark's lifts, got {scenario!r}")
    lifts = benchmark_scenarios(case)
    if not 0 <= int(scenario) < len(lifts):
        raise InvalidInputError(f"scenario must be an index in [0, {len(lifts)}) of case {case}'s lifts, "
                                f"got {scenario}")
    return lifts.scenarios[int(scenario)]


def _policy(case: int) -> Any:
    """The shipped PPO-I policy of ``case`` (loaded once per process)."""
    if case not in _POLICIES:
        from robocrane.rl.shipped import shipped_policy

        _POLICIES[case] = shipped_policy(case)
    return _POLICIES[case]


def _actor(planner: str, env: Any, policy: Any, seed: int) -> tuple[Any, Any]:
    """The rollout's observation -> action function and the one of its later attempts (None: no retry), or
    ``(None, None)`` for an OMPL planner."""
    if planner == "scripted":
        from robocrane.env.planner import ScriptedPlanner

        return ScriptedPlanner(env), None
    if planner == "ppo-i":
        import torch

        generator = torch.Generator().manual_seed(seed)

        def sampled(obs: Any) -> Any:
            return policy.act(obs, deterministic=False, generator=generator)

        policy.act(env.observation())  # torch's first calls cost a few hundred ms: not the planner's time
        policy.act(env.observation(), deterministic=False, generator=torch.Generator())
        return policy.act, sampled
    return None, None
