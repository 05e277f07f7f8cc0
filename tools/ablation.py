"""The ablation of docs/benchmarks.md: PPO vs PPO-I vs default vs each improvement removed.

A measurement script, not part of the package. The runs are the sweep ``tools/sweeps/ablation.toml``, run on
Ray (:func:`robocrane.rl.sweep.run_sweep`: a local instance by default, ``--address`` for a cluster, one CPU
and one torch thread per run); a rerun skips the finished runs::

    python tools/ablation.py -o runs/ablation                                   # run the sweep, print the table
    python tools/ablation.py --sweep tools/sweeps/ppo-long.toml -o runs/long    # PPO against PPO-I, 2M steps
    python tools/ablation.py --summary-only -o runs/ablation                    # the table again

The same runs come from ``robocrane sweep tools/sweeps/ablation.toml -o runs/ablation``. Every run lands in
``OUT/<task id>`` (``case1/default+norm_adv=false/steps500000/seed0``: a normal run folder, so ``robocrane
plot-training`` draws Figure 8 from any of them). The table is read from ``OUT/summary.json``: steps to 97 %
validation success per seed and their median, the training time to get there, the final and best validation
success, and the final policy's success on the test pool.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from robocrane.rl.history import format_steps, median_steps
from robocrane.rl.overrides import format_overrides
from robocrane.rl.sweep import progress_printer, read_summary, run_sweep
from robocrane.rl.sweep_file import load_sweep

ROOT = Path(__file__).resolve().parents[1]
#: The six improvements of section 3.4 as (name, the fields that turn it off relative to PPO-I).
IMPROVEMENTS: dict[str, dict[str, Any]] = {
    "adv-norm": {"norm_adv": False},
    "reward-scaling": {"reward_scaling": False},
    "entropy": {"entropy_bonus": False},
    "grad-clip": {"grad_clip": False},
    "lr-decay": {"anneal_lr": False},
    "eps-1e-5": {"adam_eps": 1e-8},
    "tanh": {"activation": "relu"},
}
_NAMES = {format_overrides(off): name for name, off in IMPROVEMENTS.items()}


def variant(settings: dict[str, Any]) -> str:
    """A task's row name: the preset, ``PRESET-no-X`` without improvement X, ``PRESET-logstd-1``, else the overrides."""
    preset, overrides = settings["preset"], tuple(settings["set"])
    if not overrides:
        return preset
    if overrides in _NAMES:
        return f"{preset}-no-{_NAMES[overrides]}"
    if len(overrides) == 1 and overrides[0].startswith("init_log_std="):
        return f"{preset}-logstd{float(overrides[0].partition('=')[2]):g}"
    return "+".join((preset, *overrides))


def summary(out: Path, threshold_label: str = "97%") -> str:
    """The Markdown table of every finished task in ``out/summary.json`` (the header alone when there is none)."""
    lines = [
        f"| case | variant | steps to {threshold_label} per seed | median | wall / CPU time to {threshold_label} [s] "
        "(median) | final success per seed | best success per seed | test success per seed |",
        "|---|---|---|---|---|---|---|---|",
    ]
    data = read_summary(out) or {"tasks": []}
    rows: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for entry in data["tasks"]:
        if entry["status"] == "finished":
            rows.setdefault((entry["settings"]["case"], variant(entry["settings"])), []).append(entry)
    for case, name in sorted(rows, key=lambda key: (key[0], _order(key[1]))):
        runs = sorted(rows[case, name], key=lambda e: e["settings"]["seed"])
        reached = [e["steps_to_97"] for e in runs]
        timing = (f"{_fmt_time(median_steps([e['train_time_to_97_s'] for e in runs]))} / "
                  f"{_fmt_time(median_steps([e['train_cpu_to_97_s'] for e in runs]))}")
        lines.append(
            f"| {case} | {name} | {', '.join(format_steps(s) for s in reached)} | "
            f"{format_steps(median_steps(reached))} | {timing} | "
            f"{_ratios(e['validation_success'] for e in runs)} | "
            f"{_ratios(e['best_validation_success'] for e in runs)} | "
            f"{_tests(e.get('test_success') for e in runs)} |"
        )
    return "\n".join(lines)


def _ratios(values: Iterable[float]) -> str:
    return ", ".join(f"{v:.2f}" for v in values)


def _tests(values: Iterable[float | None]) -> str:
    """Test-pool successes to three places (sweeps with ``[run] test_episodes = 0`` have none: "-")."""
    return ", ".join("-" if v is None else f"{v:.3f}" for v in values)


def _order(name: str) -> tuple[int, str]:
    return ({"ppo": 0, "ppo-i": 1, "default": 2}.get(name, 4 if name.startswith("ppo") else 3), name)


def _fmt_time(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds:.0f}"



def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point (``python tools/ablation.py --help``)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sweep", type=Path, default=ROOT / "tools" / "sweeps" / "ablation.toml",
                        help="sweep file (default: tools/sweeps/ablation.toml)")
    parser.add_argument("-o", "--out", type=Path, default=Path("runs/ablation"))
    parser.add_argument("--address", default=None, help="Ray cluster address (default: a local Ray instance)")
    parser.add_argument("--cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    parser.add_argument("--summary-only", action="store_true", help="print the table of the runs in --out")
    args = parser.parse_args(argv)
    if not args.summary_only:
        run_sweep(load_sweep(args.sweep), args.out, address=args.address, num_cpus=args.cpus,
                  progress=progress_printer())
    print(summary(args.out))


if __name__ == "__main__":
    main()
