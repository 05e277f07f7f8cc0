"""Write the planning benchmark's scenario files, robocrane/planning/data/case{1..4}.json (docs/planning.md).

The first --count rows of each case's benchmark pool (CraneLiftEnv(case=c, pool_seed=1), 2,048 scenarios; it
shares no scenario with the training, validation and test pools of robocrane.rl.pools, tests/planning checks):

    python tools/benchmark_scenarios.py --count 100
"""

from __future__ import annotations

import argparse

import numpy as np

from robocrane.env import CraneLiftEnv
from robocrane.planning.scenarios import BENCHMARK_POOL_SEED, scenario_file, write_scenarios


def main() -> None:
    """Write the four files."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=100, help="Scenarios per case.")
    args = parser.parse_args()
    for case in (1, 2, 3, 4):
        env = CraneLiftEnv(case=case, pool_seed=BENCHMARK_POOL_SEED)
        source = (f"CraneLiftEnv(case={case}, pool_seed={BENCHMARK_POOL_SEED}).pool rows 0..{args.count - 1} "
                  f"(the benchmark pool), by tools/benchmark_scenarios.py")
        write_scenarios(scenario_file(case), case, env, np.arange(args.count), source)
        print(f"case {case}: {args.count} scenarios -> {scenario_file(case)}")


if __name__ == "__main__":
    main()
