"""How far the crane's joints move per environment step, along the scripted planner's lifts.

The environment checks the crane's pose at every step, not the motion between two poses, and its IK
(docs/env.md, "The load") may change branch between steps: the slew flips by about 180 deg when the
hook passes the slew axis or the boom goes over the top, and the load-aware stage may pick another luff.
This prints, per case, the median and the 99th percentile of the largest slew/luff/fold change per step
[deg] and the share of steps above 20 deg, over seeded scripted-planner episodes.

    python tools/joint_steps.py                 # 100 episodes per case
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from robocrane.env import CraneLiftEnv, ScriptedPlanner


def joint_steps(case: int, episodes: int) -> np.ndarray:
    """Largest |change| of slew, luff and fold per step [deg] over ``episodes`` scripted episodes."""
    env = CraneLiftEnv(case=case)
    planner = ScriptedPlanner(env)
    out = []
    for seed in range(episodes):
        obs, info = env.reset(seed=seed)
        q = info["q"]
        while True:
            obs, _, terminated, truncated, info = env.step(planner(obs))
            out.append(float(np.degrees(np.abs(info["q"][:3] - q[:3]).max())))
            q = info["q"]
            if terminated or truncated:
                break
    return np.array(out)


def main(argv: Sequence[str] | None = None) -> None:
    """Print one row per case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--episodes", type=int, default=100)
    args = parser.parse_args(argv)
    print("| case | steps | median [deg] | p99 [deg] | steps above 20 deg |")
    print("|---|---:|---:|---:|---:|")
    for case in args.cases:
        steps = joint_steps(case, args.episodes)
        print(f"| {case} | {len(steps)} | {np.median(steps):.1f} | {np.percentile(steps, 99):.1f} | "
              f"{100 * np.mean(steps > 20.0):.1f} % |")


if __name__ == "__main__":
    main()
