"""Instructions per environment-step of the vector env (callgrind): a figure the machine's phase does not move.

The shared cores of this machine run the same code 1.5-2 times faster or slower from one hour to the next
(docs/benchmarks.md); callgrind counts executed instructions instead, the same for the same code and inputs.
The vector env runs twice under callgrind, with ``--steps`` and with no measured steps, both after the same
construction, reset and 50 warm-up steps (the kernels loaded from numba's cache). Callgrind counts only between
the child's own ``callgrind_control -i on`` and ``-i off`` around the measured steps (``--instr-atstart=no``), so
the start of Python, the imports and the cache loading, whose counts vary from one process to the next (by
millions: hash randomization, the allocator), stay out; the difference of the two counts, divided by the
environment-steps, is the steps' alone. Needs ``valgrind`` (Debian package); a few minutes on 2 cores.

    python benchmarks/instructions_env.py                  # 256 envs, 200 steps, case 3
    python benchmarks/instructions_env.py --envs 64 --steps 400
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

WARM_UP = 50


def rollout(case: int, envs: int, steps: int, counted: bool = False) -> None:
    """Build, reset, warm up and step the vector env as ``bench_env.py`` does (the process callgrind measures);
    ``counted``: callgrind's instrumentation on for the ``steps`` after the warm-up only."""
    sys.path.insert(0, str(Path(__file__).parent))
    from bench_env import vector_rollout

    vec, actions = vector_rollout(case, envs, WARM_UP + steps)
    for action in actions[:WARM_UP]:
        vec.step(action)
    if counted:
        instrument("on")
    for action in actions[WARM_UP:]:
        vec.step(action)
    if counted:
        instrument("off")


def instrument(state: str) -> None:
    """Turn callgrind's instrumentation of this process on or off (it answers once the state has changed)."""
    subprocess.run(["callgrind_control", "-i", state, str(os.getpid())], check=True, capture_output=True)


def count(case: int, envs: int, steps: int) -> int:
    """Instructions callgrind counts for one :func:`rollout` in a child process."""
    cmd = ["valgrind", "--tool=callgrind", "--instr-atstart=no", "--callgrind-out-file=/dev/null", sys.executable,
           __file__, "--child", "--counted", "--case", str(case), "--envs", str(envs), "--steps", str(steps)]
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
    parser.add_argument("--counted", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        rollout(args.case, args.envs, args.steps, args.counted)
        return
    if shutil.which("valgrind") is None:
        raise SystemExit("valgrind is not installed (apt-get install valgrind)")
    rollout(args.case, args.envs, 0)  # compile the kernels into numba's cache outside callgrind
    with ThreadPoolExecutor(max_workers=2) as pool:
        empty, full = pool.map(lambda steps: count(args.case, args.envs, steps), (0, args.steps))
    print(f"instructions per environment-step (callgrind), case {args.case}, {args.envs} envs, "
          f"{args.steps} steps, random actions")
    print(f"{'robocrane vector env':<34} {(full - empty) / (args.steps * args.envs):>10,.0f}")


if __name__ == "__main__":
    main()
