"""PPO-I's planning time piece by piece, beside RRT-Connect's planning time on the same lifts (issue 16).

For each case, the first ``--episodes`` published lifts (``robocrane/planning/data/caseC.json``): ``plan`` with
``rrtconnect`` and with ``ppo-i`` (their ``planning_time_s``, one lift after the other), then the PPO-I rollout
again through :func:`robocrane.planning.rollout.rollout` itself, with its pieces timed: the env's reset (before
``plan``'s clock), the policy's ``act``, the env's ``step``, and the rest of the rollout's wall time (its own
bookkeeping). Medians over the lifts, of the wall and the CPU time (the steadier figure on shared cores); the
ratios are RRT-Connect's median over PPO-I's.

    python benchmarks/bench_rollout.py --episodes 100
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

import robocrane
from robocrane.planning import plan
from robocrane.planning.plan import lift_env
from robocrane.planning.rollout import rollout
from robocrane.planning.scenarios import benchmark_scenarios
from robocrane.rl.config import observation_of
from robocrane.rl.shipped import shipped_policy


class Timed:
    """``function`` with the wall time and count of its calls."""

    def __init__(self, function: Callable[..., Any]) -> None:
        self.function, self.seconds, self.calls = function, 0.0, 0

    def __call__(self, *args: Any) -> Any:
        t0 = time.perf_counter()
        out = self.function(*args)
        self.seconds += time.perf_counter() - t0
        self.calls += 1
        return out


class TimedSteps:
    """The env, its ``step`` timed (everything else passed through)."""

    def __init__(self, env: Any) -> None:
        self.env, self.step = env, Timed(env.step)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.env, name)


def pieces(env: Any, act: Callable[[Any], Any], scenario: Any) -> dict[str, float]:
    """One PPO-I rollout of ``scenario``: reset [s], and the rollout's wall time split into act, step, rest [s]."""
    t0 = time.perf_counter()
    start = env.reset(options={"scenario": scenario})
    reset = time.perf_counter() - t0
    timed_act, timed_env = Timed(act), TimedSteps(env)
    t0 = time.perf_counter()
    rollout(timed_env, start, timed_act, 5.0, t0)
    total = time.perf_counter() - t0
    return {"reset": reset, "act": timed_act.seconds, "step": timed_env.step.seconds,
            "rest": total - timed_act.seconds - timed_env.step.seconds, "steps": timed_act.calls}


def median(runs: list[dict[str, float]], key: str, per_step: bool = False) -> float:
    """The median of ``key`` over ``runs`` (per step with ``per_step``)."""
    return statistics.median(r[key] / (r["steps"] if per_step else 1) for r in runs)


def main() -> None:
    """Run and print the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--episodes", type=int, default=100, help="Published lifts per case (at most 100).")
    args = parser.parse_args()
    print(f"robocrane {robocrane.__version__}, Python {platform.python_version()}, {platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at the start; {args.episodes} lifts "
          f"per case, time limit 5 s\n")
    print("| case | RRT-Connect median: wall / CPU [ms] | PPO-I median: wall / CPU [ms] | ratio: wall / CPU | "
          "PPO-I steps | reset [us] | act [us/step] | env step [us/step] | rest [us/step] |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
    for case in args.cases:
        policy = shipped_policy(case)
        env = lift_env(case, observation_of(policy))
        lifts = benchmark_scenarios(case).scenarios[:args.episodes]
        plan(case, 0, "ppo-i")
        plan(case, 0, "rrtconnect")  # first calls: torch's, OMPL's import and the kernels' loading
        rrt, ppo, runs = [], [], []
        for i, scenario in enumerate(lifts):
            rrt.append(plan(case, i, "rrtconnect"))
            ppo.append(plan(case, i, "ppo-i"))
            runs.append(pieces(env, policy.act, scenario))
        r_med, p_med = (statistics.median(r.planning_time_s for r in rrt),
                        statistics.median(r.planning_time_s for r in ppo))
        r_cpu, p_cpu = (statistics.median(r.planning_cpu_s for r in rrt),
                        statistics.median(r.planning_cpu_s for r in ppo))
        print(f"| {case} | {r_med * 1e3:.2f} / {r_cpu * 1e3:.2f} | {p_med * 1e3:.2f} / {p_cpu * 1e3:.2f} | "
              f"{r_med / p_med:.1f} / {r_cpu / p_cpu:.1f} | {median(runs, 'steps'):.0f} "
              f"| {median(runs, 'reset') * 1e6:.0f} | {median(runs, 'act', True) * 1e6:.1f} | "
              f"{median(runs, 'step', True) * 1e6:.1f} | {median(runs, 'rest', True) * 1e6:.1f} |")


if __name__ == "__main__":
    main()
