"""Steps per second of the lifting environment: one environment and the native vector env at 64 and 256.

Random actions (uniform in [-1, 1]^3, fixed seed) on the full site of case 3 (the building, the
guardrail and the timber stacks), autoreset included, one process. Each configuration is timed in
several rounds, round-robin with the others so that load from other processes on the shared cores
falls on all alike. Two clocks: the process's CPU time (steps per CPU-second: the speed on one core of
its own, what the targets mean on a shared machine) and wall time; medians are printed with the load
average. The targets of issue 13: 80,000 steps/s for one environment, 500,000 at 64 and 1,000,000 at
256 environments. The kernels are compiled (or loaded from numba's cache) before the first round.

    python benchmarks/bench_env.py                 # as in docs/benchmarks.md
    python benchmarks/bench_env.py --rounds 9 --case 1
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np

from robocrane.env import CraneLiftEnv, CraneLiftVectorEnv, make_vec

SEED = 20261213
TARGETS = {"single env": 80_000, "vector, 64 envs": 500_000, "vector, 256 envs": 1_000_000}


def single_runner(case: int, steps: int) -> Callable[[], tuple[float, float]]:
    """A function running ``steps`` random steps of one env, returning (CPU, wall) seconds."""
    env = CraneLiftEnv(case=case)
    actions = np.random.default_rng(SEED).uniform(-1, 1, (steps, 3)).astype(np.float32)
    env.reset(seed=SEED)

    def run() -> tuple[float, float]:
        cpu, wall = time.process_time(), time.perf_counter()
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return time.process_time() - cpu, time.perf_counter() - wall

    return run


def vector_rollout(case: int, num_envs: int, calls: int) -> tuple[CraneLiftVectorEnv, np.ndarray]:
    """The benchmark's vector env of ``num_envs`` envs, reset, and its random actions for ``calls`` vector steps."""
    envs = make_vec(case, num_envs, seed=SEED)
    actions = np.random.default_rng(SEED).uniform(-1, 1, (calls, num_envs, 3)).astype(np.float32)
    envs.reset()
    return envs, actions


def vector_runner(case: int, num_envs: int, calls: int) -> Callable[[], tuple[float, float]]:
    """A function running ``calls`` vector steps of ``num_envs`` envs, returning (CPU, wall) seconds."""
    envs, actions = vector_rollout(case, num_envs, calls)

    def run() -> tuple[float, float]:
        cpu, wall = time.process_time(), time.perf_counter()
        for action in actions:
            envs.step(action)
        return time.process_time() - cpu, time.perf_counter() - wall

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=int, default=3, choices=(1, 2, 3, 4))
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--steps", type=int, default=60_000, help="env steps per sample and configuration")
    args = parser.parse_args()
    runners = {
        "single env": (single_runner(args.case, args.steps), args.steps),
        "vector, 64 envs": (vector_runner(args.case, 64, args.steps // 64), (args.steps // 64) * 64),
        "vector, 256 envs": (vector_runner(args.case, 256, args.steps // 256), (args.steps // 256) * 256),
    }
    cpu_rates: dict[str, list[float]] = {name: [] for name in runners}
    wall_rates: dict[str, list[float]] = {name: [] for name in runners}
    for fn, _ in runners.values():
        fn()  # warm-up (pools are built and kernels compiled at construction)
    for _ in range(args.rounds):
        for name, (fn, steps) in runners.items():
            cpu, wall = fn()
            cpu_rates[name].append(steps / cpu)
            wall_rates[name].append(steps / wall)
    print(f"robocrane env benchmark: case {args.case}, random actions, {args.rounds} rounds of {args.steps} steps")
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}, "
          f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(f"{'configuration':<18} {'steps/CPU-s':>12} {'min':>10} {'max':>10} {'steps/wall-s':>13} {'target':>10}")
    for name in TARGETS:
        values = cpu_rates[name]
        median = statistics.median(values)
        mark = "met" if median >= TARGETS[name] else "MISSED"
        print(f"{name:<18} {median:>12,.0f} {min(values):>10,.0f} {max(values):>10,.0f} "
              f"{statistics.median(wall_rates[name]):>13,.0f} {TARGETS[name]:>10,} {mark}")


if __name__ == "__main__":
    main()
