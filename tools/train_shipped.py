"""Regenerate the shipped policies ``robocrane/rl/policies/case{1..4}.pt``.

    python tools/train_shipped.py                      # all four cases (the sweep on a local Ray instance)
    python tools/train_shipped.py --cases 2            # ship case 2 only (the sweep still runs what is left)
    python tools/train_shipped.py --summary-only       # the table of the finished runs, nothing shipped

The runs are the sweep ``tools/sweeps/shipped.toml`` (the default preset; the steps and seed of each case are
written there, with why), run on Ray by :func:`robocrane.rl.sweep.run_sweep` into ``--work`` (one CPU and one
torch thread per run; a rerun skips the finished runs; ``robocrane sweep tools/sweeps/shipped.toml -o
runs/shipped`` runs the same). The *final* policy of each run is shipped (no pick of the best checkpoint, so
the held-out figures below are not selected on), stripped of the trainer state (a few tens of kB), with the
held-out evaluation it reached stored in its metadata. A case that ends below ``--min-success`` is reported
and not shipped.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Any

from robocrane.rl.sweep import progress_printer, read_summary, run_sweep
from robocrane.rl.sweep_file import load_sweep

ROOT = Path(__file__).resolve().parents[1]
SWEEP = ROOT / "tools" / "sweeps" / "shipped.toml"
HEADER = ("| case | steps | train time [s] | held-out success | xi_ac [m] | collision | working space | timeout "
          "| shipped |\n|---|---|---|---|---|---|---|---|---|")


def ship(entry: dict[str, Any], work: Path, min_success: float, write: bool) -> dict[str, Any]:
    """Evaluate a finished run's final policy on the 100 held-out scenarios; ship it if it reaches ``min_success``."""
    from robocrane.rl.checkpoint import load_checkpoint, save_checkpoint
    from robocrane.rl.evaluation import HELDOUT_SEED, evaluate
    from robocrane.rl.runs import env_identity

    settings = entry["settings"]
    case = settings["case"]
    policy = load_checkpoint(work / entry["run_dir"] / "policy.pt").policy
    result = evaluate(policy, case, episodes=100, seed=HELDOUT_SEED)
    row = {"case": case, "steps": entry["global_step"], "train_time_s": round(entry["train_time_s"], 1),
           **result.to_dict()}
    if write and result.success >= min_success:
        target = Path(str(resources.files("robocrane.rl"))) / "policies" / f"case{case}.pt"
        meta = {"case": case, "seed": settings["seed"], "preset": settings["preset"],
                "global_step": entry["global_step"],
                "heldout": {k: row[k] for k in ("episodes", "success", "xi_ac", "collision", "working_space",
                                                "timeout")}}
        save_checkpoint(target, policy, env_identity(), meta)
        row["shipped"] = str(target)
    return row



def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point (``python tools/train_shipped.py --help``)."""
    parser = argparse.ArgumentParser(description="Regenerate the shipped lifting policies.")
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2, 3, 4], help="cases to ship")
    parser.add_argument("--sweep", type=Path, default=SWEEP, help="sweep file (default: tools/sweeps/shipped.toml)")
    parser.add_argument("--min-success", type=float, default=0.99)
    parser.add_argument("--work", type=Path, default=Path("runs/shipped"))
    parser.add_argument("--address", default=None, help="Ray cluster address (default: a local Ray instance)")
    parser.add_argument("--cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    parser.add_argument("--summary-only", action="store_true", help="the table of the finished runs; ship nothing")
    args = parser.parse_args(argv)
    if not args.summary_only:
        run_sweep(load_sweep(args.sweep), args.work, address=args.address, num_cpus=args.cpus,
                  progress=progress_printer())
    print(HEADER)
    for entry in (read_summary(args.work) or {"tasks": []})["tasks"]:
        if entry["status"] != "finished" or entry["settings"]["case"] not in args.cases:
            continue
        row = ship(entry, args.work, args.min_success, write=not args.summary_only)
        shipped = "yes" if "shipped" in row else ("-" if args.summary_only else "NO (below --min-success)")
        print(f"| {row['case']} | {row['steps']} | {row['train_time_s']} | {row['success']:.2f} | "
              f"{row['xi_ac']:.2f} | {row['collision']:.2f} | {row['working_space']:.2f} | {row['timeout']:.2f} | "
              f"{shipped} |", flush=True)


if __name__ == "__main__":
    main()
