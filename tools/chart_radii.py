"""The radii the cases' lifts use against the load chart's reach for the container's mass.

For each case: the radius (slew axis to boom tip) of every pool scenario's start (pool seeds 0 and 1), the
largest radius along the scripted planner's episodes (``--episodes`` seeds), and the chart's largest radius for
the site's container mass with the largest utilization at a start. docs/paper-notes.md (entry 21) quotes it.

    python tools/chart_radii.py
    python tools/chart_radii.py --episodes 20
"""

from __future__ import annotations

import argparse

import numpy as np

import robocrane
from robocrane.env import CraneLiftEnv, ScriptedPlanner
from robocrane.motion import radius


def scripted_radius(env: CraneLiftEnv, seeds: int) -> float:
    """The largest radius [m] along the scripted planner's episodes of seeds 0..seeds-1."""
    planner, largest = ScriptedPlanner(env), 0.0
    for seed in range(seeds):
        obs, info = env.reset(seed=seed)
        path = [info["q"]]
        while True:
            obs, _, terminated, truncated, info = env.step(planner(obs))
            path.append(info["q"])
            if terminated or truncated:
                break
        largest = max(largest, float(radius(env.world.crane, np.array(path)).max()))
    return largest


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200, help="scripted episodes per case")
    args = parser.parse_args()
    crane = robocrane.copma510()
    print("| case | container [kg] | chart's radius for it [m] | pool starts (seeds 0, 1) [m] | largest start "
          "utilization | scripted paths' largest radius [m] |")
    print("|---|---|---|---|---|---|")
    for case in (1, 2, 3, 4):
        starts = []
        for pool_seed in (0, 1):
            env = CraneLiftEnv(case=case, pool_seed=pool_seed)
            starts.append(radius(crane, env.pool.q_start))
        start = np.concatenate(starts)
        mass = env.world.site.container_mass
        print(f"| {case} | {mass:g} | {crane.load_chart.max_radius(mass):.2f} | {start.min():.2f}-{start.max():.2f} | "
              f"{float(np.max(crane.load_chart.utilization(mass, start))):.3f} | "
              f"{scripted_radius(CraneLiftEnv(case=case), args.episodes):.2f} |")


if __name__ == "__main__":
    main()
