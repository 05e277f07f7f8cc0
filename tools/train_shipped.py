"""Regenerate the shipped policies ``robocrane/rl/policies/case{1..4}.pt`` and check the 0.99 rule over seeds.

    python tools/train_shipped.py                      # all four cases (the sweep on a local Ray instance)
    python tools/train_shipped.py --cases 2            # ship case 2 only (the sweep still runs what is left)
    python tools/train_shipped.py --summary-only       # the table of the finished runs, nothing shipped

The runs are the sweep ``tools/sweeps/shipped.toml`` (the default preset as it is and with CR2 read around the
slew axis, ``cr2=around``; one budget per case; three training seeds each), run on Ray by
:func:`robocrane.rl.sweep.run_sweep` into ``--work`` (one CPU and one torch thread per run; a rerun skips the
finished runs; ``robocrane sweep tools/sweeps/shipped.toml -o runs/shipped`` runs the same). Each run's *final* policy
is evaluated on the 1,000 scenarios of the validation pool and of the test pool (docs/rl.md, "Three pools"). Per
case the run with the best validation success is shipped (a choice made on the validation pool only), stripped
of the trainer state (a few tens of kB), with both evaluations in its metadata; the table prints every run's
test figures, which decide the 0.99 rule (every seed at least ``--min-success``). A case whose chosen run ends
below ``--min-success`` on validation is not shipped.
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
HEADER = ("| case | overrides | seed | steps | train CPU [s] | validation | test success | xi_ac [m] | collision "
          "| working space | timeout | shipped |\n|---|---|---|---|---|---|---|---|---|---|---|---|")
#: Scenarios of each evaluation (the whole validation and test pool).
EPISODES = 1000


def evaluate_run(entry: dict[str, Any], work: Path, pools: dict[tuple[int, str, str], Any]) -> dict[str, Any]:
    """A finished run's final policy on the validation and the test pool: the table row.

    ``pools`` keeps each (case, pool, observation)'s evaluation envs (built once: a pool's scenarios are checked
    by the scripted planner when it is built, the longest part of an evaluation).
    """
    from robocrane.rl.checkpoint import load_checkpoint
    from robocrane.rl.config import observation_of
    from robocrane.rl.evaluation import evaluate_vector, pool_vec

    settings = entry["settings"]
    case = settings["case"]
    policy = load_checkpoint(work / entry["run_dir"] / "policy.pt").policy
    results = []
    for pool in ("validation", "test"):
        key = (case, pool, observation_of(policy))
        if key not in pools:
            pools[key] = pool_vec(case, EPISODES, pool, key[2])
        results.append(evaluate_vector(policy, pools[key], None, case=case))
    validation, test = results
    return {"case": case, "seed": settings["seed"], "preset": settings["preset"], "steps": entry["global_step"],
            "overrides": " ".join(settings.get("set") or []) or "-",
            "train_cpu_s": round(entry["train_cpu_s"], 1), "policy": policy, "validation": validation.to_dict(),
            "test": test.to_dict()}


def ship(row: dict[str, Any]) -> str:
    """Write ``row``'s policy as the shipped policy of its case, with its evaluations in the metadata."""
    from robocrane.rl.checkpoint import save_checkpoint
    from robocrane.rl.runs import env_identity

    keys = ("episodes", "success", "xi_ac", "collision", "working_space", "timeout")
    target = Path(str(resources.files("robocrane.rl"))) / "policies" / f"case{row['case']}.pt"
    meta = {"case": row["case"], "seed": row["seed"], "preset": row["preset"], "overrides": row["overrides"],
            "global_step": row["steps"],
            "validation": {k: row["validation"][k] for k in keys}, "test": {k: row["test"][k] for k in keys}}
    save_checkpoint(target, row["policy"], env_identity(), meta)
    return str(target)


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
    pools: dict[tuple[int, str, str], Any] = {}
    rows = [evaluate_run(entry, args.work, pools) for entry in (read_summary(args.work) or {"tasks": []})["tasks"]
            if entry["status"] == "finished" and entry["settings"]["case"] in args.cases]
    print(HEADER)
    for case in sorted({row["case"] for row in rows}):
        mine = [row for row in rows if row["case"] == case]
        best = max(mine, key=lambda row: row["validation"]["success"])
        ok = best["validation"]["success"] >= args.min_success
        for row in mine:
            shipped = "-"
            if row is best:
                shipped = "NO (below --min-success)" if not ok else ("chosen" if args.summary_only else "yes")
                if ok and not args.summary_only:
                    ship(row)
            t = row["test"]
            print(f"| {case} | {row['overrides']} | {row['seed']} | {row['steps']} | {row['train_cpu_s']} | "
                  f"{row['validation']['success']:.3f} | {t['success']:.3f} | {t['xi_ac']:.2f} | "
                  f"{t['collision']:.3f} | {t['working_space']:.3f} | {t['timeout']:.3f} | {shipped} |", flush=True)
        worst = min(row["test"]["success"] for row in mine)
        print(f"case {case}: lowest test success over {len(mine)} seeds {worst:.3f} "
              f"({'meets' if worst >= args.min_success else 'misses'} the {args.min_success} rule)", flush=True)


if __name__ == "__main__":
    main()
