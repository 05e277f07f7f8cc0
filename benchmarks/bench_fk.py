"""Forward-kinematics speed of robocrane next to Pinocchio and the memory-bandwidth floor, in one run.

Single-configuration latency [us per call] and batched throughput [M configurations/s] of
``Crane.position``, ``Crane.fk`` and ``DHChain.fk``, beside Pinocchio on the same crane (the model from
``crane.to_pinocchio()``, called in a Python loop as users call it) and ``np.copy`` of the same input
(the floor: any batched FK must at least read its input and write as much). Fixed seed, medians of
repeats timed with ``time.perf_counter``; every ratio is taken within this one run.

    python benchmarks/bench_fk.py            # 1M configurations, as in docs/benchmarks.md
    python benchmarks/bench_fk.py --n 200000 --rounds 3
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from typing import Any

import numpy as np
import pinocchio as pin

import robocrane

SEED = 20261213


def interleaved_medians(candidates: dict[str, tuple[Callable[[], Any], int]], rounds: int) -> dict[str, float]:
    """Median time per call [s] of each ``name: (fn, number)``, timing ``number`` calls per sample.

    The candidates are timed round-robin, every one once per round, so that load from other processes
    on the shared cores falls on all of them alike and the ratios stay meaningful.
    """
    for fn, _ in candidates.values():
        fn()  # warm-up
    times: dict[str, list[float]] = {name: [] for name in candidates}
    for _ in range(rounds):
        for name, (fn, number) in candidates.items():
            start = time.perf_counter()
            for _ in range(number):
                fn()
            times[name].append((time.perf_counter() - start) / number)
    return {name: statistics.median(values) for name, values in times.items()}


def pinocchio_calls(crane: robocrane.Crane) -> dict[str, Callable[[np.ndarray], Any]]:
    """Three ways to get the boom tip from Pinocchio for one configuration, leanest last."""
    model = crane.to_pinocchio()
    data = model.createData()
    fid = model.getFrameId("boom_tip")

    def idiomatic(q: np.ndarray) -> np.ndarray:  # the tutorials' way: all frames, then read one
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        return data.oMf[fid].translation

    def one_frame(q: np.ndarray) -> np.ndarray:  # update only the boom-tip frame
        pin.forwardKinematics(model, data, q)
        return pin.updateFramePlacement(model, data, fid).translation

    def joints_only(q: np.ndarray) -> None:  # forwardKinematics alone: joint placements, nothing read out
        pin.forwardKinematics(model, data, q)

    return {"pinocchio fk+frames+oMf": idiomatic, "pinocchio fk+frame(tip)": one_frame,
            "pinocchio fk only": joints_only}


def loop(call: Callable[[np.ndarray], Any], q: np.ndarray) -> Callable[[], None]:
    """A Python loop of ``call`` over the rows of ``q``, storing each result when there is one."""
    out = np.empty((len(q), 3))

    def run() -> None:
        for i in range(len(q)):
            value = call(q[i])
            if value is not None:
                out[i] = value

    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1_000_000, help="configurations in the batch")
    parser.add_argument("--rounds", type=int, default=5, help="round-robin rounds (medians over them)")
    args = parser.parse_args()

    load = os.getloadavg()[0]
    crane = robocrane.copma510()
    rng = np.random.default_rng(SEED)
    batch = crane.random_configurations(args.n, rng)
    single = batch[0].copy()
    peers = pinocchio_calls(crane)
    ours: dict[str, Callable[[Any], Any]] = {"Crane.position": crane.position, "Crane.fk": crane.fk,
                                             "DHChain.fk": crane.chain.fk}

    # Sanity: the timed paths agree with Pinocchio before they are timed.
    check = batch[:2000]
    ref = np.array([peers["pinocchio fk+frame(tip)"](qi) for qi in check])
    assert np.abs(crane.position(check) - ref).max() < 1e-12 and np.abs(crane.fk(check)[:, :3, 3] - ref).max() < 1e-12
    assert np.abs(crane.chain.fk(check)[:, :3, 3] - ref).max() < 1e-12

    calls: dict[str, Callable[[Any], Any]] = {**ours, **peers, "np.copy (floor)": np.copy}
    single_lat = interleaved_medians({name: (lambda f=f: f(single), 10_000) for name, f in calls.items()},
                                     args.rounds)
    # Batched calls and the Pinocchio loops share the rounds, so their ratios come from the same moments.
    fast = {name: (lambda f=f: f(batch), 3) for name, f in {**ours, "np.copy": np.copy}.items()}
    loops = {name + " (loop)": (loop(call, batch), 1) for name, call in peers.items()}
    batched = interleaved_medians({**fast, **loops}, args.rounds)
    rows: list[tuple[str, float, float]] = []  # name, single latency [s], batched throughput [configs/s]
    for name in ours:
        rows.append((name, single_lat[name], args.n / batched[name]))
    for name in peers:
        rows.append((name + " (loop)", single_lat[name], args.n / batched[name + " (loop)"]))
    rows.append(("np.copy (floor)", single_lat["np.copy (floor)"], args.n / batched["np.copy"]))

    by_name = {name: (lat, thr) for name, lat, thr in rows}
    idiom, lean = by_name["pinocchio fk+frames+oMf (loop)"], by_name["pinocchio fk+frame(tip) (loop)"]
    floor = by_name["np.copy (floor)"][1]
    print(f"robocrane {robocrane.__version__}, numpy {np.__version__}, pinocchio {pin.__version__}, "
          f"Python {platform.python_version()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores (load average {load:.2f} at start); n = {args.n:,}, seed {SEED}")
    print(f"{'':34s}{'single [us]':>12s}{'batched [M/s]':>15s}{'x pin loop':>12s}{'x pin lean':>12s}"
          f"{'copy / it':>11s}")
    for name, lat, thr in rows:
        print(f"{name:34s}{lat * 1e6:12.3f}{thr / 1e6:15.2f}{thr / idiom[1]:12.1f}{thr / lean[1]:12.1f}"
              f"{floor / thr:11.2f}")

    pos_lat, pos_thr = by_name["Crane.position"]
    print("\ntargets (ratios in this run):")
    for text, ok in (
        (f"batched Crane.position / Pinocchio loop = {pos_thr / idiom[1]:.0f}x "
         f"(lean loop: {pos_thr / lean[1]:.0f}x), target >= 40x", pos_thr / idiom[1] >= 40),
        (f"np.copy / batched Crane.position = {floor / pos_thr:.2f}, target <= 3", floor / pos_thr <= 3),
        (f"single Crane.position = {pos_lat * 1e6:.2f} us vs one Pinocchio call {idiom[0] * 1e6:.2f} us "
         f"(lean {lean[0] * 1e6:.2f} us, fk only {by_name['pinocchio fk only (loop)'][0] * 1e6:.2f} us), "
         f"target: no slower", pos_lat <= idiom[0]),
    ):
        print(f"  [{'met' if ok else 'MISSED'}] {text}")


if __name__ == "__main__":
    main()
