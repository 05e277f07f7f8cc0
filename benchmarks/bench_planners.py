"""The lift-planning benchmark's full table: PPO-I, the scripted planner and OMPL's planners on the published lifts.

Runs :func:`robocrane.planning.benchmark` (every path replayed by the env's rules), prints a Markdown table for
docs/benchmarks.md with the machine's load, and writes every episode and row as JSON (``--out``) and the figure
(success against planning time per case, ``--figure``). One process, single-threaded planners (the machine is
shared):

    python benchmarks/bench_planners.py --episodes 25 --time-limit 5 --out runs/planners.json \\
        --figure docs/img/planning.png
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import time
from dataclasses import asdict

import robocrane
from robocrane.planning import PLANNERS, benchmark
from robocrane.planning.plot import plot_benchmark


def _cell(value: float, digits: int) -> str:
    return "-" if value is None or math.isnan(value) else f"{value:.{digits}f}"


def main() -> None:
    """Run, print, write."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--episodes", type=int, default=100, help="Published lifts per case (at most 100).")
    parser.add_argument("--planners", default=",".join(PLANNERS), help="Comma-separated planner names.")
    parser.add_argument("--time-limit", type=float, default=5.0, help="Budget per lift [s].")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default=None, help="JSON file for the rows and every episode.")
    parser.add_argument("--figure", default=None, help="Image file for the figure.")
    args = parser.parse_args()
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    t0 = time.perf_counter()
    rows, episodes = benchmark(args.cases, args.episodes, planners, args.time_limit, args.seed)
    wall = time.perf_counter() - t0
    print(f"robocrane {robocrane.__version__}, Python {platform.python_version()}, {platform.machine()}, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} at the end; {wall:.0f} s in all")
    print(f"{args.episodes} lifts per case, time limit {args.time_limit:g} s, seed {args.seed}\n")
    print("| planner | case | success | time median [s] | time p95 [s] | CPU median [s] | hook path [m] | "
          "joint travel [rad] | telescopes [m] | clearance median / least [m] | duration [s] | invalid | touching |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r.planner} | {r.case} | {r.success:.2f} | {r.planning_time_median_s:.3f} | "
              f"{r.planning_time_p95_s:.3f} | {r.planning_cpu_median_s:.3f} | {_cell(r.path_length_median_m, 1)} | "
              f"{_cell(r.joint_travel_median_rad, 2)} | {_cell(r.extension_travel_median_m, 1)} | "
              f"{_cell(r.min_clearance_m, 2)} / {_cell(r.min_clearance_least_m, 3)} | "
              f"{_cell(r.duration_median_s, 1)} | {r.invalid} | {r.touching} |")
    for e in episodes:
        if e.timing_error:
            print(f"\n{e.planner} case {e.case} lift {e.scenario}: the timing refused the path ({e.timing_error})")
    if args.out:
        with open(args.out, "w") as f:
            json.dump({"settings": vars(args), "rows": [r.to_dict() for r in rows],
                       "episodes": [asdict(e) for e in episodes]}, f, indent=1, default=str)
    if args.figure:
        print(f"\nfigure: {plot_benchmark(rows, args.figure)}")


if __name__ == "__main__":
    main()
