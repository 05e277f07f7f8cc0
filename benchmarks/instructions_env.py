"""Instructions per environment-step of the vector env (callgrind): a figure the machine's phase does not move.

The shared cores of this machine run the same code 1.5-2 times faster or slower from one hour to the next
(docs/benchmarks.md); callgrind counts executed instructions instead, the same for the same code and inputs.
Each configuration runs twice under callgrind, with ``--steps`` and with no measured steps (both after the same
construction, reset and 50 warm-up steps), and the difference is divided by the environment-steps: robocrane's
vector env and the ablation of ``bench_env.py`` (:class:`bench_env.RegionBatch`: the prototype's workspace test
in place of the crane's move). Needs ``valgrind`` (Debian package); about 5 minutes on 2 cores.

    python benchmarks/instructions_env.py                  # 256 envs, 200 steps, case 3
    python benchmarks/instructions_env.py --envs 64 --steps 400
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

WARM_UP = 50


def rollout(case: int, envs: int, steps: int, ablation: bool) -> None:
    """Build, reset, warm up and step the vector env as ``bench_env.py`` does (the process callgrind measures)."""
    sys.path.insert(0, str(Path(__file__).parent))
    from bench_env import vector_runner

    vector_runner(case, envs, WARM_UP + steps, ablation)()


def count(case: int, envs: int, steps: int, ablation: bool) -> int:
    """Instructions callgrind counts for one :func:`rollout` in a child process."""
    cmd = ["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", sys.executable, __file__, "--child",
           "--case", str(case), "--envs", str(envs), "--steps", str(steps)] + (["--ablation"] if ablation else [])
    done = subprocess.run(cmd, capture_output=True, text=True, check=True)
    found = re.search(r"Collected : (\d+)", done.stderr)
    if found is None:
        raise SystemExit(f"callgrind printed no count:\n{done.stderr[-2000:]}")
    return int(found.group(1))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", type=int, default=3, choices=(1, 2, 3, 4))
    parser.add_argument("--envs", type=int, default=256)
    parser.add_argument("--steps", type=int, default=200, help="measured vector steps")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--ablation", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        rollout(args.case, args.envs, args.steps, args.ablation)
        return
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    runs = [(ablation, steps) for ablation in (False, True) for steps in (0, args.steps)]
    with ThreadPoolExecutor(max_workers=2) as pool:
        counts = list(pool.map(lambda run: count(args.case, args.envs, run[1], run[0]), runs))
    per_step = {ablation: (counts[2 * i + 1] - counts[2 * i]) / (args.steps * args.envs)
                for i, ablation in enumerate((False, True))}
    print(f"instructions per environment-step (callgrind), case {args.case}, {args.envs} envs, "
          f"{args.steps} steps, random actions")
    print(f"{'robocrane vector env':<34} {per_step[False]:>10,.0f}")
    print(f"{'ablation (region test, no move)':<34} {per_step[True]:>10,.0f}")
    print(f"{'ratio ablation / robocrane':<34} {per_step[True] / per_step[False]:>10.3f}")


if __name__ == "__main__":
    main()
