"""Regenerate the shipped policies ``robocrane/rl/policies/case{1..4}.pt``.

    python -m robocrane.rl.train_shipped                      # all four cases, 2 at a time
    python -m robocrane.rl.train_shipped --cases 2 --steps 600000

Each case is trained from scratch with :meth:`PPOConfig.default` (seed 0, one torch thread per run,
``nice``-d; 2,000,000 steps: on CraneLift-v1, where both booms count, held-out success climbs to 0.97-1.00
between 0.6M and 1.5M steps and still oscillates there), in a normal run folder
under ``--work``. The *final* policy is shipped (no pick of the
best checkpoint, so the held-out figures below are not selected on), stripped of the trainer state
(a few tens of kB), with the held-out evaluation it reached stored in its metadata. A case that
ends below ``--min-success`` is reported and not shipped.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from importlib import resources
from pathlib import Path
from typing import Any

#: What the shipped policies are trained with: steps per case. On CraneLift-v0 (inner boom only) 500k
#: sufficed (1M for case 4); on v1 (both booms, load-aware IK) the held-out success of one seed reached
#: 0.98 at 1.5M (case 1), 1.00 at 1M (case 2) and 0.97 at 0.6M (case 4), oscillating by a few points on
#: the way: 2M for every case, so that the learning-rate decay ends well after that.
SHIPPED_STEPS = {1: 2_000_000, 2: 2_000_000, 3: 2_000_000, 4: 2_000_000}
SHIPPED_SEED = 0
SHIPPED_PRESET = "default"


def _train_case(job: tuple[int, int, int, str, float]) -> dict[str, Any]:
    case, steps, seed, work, min_success = job
    os.nice(10)
    from robocrane.rl.checkpoint import load_checkpoint, save_checkpoint
    from robocrane.rl.config import PPOConfig
    from robocrane.rl.evaluation import HELDOUT_SEED, evaluate
    from robocrane.rl.runs import RunSettings, env_identity, run_training

    settings = RunSettings(case=case, steps=steps, seed=seed, preset=SHIPPED_PRESET, eval_every=50_000)
    summary = run_training(settings, PPOConfig.preset(SHIPPED_PRESET), Path(work) / f"case{case}")
    policy = load_checkpoint(Path(work) / f"case{case}" / "policy.pt").policy
    result = evaluate(policy, case, episodes=100, seed=HELDOUT_SEED)
    row = {"case": case, "steps": summary.global_step, "train_time_s": round(summary.train_time_s, 1),
           **result.to_dict()}
    if result.success >= min_success:
        target = Path(str(resources.files("robocrane.rl"))) / "policies" / f"case{case}.pt"
        meta = {"case": case, "seed": seed, "preset": SHIPPED_PRESET, "global_step": summary.global_step,
                "heldout": {k: row[k] for k in ("episodes", "success", "xi_ac", "collision", "working_space",
                                                "timeout")}}
        save_checkpoint(target, policy, env_identity(), meta)
        row["shipped"] = str(target)
    return row


def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point (``python -m robocrane.rl.train_shipped --help``)."""
    parser = argparse.ArgumentParser(description="Regenerate the shipped lifting policies.")
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=None, help="steps for every case (default: SHIPPED_STEPS)")
    parser.add_argument("--seed", type=int, default=SHIPPED_SEED)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--min-success", type=float, default=0.99)
    parser.add_argument("--work", type=Path, default=Path("runs/shipped"))
    args = parser.parse_args(argv)
    jobs = [(c, args.steps or SHIPPED_STEPS[c], args.seed, str(args.work), args.min_success) for c in args.cases]
    print("| case | steps | train time [s] | held-out success | xi_ac [m] | collision | working space | timeout "
          "| shipped |")
    print("|---|---|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(max_workers=args.jobs) as pool:
        for row in pool.map(_train_case, jobs):
            print(f"| {row['case']} | {row['steps']} | {row['train_time_s']} | {row['success']:.2f} | "
                  f"{row['xi_ac']:.2f} | {row['collision']:.2f} | {row['working_space']:.2f} | {row['timeout']:.2f} | "
                  f"{'yes' if 'shipped' in row else 'NO (below --min-success)'} |", flush=True)


if __name__ == "__main__":
    main()
