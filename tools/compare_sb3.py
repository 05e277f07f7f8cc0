"""stable-baselines3's PPO on the same lifting environment and held-out evaluation (benchmark only).

Needs the ``bench`` extra (``pip install "robocrane[bench]"``: stable-baselines3)::

    python tools/compare_sb3.py --case 1 --seeds 0 1 2 --steps 500000 -o runs/sb3

Three SB3 settings: ``sb3-defaults`` (SB3's PPO defaults: one env, 2048-step rollouts, minibatches
of 64, tanh, log-std 0), ``sb3-matched`` (robocrane's default preset translated: 16 envs x 128 steps,
4 minibatches of 512, tanh, log-std -1, entropy 0.01, gradient clip 0.5, linear learning-rate decay)
and ``sb3-matched-relu`` (the same with ReLU). SB3 normalizes advantages per minibatch and has no
reward scaling. Every ``--eval-every`` steps the deterministic SB3 policy is evaluated
with :func:`robocrane.rl.evaluation.evaluate_vector` on the same held-out scenarios as robocrane's runs.
Each run writes ``OUT/case{c}/{setting}/seed{s}/evals.json``; the summary is a Markdown table.
SB3 counts steps without gymnasium's next-step autoreset transitions, robocrane counts them (about
one extra step per episode), so the step counts slightly favour SB3.
"""

from __future__ import annotations

import argparse
import json
import os
import time
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from robocrane.rl.history import format_steps, median_steps, steps_to_success, write_json


class SB3Policy:
    """Adapter: an SB3 model behind the ``act(obs, deterministic)`` of :class:`robocrane.rl.networks.Policy`."""

    def __init__(self, model: Any):
        self.model = model

    def act(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        action, _ = self.model.predict(np.asarray(obs, dtype=np.float32), deterministic=deterministic)
        return np.clip(action, -1.0, 1.0)


def _settings(name: str) -> tuple[int, dict[str, Any]]:
    """(number of envs, PPO keyword arguments) of an SB3 setting."""
    if name == "sb3-defaults":
        return 1, {}
    if name in ("sb3-matched", "sb3-matched-relu"):
        import torch

        def linear(progress_remaining: float) -> float:
            return 3e-4 * progress_remaining

        return 16, {
            "n_steps": 128, "batch_size": 512, "n_epochs": 10, "learning_rate": linear, "ent_coef": 0.01,
            "max_grad_norm": 0.5,
            "policy_kwargs": {"activation_fn": torch.nn.ReLU if name.endswith("relu") else torch.nn.Tanh,
                              "log_std_init": -1.0},
        }
    raise ValueError(f"unknown setting {name!r}")


def _run(job: tuple[int, str, int, int, int, str]) -> str:
    case, name, seed, steps, eval_every, out = job
    os.nice(10)
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    from robocrane.env import CraneLiftEnv
    from robocrane.rl.evaluation import HELDOUT_SEED, evaluate_vector, heldout_vec

    torch.set_num_threads(1)
    n_envs, kwargs = _settings(name)
    venv = make_vec_env(lambda: CraneLiftEnv(case=case), n_envs=n_envs, seed=seed)
    model = PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **kwargs)
    eval_envs = heldout_vec(case, 100, HELDOUT_SEED)
    evals: list[dict[str, Any]] = []
    clock = {"train": 0.0, "cpu": 0.0, "t": time.perf_counter(), "c": time.process_time()}

    def record(num_timesteps: int) -> None:
        clock["train"] += time.perf_counter() - clock["t"]
        clock["cpu"] += time.process_time() - clock["c"]
        result = evaluate_vector(SB3Policy(model), eval_envs, HELDOUT_SEED, case=case)
        evals.append({"global_step": num_timesteps, "train_time_s": clock["train"], "train_cpu_s": clock["cpu"],
                      **result.to_dict()})
        clock["t"], clock["c"] = time.perf_counter(), time.process_time()

    class Every(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps // eval_every > len(evals):
                record(self.num_timesteps)
            return True

    model.learn(total_timesteps=steps, callback=Every())
    if not evals or evals[-1]["global_step"] != model.num_timesteps:
        record(model.num_timesteps)
    folder = Path(out) / f"case{case}" / name / f"seed{seed}"
    folder.mkdir(parents=True, exist_ok=True)
    write_json(folder / "evals.json", evals)
    return f"{folder}: {len(evals)} evaluations, final success {evals[-1]['success']:.2f}"


def summary(out: Path, threshold: float = 0.97) -> str:
    """Markdown table of the SB3 runs under ``out``."""
    lines = [f"| case | setting | steps to {threshold:.0%} per seed | median | final success per seed |",
             "|---|---|---|---|---|"]
    for case_dir in sorted(out.glob("case*")):
        for setting in sorted(p for p in case_dir.iterdir() if p.is_dir()):
            runs = [json.loads(p.read_text()) for p in sorted(setting.glob("seed*/evals.json"))]
            if runs:
                reached = [steps_to_success(r, threshold) for r in runs]
                final = ", ".join(f"{r[-1]['success']:.2f}" for r in runs)
                per_seed = ", ".join(format_steps(s) for s in reached)
                lines.append(f"| {case_dir.name[4:]} | {setting.name} | {per_seed} | "
                             f"{format_steps(median_steps(reached))} | {final} |")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point (``python tools/compare_sb3.py --help``)."""
    parser = argparse.ArgumentParser(description="stable-baselines3 PPO on the lifting environment.")
    parser.add_argument("--case", type=int, default=1)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--settings", nargs="+", default=["sb3-defaults", "sb3-matched", "sb3-matched-relu"])
    parser.add_argument("--steps", type=int, default=500_000)
    parser.add_argument("--eval-every", type=int, default=10_000)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("-o", "--out", type=Path, default=Path("runs/sb3"))
    parser.add_argument("--summary-only", action="store_true")
    args = parser.parse_args(argv)
    if not args.summary_only:
        jobs = [(args.case, n, s, args.steps, args.eval_every, str(args.out))
                for n in args.settings for s in args.seeds]
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            for line in pool.map(_run, jobs):
                print(line, flush=True)
    print(summary(args.out))


if __name__ == "__main__":
    main()
