"""stable-baselines3's PPO on the same lifting environment and held-out evaluation (benchmark only).

Needs the ``bench`` extra (``pip install "robocrane[bench]"``: stable-baselines3)::

    python tools/compare_sb3.py -o runs/sb3                  # the sweep tools/sweeps/sb3.toml, then the table
    python tools/compare_sb3.py --summary-only -o runs/sb3   # the table again

The runs are a sweep (:func:`robocrane.rl.sweep.run_sweep` on a local Ray instance, ``--address`` for a
cluster; a rerun skips the finished runs) whose presets are the SB3 settings below and whose tasks run
:func:`sb3_task` instead of robocrane's trainer.

Three SB3 settings: ``sb3-defaults`` (SB3's PPO defaults: one env, 2048-step rollouts, minibatches
of 64, tanh, log-std 0), ``sb3-matched`` (robocrane's default preset translated: 16 envs x 128 steps,
4 minibatches of 512, tanh, log-std -1, entropy 0.01, gradient clip 0.5, linear learning-rate decay)
and ``sb3-matched-relu`` (the same with ReLU). SB3 normalizes advantages per minibatch and has no
reward scaling. Every ``eval_every`` steps (the sweep file's ``[run]`` table) the deterministic SB3 policy is
evaluated with :func:`robocrane.rl.evaluation.evaluate_vector` on the same held-out scenarios as robocrane's
runs. Each run writes ``OUT/<task id>/evals.json`` (``case1/sb3-matched/steps500000/seed0``) and its entry in
``OUT/summary.json``; the table is a Markdown table read from the summary.
SB3 counts steps without gymnasium's next-step autoreset transitions, robocrane counts them (about
one extra step per episode), so the step counts slightly favour SB3.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from robocrane._files import make_folder
from robocrane.rl.history import format_steps, median_steps, write_json
from robocrane.rl.sweep import evals_summary, progress_printer, read_summary, run_sweep
from robocrane.rl.sweep_file import SweepTask, load_sweep

ROOT = Path(__file__).resolve().parents[1]


class SB3Policy:
    """Adapter: an SB3 model behind the ``act(obs, deterministic)`` of :class:`robocrane.rl.networks.Policy`."""

    def __init__(self, model: Any):
        self.model = model

    def act(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        action, _ = self.model.predict(np.asarray(obs, dtype=np.float32), deterministic=deterministic)
        return np.clip(action, -1.0, 1.0)


#: The SB3 settings, the presets of an SB3 sweep file.
SETTINGS = ("sb3-defaults", "sb3-matched", "sb3-matched-relu")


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


def sb3_task(task: SweepTask, run_dir: Path) -> dict[str, Any]:
    """A sweep task: train SB3's PPO with the setting named by the task's preset; ``run_dir/evals.json``."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    from robocrane.env import CraneLiftEnv
    from robocrane.rl.config import PPOConfig
    from robocrane.rl.evaluation import evaluate_vector, pool_vec

    case, seed, eval_every = task.case, task.seed, task.eval_every or task.steps
    torch.set_num_threads(1)
    n_envs, kwargs = _settings(task.preset)
    observation = PPOConfig.default().observation  # the states robocrane's default preset is trained on
    venv = make_vec_env(lambda: CraneLiftEnv(case=case, observation=observation), n_envs=n_envs, seed=seed)
    model = PPO("MlpPolicy", venv, seed=seed, device="cpu", verbose=0, **kwargs)
    eval_envs = pool_vec(case, task.eval_episodes, "validation", observation)
    evals: list[dict[str, Any]] = []
    clock = {"train": 0.0, "cpu": 0.0, "t": time.perf_counter(), "c": time.process_time()}

    def record(num_timesteps: int) -> None:
        clock["train"] += time.perf_counter() - clock["t"]
        clock["cpu"] += time.process_time() - clock["c"]
        result = evaluate_vector(SB3Policy(model), eval_envs, None, case=case)
        evals.append({"global_step": num_timesteps, "train_time_s": clock["train"], "train_cpu_s": clock["cpu"],
                      **result.to_dict()})
        clock["t"], clock["c"] = time.perf_counter(), time.process_time()

    class Every(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps // eval_every > len(evals):
                record(self.num_timesteps)
            return True

    model.learn(total_timesteps=task.steps, callback=Every())
    if not evals or evals[-1]["global_step"] != model.num_timesteps:
        record(model.num_timesteps)
    make_folder(run_dir, "the run folder")
    write_json(run_dir / "evals.json", evals)
    return {"global_step": int(model.num_timesteps), **evals_summary(evals)}


def summary(out: Path, threshold_label: str = "97%") -> str:
    """Markdown table of the finished SB3 runs in ``out/summary.json`` (the header alone when there is none)."""
    lines = [f"| case | setting | steps to {threshold_label} per seed | median | final success per seed |",
             "|---|---|---|---|---|"]
    rows: dict[tuple[int, str], list[dict[str, Any]]] = {}
    for entry in (read_summary(out) or {"tasks": []})["tasks"]:
        if entry["status"] == "finished":
            rows.setdefault((entry["settings"]["case"], entry["settings"]["preset"]), []).append(entry)
    for case, setting in sorted(rows):
        runs = sorted(rows[case, setting], key=lambda e: e["settings"]["seed"])
        reached = [e["steps_to_97"] for e in runs]
        final = ", ".join(f"{e['validation_success']:.2f}" for e in runs)
        per_seed = ", ".join(format_steps(s) for s in reached)
        lines.append(f"| {case} | {setting} | {per_seed} | {format_steps(median_steps(reached))} | {final} |")
    return "\n".join(lines)



def main(argv: Sequence[str] | None = None) -> None:
    """Command-line entry point (``python tools/compare_sb3.py --help``)."""
    parser = argparse.ArgumentParser(description="stable-baselines3 PPO on the lifting environment.")
    parser.add_argument("--sweep", type=Path, default=ROOT / "tools" / "sweeps" / "sb3.toml",
                        help="sweep file whose presets are SB3 settings (default: tools/sweeps/sb3.toml)")
    parser.add_argument("-o", "--out", type=Path, default=Path("runs/sb3"))
    parser.add_argument("--address", default=None, help="Ray cluster address (default: a local Ray instance)")
    parser.add_argument("--cpus", type=int, default=None, help="CPUs of the local Ray instance (default: all)")
    parser.add_argument("--summary-only", action="store_true", help="print the table of the runs in --out")
    args = parser.parse_args(argv)
    if not args.summary_only:
        sweep = load_sweep(args.sweep, presets=SETTINGS)
        run_sweep(sweep, args.out, address=args.address, num_cpus=args.cpus, task_fn=sb3_task,
                  progress=progress_printer())
    print(summary(args.out))


if __name__ == "__main__":
    main()
