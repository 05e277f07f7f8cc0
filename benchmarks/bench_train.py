"""Where the CPU time of a whole training run goes: ``robocrane train`` in this process, timed by phase.

Issue 17. Runs ``robocrane train --case C --steps N --seed S`` (default: case 1, 200,000 steps, seed 0) with a
CPU-time counter around each phase: importing torch, the default preset's clone of 2,048 scripted episodes
(about 92,000 of the steps, docs/rl.md), building the training and held-out environments (their
scenario pools), creating the Adam optimizer (torch.optim imports torch._dynamo on first use), the rollouts,
the PPO updates, the vector env's steps (training and evaluation), the held-out evaluations and the
checkpoints. Prints one JSON line: the whole process's CPU seconds, environment steps per CPU-second of the
whole run and of its training loop (rollout + update), and each phase's CPU seconds.

    python benchmarks/bench_train.py                         # case 1, 200,000 steps, seed 0
    python benchmarks/bench_train.py --case 2 --steps 100000
"""

from __future__ import annotations

import time

START_CPU = time.process_time()

import argparse  # noqa: E402
import contextlib  # noqa: E402
import io  # noqa: E402
import json  # noqa: E402
import tempfile  # noqa: E402
from collections.abc import Callable  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

CPU: dict[str, float] = {}


def timed(owner: Any, name: str, phase: str) -> None:
    """Replace ``owner.name`` by a wrapper that adds its CPU time to ``CPU[phase]``."""
    original: Callable[..., Any] = getattr(owner, name)

    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return original(*args, **kwargs)
        finally:
            CPU[phase] = CPU.get(phase, 0.0) + time.process_time() - start

    setattr(owner, name, wrapper)


def main() -> None:
    """Command-line entry point (``python benchmarks/bench_train.py --help``)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--case", type=int, default=1)
    parser.add_argument("--steps", type=int, default=200_000,
                        help="run length; at least the clone's ~92,000 steps plus one 2,048-step update")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    import torch

    CPU["import torch"] = time.process_time() - START_CPU
    import robocrane.env.vector_env as vector_env
    import robocrane.rl.ppo as ppo
    import robocrane.rl.runs as runs
    from robocrane.cli import main as cli_main
    from robocrane.rl.history import read_run

    timed(runs, "_make_vec", "training env (scenario pool)")
    timed(runs, "pool_vec", "validation env (scenario pool)")
    timed(torch.optim.Adam, "__init__", "Adam() (imports torch._dynamo)")
    timed(ppo.PPOTrainer, "clone_demonstrations", "clone of the scripted episodes")
    timed(ppo.PPOTrainer, "_rollout", "rollouts")
    timed(ppo.PPOTrainer, "_optimize", "updates")
    timed(vector_env.CraneLiftVectorEnv, "step", "env steps (training and evaluation)")
    timed(runs, "evaluate_vector", "evaluations")
    timed(runs, "save_checkpoint", "checkpoints")
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "run"
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # the command's own table is not this script's output
                cli_main(["train", "--case", str(args.case), "--steps", str(args.steps), "--seed", str(args.seed),
                          "-o", str(out)])
        except SystemExit as exc:
            if exc.code:
                raise
        updates = read_run(out)["updates"]
    if not updates:
        raise SystemExit(f"no PPO update in {args.steps} steps: the default preset's clone takes about 92,000 of "
                         "them; give more --steps")
    last = updates[-1]
    total = time.process_time() - START_CPU
    steps, train_cpu = last["global_step"], last["train_cpu_s"]
    print(json.dumps({"case": args.case, "steps": steps, "seed": args.seed, "cpu_s": round(total, 2),
                      "steps_per_cpu_s": round(steps / total), "train_cpu_s": round(train_cpu, 2),
                      "train_steps_per_cpu_s": round(steps / train_cpu),
                      **{phase: round(seconds, 2) for phase, seconds in CPU.items()}}))


if __name__ == "__main__":
    main()
