"""Instructions per PPO update (callgrind): the update's cost as a figure the shared machine's load does not move.

Issue 17. One :class:`~robocrane.rl.ppo.PPOTrainer` with the default preset updates ``--updates`` times on a
fixed synthetic batch of the lifting task's shapes (2,048 transitions of 14 observations and 3 actions; the
update's cost does not depend on the values) after one warm-up update. Under valgrind's callgrind the counters
are zeroed after the warm-up and dumped after the measured updates (``callgrind_control``), so imports and
set-up are not counted. Needs ``valgrind`` (Debian package); several minutes on 2 cores.

    python benchmarks/instructions_update.py                 # 3 updates
    python benchmarks/instructions_update.py --updates 5
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path


def updates(count: int) -> None:
    """The measured process: ``count`` updates between a zeroing and a dump of callgrind's counters."""
    import gymnasium as gym
    import numpy as np
    import torch

    from robocrane.rl.config import PPOConfig
    from robocrane.rl.ppo import PPOTrainer

    class Still(gym.Env[np.ndarray, np.ndarray]):
        observation_space = gym.spaces.Box(-1.0, 1.0, (14,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

        def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
            super().reset(seed=seed)
            return np.zeros(14, np.float32), {}

        def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
            return np.zeros(14, np.float32), 0.0, False, False, {}

    trainer = PPOTrainer(Still, PPOConfig.default(), 0)
    rng = torch.Generator().manual_seed(1)
    n = 2048
    batch = {"obs": torch.randn(n, 14, generator=rng), "actions": torch.randn(n, 3, generator=rng),
             "logp": torch.randn(n, generator=rng) - 3.0, "advantages": torch.randn(n, generator=rng),
             "returns": torch.randn(n, generator=rng)}
    trainer._optimize(batch)  # warm-up: lazy imports, the allocator's first blocks
    control = ["callgrind_control", "-z", str(os.getpid())]
    subprocess.run(control, check=True, capture_output=True)
    for _ in range(count):
        trainer._optimize(batch)
    subprocess.run(["callgrind_control", "-d", "measured", str(os.getpid())], check=True, capture_output=True)


def main() -> None:
    """Command-line entry point (``python benchmarks/instructions_update.py --help``)."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--updates", type=int, default=3)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        updates(args.updates)
        return
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "callgrind.out"
        subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable, __file__,
                        "--child", "--updates", str(args.updates)], check=True, capture_output=True)
        measured = re.search(r"^summary: (\d+)", Path(f"{out}.1").read_text(), flags=re.MULTILINE)
    if measured is None:
        raise SystemExit("callgrind wrote no dump of the measured updates")
    per_update = int(measured.group(1)) / args.updates
    print(f"{per_update / 1e6:.1f} M instructions per update (2,048 transitions, 10 epochs of 4 minibatches)")


if __name__ == "__main__":
    main()
