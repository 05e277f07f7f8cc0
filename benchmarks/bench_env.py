"""Steps per second of the lifting environment: one environment and the native vector env at 64 and 256.

Random actions (uniform in [-1, 1]^3, fixed seed) on the full site of case 3 (the building, the
guardrail and the timber stacks), autoreset included, one process (numpy runs single-threaded here).
Each configuration is timed in several rounds, round-robin with the others so that load from other
processes on the shared cores falls on all alike. Two clocks: the process's CPU time (steps per
CPU-second: the speed on one core of its own, what the targets mean on a shared machine) and wall time;
medians are printed with the load average. The targets of issue 5 are 30,000 steps/s for one
environment, 150,000 at 64 and 500,000 at 256 environments.

In the same rounds, an ablation of the vector env: the step with the throwaway prototype's workspace
test (a reachable (radius, height) grid) in place of the crane's exact IK and the boom check
(:class:`RegionBatch`). The prototype these targets come from did no IK; the ratio of the two rates
is what the exact crane costs, independent of the machine's phase.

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

from robocrane.env import CraneLiftEnv, make_vec
from robocrane.env.geometry import BoolArray, FloatArray
from robocrane.env.kernel import LiftBatch, LiftDynamics
from robocrane.env.world import LiftWorld
from robocrane.kinematics.workspace import reach_limits, reachable_rz

SEED = 20261213
ABLATION = ", region test"  # the prototype's workspace test in place of the crane's IK and boom check
TARGETS = {"single env": 30_000, "vector, 64 envs": 150_000, "vector, 256 envs": 500_000}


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


def vector_runner(case: int, num_envs: int, calls: int, ablation: bool = False) -> Callable[[], tuple[float, float]]:
    """A function running ``calls`` vector steps of ``num_envs`` envs, returning (CPU, wall) seconds.

    With ``ablation``, the vector env steps with :class:`RegionBatch`.
    """
    envs = make_vec(case, num_envs, seed=SEED)
    if ablation:
        envs.batch = RegionBatch(envs.world, envs.dynamics, num_envs)
    actions = np.random.default_rng(SEED).uniform(-1, 1, (calls, num_envs, 3)).astype(np.float32)
    envs.reset()

    def run() -> tuple[float, float]:
        cpu, wall = time.process_time(), time.perf_counter()
        for action in actions:
            envs.step(action)
        return time.process_time() - cpu, time.perf_counter() - wall

    return run


class RegionBatch(LiftBatch):
    """The ablation: robocrane's step with the prototype's workspace test instead of the crane's IK.

    The boom tip counts as reachable when its cell of a 5 cm grid over (radius, height) is reachable
    (``reachable_rz``, front side, no slew limit); the joints stay as they are and the booms are not
    checked. This is the workload of the throwaway prototype the issue's targets come from
    (../shared/notes/lifting-task-prototype.md: "the reachable (r, z) region" precomputed), on robocrane's
    site, containers, clearance, rewards and autoreset: their ratio is the cost of the exact IK and the
    boom check, measured in the same minutes.
    """

    CELL = 0.05

    def __init__(self, world: LiftWorld, dynamics: LiftDynamics, n: int) -> None:
        super().__init__(world, dynamics, n)
        reach = reach_limits(world.kin.crane)[1] + 1.0  # from the inner boom's pivot (0, 0, l1) [m]
        self._z0 = world.kin.l1 - reach
        radius = np.arange(0.0, reach, self.CELL) + 0.5 * self.CELL
        height = np.arange(self._z0, world.kin.l1 + reach, self.CELL) + 0.5 * self.CELL
        self._cells = (len(radius), len(height))
        self._table = reachable_rz(world.kin.crane, radius[:, None], height[None, :]).ravel()
        self._none = np.full(n, np.inf)

    def move(self, hook_t: FloatArray) -> tuple[FloatArray, BoolArray, FloatArray]:
        tips = self._tips(hook_t)
        i = np.hypot(tips[0], tips[1])
        i *= 1.0 / self.CELL
        j = tips[2] - self._z0
        j *= 1.0 / self.CELL
        cells = np.minimum(i.astype(np.intp), self._cells[0] - 1)
        cells *= self._cells[1]
        cells += np.clip(j.astype(np.intp), 0, self._cells[1] - 1)
        return self.q, self._table[cells], self._none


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
    ablations = {name: (vector_runner(args.case, n, args.steps // n, ablation=True), (args.steps // n) * n)
                 for name, n in (("vector, 64 envs", 64), ("vector, 256 envs", 256))}
    runners.update({f"{name}{ABLATION}": runner for name, runner in ablations.items()})
    cpu_rates: dict[str, list[float]] = {name: [] for name in runners}
    wall_rates: dict[str, list[float]] = {name: [] for name in runners}
    for fn, _ in runners.values():
        fn()  # warm-up (pools are built at construction)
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
    print(f"\nablation{ABLATION} (RegionBatch), same rounds; ratio = robocrane / ablation, median of the rounds:")
    for name in ablations:
        ours, theirs = cpu_rates[name], cpu_rates[f"{name}{ABLATION}"]
        ratio = statistics.median(a / b for a, b in zip(ours, theirs, strict=True))
        print(f"{name:<18} {statistics.median(theirs):>12,.0f} {min(theirs):>10,.0f} {max(theirs):>10,.0f} "
              f"{statistics.median(wall_rates[f'{name}{ABLATION}']):>13,.0f}   ratio {ratio:.2f}")


if __name__ == "__main__":
    main()
