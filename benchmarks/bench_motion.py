"""The time to time one lift: robocrane.motion.time_parametrize (toppra) on the scripted planner's lifts.

The lifts are the joint paths (``info["q"]`` per step) of the scripted planner on cases 1-4, ``--lifts`` seeds
each. Each lift is timed ``--rounds`` times (CPU and wall clock, medians printed with the load average), with
the duration of the motion, the stretch toppra's answer needed to keep every sample within the limits and
the largest sampled speed and acceleration as fractions of the limits; then the swing of the load (6.5 m) is
timed once per lift. With ``--compare`` the same lifts are timed by ruckig (``pip install ruckig``, the bench
extra) for docs/motion.md's choice: ruckig's open-source version cannot pass through intermediate waypoints
without stopping, so each waypoint is a stop (phase-synchronized segments, the joint-space line between two
waypoints), acceleration-limited (jerk unbounded) and jerk-limited (jerk = 4 x the acceleration limit per s).

    python benchmarks/bench_motion.py                 # as in docs/motion.md
    python benchmarks/bench_motion.py --compare
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

import robocrane
from robocrane.motion import swing, time_parametrize


def lifts(per_case: int) -> dict[str, np.ndarray]:
    """The scripted planner's joint paths, ``per_case`` seeds of each case."""
    from robocrane.env import CraneLiftEnv, ScriptedPlanner

    out = {}
    for case in (1, 2, 3, 4):
        env = CraneLiftEnv(case=case)
        planner = ScriptedPlanner(env)
        for seed in range(per_case):
            obs, info = env.reset(seed=seed)
            path = [info["q"]]
            while True:
                obs, _, terminated, truncated, info = env.step(planner(obs))
                path.append(info["q"])
                if terminated or truncated:
                    break
            out[f"case {case} seed {seed}"] = np.array(path)
    return out


def timed(function, rounds: int) -> tuple[float, float, object]:
    """Median CPU and wall seconds of ``function()`` over ``rounds`` calls, and its last answer."""
    cpu, wall, answer = [], [], None
    for _ in range(rounds):
        c, w = time.process_time(), time.perf_counter()
        answer = function()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - w)
    return statistics.median(cpu), statistics.median(wall), answer


def ruckig_stops(crane: robocrane.Crane, path: np.ndarray, jerk_factor: float | None, rate_hz: float = 50.0):
    """(duration [s], largest |qd|/v, largest |qdd|/a, CPU s of ruckig's solves) of ruckig stopping at each waypoint."""
    import ruckig

    keep = np.concatenate([[True], np.any(np.diff(path, axis=0) != 0, axis=1)])
    path = path[keep]
    v, a = crane.velocity_limits, crane.acceleration_limits
    generator = ruckig.Ruckig(7, 1.0 / rate_hz)
    inp = ruckig.InputParameter(7)
    inp.max_velocity, inp.max_acceleration = v.tolist(), a.tolist()
    if jerk_factor is not None:
        inp.max_jerk = (a * jerk_factor).tolist()
    inp.synchronization = ruckig.Synchronization.Phase
    duration, qd_ratio, qdd_ratio, solving = 0.0, 0.0, 0.0, 0.0
    for start, end in zip(path[:-1], path[1:], strict=True):
        inp.current_position, inp.target_position = start.tolist(), end.tolist()
        inp.current_velocity = inp.current_acceleration = inp.target_velocity = inp.target_acceleration = [0.0] * 7
        segment = ruckig.Trajectory(7)
        clock = time.process_time()
        generator.calculate(inp, segment)
        solving += time.process_time() - clock
        for t in np.arange(0.0, segment.duration, 1.0 / rate_hz):
            _, qd, qdd = segment.at_time(t)
            qd_ratio = max(qd_ratio, float(np.max(np.abs(qd) / v)))
            qdd_ratio = max(qdd_ratio, float(np.max(np.abs(qdd) / a)))
        duration += segment.duration
    return duration, qd_ratio, qdd_ratio, solving


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lifts", type=int, default=3, help="scripted lifts per case")
    parser.add_argument("--rounds", type=int, default=5, help="timings per lift")
    parser.add_argument("--compare", action="store_true", help="time the lifts with ruckig too")
    args = parser.parse_args()
    crane = robocrane.copma510()
    paths = lifts(args.lifts)
    time_parametrize(crane, next(iter(paths.values())))  # imports toppra and scipy outside the timings
    print(f"robocrane {robocrane.__version__}, Python {platform.python_version()}, {platform.machine()}, "
          f"load average {os.getloadavg()[0]:.2f}; {args.rounds} rounds per lift")
    print(f"{'lift':<16} {'waypoints':>9} {'CPU ms':>7} {'wall ms':>8} {'duration s':>10} {'stretch':>8} "
          f"{'|qd|/v':>7} {'|qdd|/a':>8} {'swing ms':>9}")
    cpu_all, wall_all, swing_all = [], [], []
    for name, path in paths.items():
        cpu, wall, traj = timed(lambda path=path: time_parametrize(crane, path), args.rounds)
        v_ratio, a_ratio = traj.limit_ratios()
        swing_cpu = timed(lambda traj=traj: swing(traj, 6.5), 1)[0]
        cpu_all.append(cpu)
        wall_all.append(wall)
        swing_all.append(swing_cpu)
        print(f"{name:<16} {len(path):>9} {cpu * 1e3:>7.1f} {wall * 1e3:>8.1f} {traj.duration:>10.2f} "
              f"{traj.time_scale:>8.4f} {v_ratio.max():>7.4f} {a_ratio.max():>8.4f} {swing_cpu * 1e3:>9.0f}")
    print(f"median over {len(paths)} lifts: time_parametrize {statistics.median(cpu_all) * 1e3:.1f} ms CPU, "
          f"{statistics.median(wall_all) * 1e3:.1f} ms wall; swing {statistics.median(swing_all) * 1e3:.0f} ms CPU")
    if args.compare:
        print(f"\n{'lift':<16} {'toppra s':>9} {'ruckig stops s':>15} {'+jerk 4a s':>11} {'ruckig CPU ms':>14} "
              f"{'|qd|/v - 1':>9} {'|qdd|/a - 1':>9}")
        for name, path in paths.items():
            ours = time_parametrize(crane, path).duration
            stops, qd_r, qdd_r, cpu = ruckig_stops(crane, path, None)
            jerk = ruckig_stops(crane, path, 4.0)[0]
            print(f"{name:<16} {ours:>9.2f} {stops:>15.2f} {jerk:>11.2f} {cpu * 1e3:>14.2f} "
                  f"{qd_r - 1:>+9.1e} {qdd_r - 1:>+9.1e}")


if __name__ == "__main__":
    main()
