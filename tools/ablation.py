"""The ablation of docs/benchmarks.md: PPO vs PPO-I vs default vs each improvement removed.

A measurement script, not part of the package (training runs go through
:func:`robocrane.rl.runs.run_training`, two at a time, each on one torch thread and ``nice``-d, so the
machine stays usable)::

    python tools/ablation.py --cases 1 2 --seeds 0 1 2 --steps 1000000 -o runs/ablation
    python tools/ablation.py --summary-only -o runs/ablation     # the tables again

Every run lands in ``OUT/case{c}/{variant}/seed{s}`` (a normal run folder, so ``robocrane
plot-training`` draws Figure 8 from any of them). The summary is a Markdown table: steps to 97 %
held-out success per seed and their median, the training time to get there, and the final success.
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

from robocrane.rl.config import PPOConfig
from robocrane.rl.history import format_steps, median_steps, read_run, steps_to_success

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


def variants(base: str = "default") -> dict[str, PPOConfig]:
    """The compared configurations: the presets, ``base`` minus each improvement it uses, and, where
    ``base`` departs from PPO-I (activation, initial log-std), ``base`` with PPO-I's value instead."""
    out = {"ppo": PPOConfig.ppo(), "ppo-i": PPOConfig.ppo_i(), "default": PPOConfig.default()}
    base_cfg = PPOConfig.preset(base)
    for name, off in IMPROVEMENTS.items():
        changed = {k: v for k, v in off.items() if getattr(base_cfg, k) != v}
        if changed:  # skip an improvement the base does not use (e.g. tanh when the default is ReLU)
            out[f"{base}-no-{name}"] = base_cfg.replace(**changed)
    paper = PPOConfig.ppo_i()
    for key, label in (("activation", "tanh"), ("init_log_std", "logstd0")):
        variant = base_cfg.replace(**{key: getattr(paper, key)})
        if getattr(base_cfg, key) != getattr(paper, key) and variant not in out.values():
            out[f"{base}-{label}"] = variant
    # Does the initial std alone rescue plain PPO?
    out["ppo-logstd-1"] = PPOConfig.ppo().replace(init_log_std=-1.0)
    return out


def _one(job: tuple[int, str, dict[str, Any], int, int, int, str]) -> str:
    case, name, config, seed, steps, eval_every, out = job
    os.nice(10)
    from robocrane.rl.runs import RunSettings, run_training

    folder = Path(out) / f"case{case}" / name / f"seed{seed}"
    if (folder / "policy.pt").is_file():
        return f"{folder} (kept)"
    settings = RunSettings(case=case, steps=steps, seed=seed, preset=name, eval_every=eval_every)
    summary = run_training(settings, PPOConfig.from_dict(config), folder, force=True)  # restart an unfinished run
    return f"{folder}: {summary.global_step} steps, {summary.train_time_s:.0f} s"


def run(cases: Sequence[int], seeds: Sequence[int], steps: int, out: Path, jobs: int, eval_every: int,
        only: Sequence[str] | None = None, base: str = "default") -> None:
    """Train every (case, variant, seed) not yet in ``out``, ``jobs`` at a time."""
    configs = variants(base)
    names = [n for n in configs if only is None or n in only]
    work = [(c, n, configs[n].to_dict(), s, steps, eval_every, str(out)) for c in cases for n in names for s in seeds]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        for line in pool.map(_one, work):
            print(line, flush=True)


def summary(out: Path, threshold: float = 0.97) -> str:
    """The Markdown table of every finished run under ``out``."""
    lines = [
        f"| case | variant | steps to {threshold:.0%} per seed | median | wall / CPU time to {threshold:.0%} [s] "
        "(median) | final success per seed | best success per seed |",
        "|---|---|---|---|---|---|---|",
    ]
    for case_dir in sorted(out.glob("case*")):
        for variant_dir in sorted(case_dir.iterdir(), key=lambda p: _order(p.name)):
            runs = [read_run(p) for p in sorted(variant_dir.glob("seed*")) if (p / "history.json").is_file()]
            if not runs:
                continue
            reached = [steps_to_success(r["evals"], threshold) for r in runs]
            times = [_time_at(r["evals"], s, "train_time_s") for r, s in zip(runs, reached, strict=True)]
            cpu = [_time_at(r["evals"], s, "train_cpu_s") for r, s in zip(runs, reached, strict=True)]
            final = [r["evals"][-1]["success"] for r in runs]
            best = [max(e["success"] for e in r["evals"]) for r in runs]
            timing = f"{_fmt_time(median_steps(times))} / {_fmt_time(median_steps(cpu))}"
            lines.append(
                f"| {case_dir.name[4:]} | {variant_dir.name} | {', '.join(format_steps(s) for s in reached)} | "
                f"{format_steps(median_steps(reached))} | {timing} | {', '.join(f'{v:.2f}' for v in final)} | "
                f"{', '.join(f'{v:.2f}' for v in best)} |"
            )
    return "\n".join(lines)


def _order(name: str) -> tuple[int, str]:
    return ({"ppo": 0, "ppo-i": 1, "default": 2}.get(name, 4 if name.startswith("ppo") else 3), name)


def _time_at(evals: list[dict[str, Any]], step: int | None, key: str) -> float | None:
    if step is None:
        return None
    return next(float(e.get(key, float("nan"))) for e in evals if e["global_step"] == step)


def _fmt_time(seconds: float | None) -> str:
    return "-" if seconds is None else f"{seconds:.0f}"


def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point (``python tools/ablation.py --help``)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--eval-every", type=int, default=10_000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--only", nargs="+", default=None, help="variant names to run (default: all)")
    parser.add_argument("--base", default="default", help="preset the improvements are removed from")
    parser.add_argument("-o", "--out", type=Path, default=Path("runs/ablation"))
    parser.add_argument("--summary-only", action="store_true")
    args = parser.parse_args(argv)
    if not args.summary_only:
        run(args.cases, args.seeds, args.steps, args.out, args.jobs, args.eval_every, args.only, args.base)
    print(summary(args.out))


if __name__ == "__main__":
    main()
