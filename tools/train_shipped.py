"""Regenerate the shipped policies ``robocrane/rl/policies/case{1..4}.pt``.

    python tools/train_shipped.py                      # all four cases, 2 at a time
    python tools/train_shipped.py --cases 2 --steps 600000

Each case is trained from scratch with :meth:`PPOConfig.default` (``SHIPPED_SEEDS`` and ``SHIPPED_STEPS``
below, one torch thread per run, ``nice``-d), in a normal run folder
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

#: What the shipped policies are trained with: steps and seed per case. On CraneLift-v2 (each step a motion
#: within the joint speeds, checked all along) the shipped files are: case 1 the 501,760-step checkpoint of a
#: 2,000,000-step run stopped for time (its learning rate decays over 2M steps), cases 2-4 the final policies of
#: runs of 500,000 / 400,000 / 400,000 steps (`--steps`); held-out success 0.72 / 0.83 / 0.75 / 0.69, below the
#: 0.99 rule (docs/rl.md). A 2M-step run of case 4 (seed 1) stood at 0.65-0.68 from 400k to 500k steps.
SHIPPED_STEPS = {1: 2_000_000, 2: 500_000, 3: 400_000, 4: 400_000}
SHIPPED_SEEDS = {1: 0, 2: 0, 3: 0, 4: 1}
SHIPPED_PRESET = "default"


def _train_case(job: tuple[int, int, int, str, float]) -> dict[str, Any]:
    case, steps, seed, work, min_success = job
    os.nice(10)
    from robocrane.rl.checkpoint import load_checkpoint, save_checkpoint
    from robocrane.rl.config import PPOConfig
    from robocrane.rl.evaluation import HELDOUT_SEED, evaluate
    from robocrane.rl.runs import RunSettings, env_identity, run_training

    settings = RunSettings(case=case, steps=steps, seed=seed, preset=SHIPPED_PRESET, eval_every=50_000)
    summary = run_training(settings, PPOConfig.preset(SHIPPED_PRESET), Path(work) / f"case{case}", force=True)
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
    """Command-line entry point (``python tools/train_shipped.py --help``)."""
    parser = argparse.ArgumentParser(description="Regenerate the shipped lifting policies.")
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--steps", type=int, default=None, help="steps for every case (default: SHIPPED_STEPS)")
    parser.add_argument("--seed", type=int, default=None, help="seed for every case (default: SHIPPED_SEEDS)")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--min-success", type=float, default=0.99)
    parser.add_argument("--work", type=Path, default=Path("runs/shipped"))
    args = parser.parse_args(argv)
    jobs = [(c, args.steps or SHIPPED_STEPS[c], SHIPPED_SEEDS[c] if args.seed is None else args.seed, str(args.work),
             args.min_success) for c in args.cases]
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
