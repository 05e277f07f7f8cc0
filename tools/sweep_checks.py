"""How many configurations the swept check visits per step: the vector env of case 3 under random actions.

    python tools/sweep_checks.py                   # 256 envs, 200 steps, case 3 (docs/env.md)
    python tools/sweep_checks.py --case 1 --envs 64 --steps 400

Each step of every environment that was not reset is replayed through the env's own kernels: the load-aware
IK of the moved hook (``load_ik.moves``) and, where it reaches the tip, the swept check of the motion
(``sweep.sweep``) from the state the step started from. Printed: the steps that reach the swept check, the
configurations checked per such step (mean), and the share of them checked once (the end pose alone).
"""

from __future__ import annotations

import argparse

import numpy as np

from robocrane.env import make_vec
from robocrane.env.load_ik import moves
from robocrane.env.sweep import sweep
from robocrane.env.world import boom_gaps
from robocrane.kinematics.closed_form import unpack

SEED = 20261213


def main() -> None:
    """Run the env, replay each step's swept check, print the counts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=int, default=3, choices=(1, 2, 3, 4))
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=200)
    args = parser.parse_args()
    envs = make_vec(args.case, args.envs, seed=SEED)
    envs.reset()
    world, dyn = envs.world, envs.dynamics
    k = unpack(world.geometry)
    reach = world.velocity_limits * dyn.step_time
    actions = np.random.default_rng(SEED).uniform(-1, 1, (args.steps, args.envs, 3))
    checks: list[int] = []
    q_at, q_new = np.empty(7), np.empty((args.envs, 7))
    ok, dist = np.empty(args.envs, dtype=bool), np.empty(args.envs)
    for action in actions:
        before = envs.state.copy()
        envs.step(action)
        hooks = before["hook"] + np.clip(action, -1.0, 1.0) * dyn.step_size
        rows = np.flatnonzero(~before["done"] & world.in_workspace(hooks))
        moves(world.geometry, world.params, world.setups, before["setup"][rows], hooks[rows],
              np.ascontiguousarray(before["q"][rows]), reach, q_new[:len(rows)], ok[:len(rows)], dist[:len(rows)])
        for j, i in enumerate(rows):
            if not ok[j]:
                continue
            s, setup, hook = before[i], world.setups[before["setup"][i]], hooks[i]
            end = (*hook, *boom_gaps(k, world.params, setup, q_new[j], *hook))
            _, count = sweep(k, world.params, setup, s["others_lo"], s["others_hi"], s["q"], q_new[j],
                             tuple(s["hook"]), end, s["gaps"].copy(), q_at)
            checks.append(count)
    counts = np.array(checks)
    total = args.steps * args.envs
    print(f"case {args.case}, {args.envs} envs, {args.steps} steps, random actions: {len(counts):,} of {total:,} "
          f"environment-steps reach the swept check ({len(counts) / total:.0%})")
    print(f"configurations checked per swept step: {counts.mean():.2f} (mean); checked once (the end pose alone): "
          f"{np.mean(counts == 1):.0%}")


if __name__ == "__main__":
    main()
