"""How the rope length and the load-aware IK decide whether the lifts are solvable with both booms checked.

For each case and rope length, draws candidate scenarios (the site's rules, ``sample_scenarios``) and
runs the scripted planner through the real batched step; prints the share of valid candidates it
solves, with the load-aware IK (the default) and with the crane's "nearest" IK alone. The figures are
quoted in docs/env.md ("The load").

    python tools/rope_study.py                       # 1500 draws per case, ropes 3 4 5 6 m
    python tools/rope_study.py --draws 4000 --ropes 5
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

import robocrane
from robocrane.env.planner import solve_variant
from robocrane.env.scenarios import sample_scenarios
from robocrane.env.sites import builtin_site
from robocrane.env.step import LiftDynamics
from robocrane.env.world import LiftWorld


def solved_share(case: int, rope: float, clear_booms: bool, draws: int, seed: int) -> tuple[int, float]:
    """(valid candidates, share of them the planner solves) for one configuration."""
    world = LiftWorld(builtin_site(case), robocrane.copma510(), rope_length=rope, booms="all",
                      clear_booms=clear_booms)
    candidates = sample_scenarios(world, np.random.default_rng(seed), draws)
    found = solve_variant(world, LiftDynamics(), candidates)
    return len(candidates), float(np.mean(found >= 0)) if len(found) else 0.0


def main(argv: Sequence[str] | None = None) -> None:
    """Print one row per rope length and IK: the solved share per case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--ropes", type=float, nargs="+", default=[3.0, 4.0, 5.0, 6.0])
    parser.add_argument("--draws", type=int, default=1500)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args(argv)
    print(f"scripted planner, both booms checked, {args.draws} draws per case (seed {args.seed}): "
          "solved share of the valid candidates")
    print("| rope [m] | IK | " + " | ".join(f"case {c}" for c in args.cases) + " |")
    print("|---|---|" + "---|" * len(args.cases))
    for rope in args.ropes:
        for clear in (True, False):
            cells = []
            for case in args.cases:
                valid, share = solved_share(case, rope, clear, args.draws, args.seed)
                cells.append(f"{100 * share:.1f} % of {valid}")
            label = "load-aware" if clear else "nearest only"
            print(f"| {rope:g} | {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
