"""How far the crane's joints move per environment step, along the scripted planner's lifts.

Each step is a motion of ``step_time`` (docs/env.md, "One step"): no joint may move more than its velocity
limit times ``step_time``. This prints, per case, the median and the largest slew/luff/fold change per step
[deg], and the median and the largest share of its one-step reach that the busiest joint of a step uses
(1.0: a joint at its velocity limit for the whole step), over seeded scripted-planner episodes.

    python tools/joint_steps.py                 # 100 episodes per case
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from robocrane.env import CraneLiftEnv, ScriptedPlanner


def joint_steps(case: int, episodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Per step of ``episodes`` scripted episodes: the largest |change| of slew, luff and fold [deg], and the
    largest share of its one-step reach any joint uses."""
    env = CraneLiftEnv(case=case)
    reach = env.world.velocity_limits * env.step_time
    planner = ScriptedPlanner(env)
    angles, shares = [], []
    for seed in range(episodes):
        obs, info = env.reset(seed=seed)
        q = info["q"]
        while True:
            obs, _, terminated, truncated, info = env.step(planner(obs))
            change = np.abs(info["q"] - q)
            angles.append(float(np.degrees(change[:3].max())))
            shares.append(float((change / reach).max()))
            q = info["q"]
            if terminated or truncated:
                break
    return np.array(angles), np.array(shares)


def main(argv: Sequence[str] | None = None) -> None:
    """Print one row per case."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--episodes", type=int, default=100)
    args = parser.parse_args(argv)
    print("| case | steps | median [deg] | largest [deg] | median share of reach | largest share of reach |")
    print("|---|---:|---:|---:|---:|---:|")
    for case in args.cases:
        angles, shares = joint_steps(case, args.episodes)
        print(f"| {case} | {len(angles)} | {np.median(angles):.1f} | {angles.max():.1f} | {np.median(shares):.2f} | "
              f"{shares.max():.2f} |")


if __name__ == "__main__":
    main()
