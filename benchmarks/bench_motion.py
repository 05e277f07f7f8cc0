"""The time to time one lift: robocrane.motion.time_parametrize (toppra) on the scripted planner's lifts.

The lifts are the joint paths (``info["q"]`` per step) of the scripted planner on cases 1-4, ``--lifts`` seeds
each. Each lift is timed ``--rounds`` times (CPU and wall clock, medians printed with the load average), with
the duration of the motion, the stretch toppra's answer needed to keep every sample within the limits and
the largest sampled speed and acceleration as fractions of the limits; then the swing of the load (6.5 m) is
timed once per lift. With ``--compare`` the same lifts are timed by ruckig (``pip install ruckig``, the bench
extra) for docs/motion.md's choice: ruckig's open-source version cannot pass through intermediate waypoints
without stopping, so each waypoint is a stop (phase-synchronized segments, the joint-space line between two
waypoints), acceleration-limited (jerk unbounded) and jerk-limited (jerk = 4 x the acceleration limit per s).
With ``--site`` each lift is also timed checked against its site (``LiftProblem.time_parametrize``: the env's
swept check between consecutive samples, refused corners rounded less), paired with the unchecked timing in
the same rounds: the corners tightened, the boom tip's largest distance from the checked joint-space lines,
the durations and the CPU time of both, and of the check alone on the answer's samples.

    python benchmarks/bench_motion.py                 # as in docs/motion.md
    python benchmarks/bench_motion.py --compare
    python benchmarks/bench_motion.py --site
    python benchmarks/bench_motion.py --site --planner rrtconnect --lifts 10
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
    return {name: path for name, (path, _) in scripted_lifts(per_case).items()}


def scripted_lifts(per_case: int) -> dict[str, tuple[np.ndarray, object]]:
    """The scripted planner's joint paths, ``per_case`` seeds of each case, each with its ``LiftProblem``."""
    from robocrane.env import CraneLiftEnv, ScriptedPlanner
    from robocrane.planning import LiftProblem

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
            problem = LiftProblem(env.world, env.scenario_set.scenario(0, env.world), env.dynamics.goal_tolerance)
            out[f"case {case} seed {seed}"] = (np.array(path), problem)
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


def tip_distance(crane: robocrane.Crane, path: np.ndarray, q: np.ndarray, per_segment: int = 2000) -> float:
    """The boom tip's largest distance [m] from the tips of the waypoints' joint-space lines, over the samples
    ``q``: against ``per_segment`` configurations of each line (a KD-tree; it overestimates by at most half the
    tip's travel between two of them, about 2 mm on the scripted lifts)."""
    from scipy.spatial import cKDTree

    s = np.linspace(0.0, 1.0, per_segment + 1)[:, None]
    dense = np.concatenate([a + s * (b - a) for a, b in zip(path[:-1], path[1:], strict=True)])
    return float(cKDTree(crane.position(dense)).query(crane.position(q))[0].max())


def planned_lifts(per_case: int, planner: str) -> dict[str, tuple[np.ndarray, object]]:
    """``planner``'s joint paths of the planning benchmark's first ``per_case`` lifts of each case
    (``robocrane.planning.plan``, 5 s each), with their ``LiftProblem``; lifts it did not solve are left out."""
    from robocrane.planning import LiftProblem, benchmark_scenarios, plan
    from robocrane.planning.plan import lift_env

    out = {}
    for case in (1, 2, 3, 4):
        env = lift_env(case)
        for i in range(per_case):
            result = plan(case, i, planner, time_limit=5.0)
            if result.success:
                scenario = benchmark_scenarios(case).scenarios[i]
                out[f"case {case} lift {i}"] = (np.asarray(result.q_path),
                                                LiftProblem(env.world, scenario, env.dynamics.goal_tolerance))
    return out


def site_checked(crane: robocrane.Crane, per_case: int, rounds: int, planner: str) -> None:
    """The unchecked and the site-checked timing of each lift, paired round by round."""
    chosen = scripted_lifts(per_case) if planner == "scripted" else planned_lifts(per_case, planner)
    print(f"\n{planner} lifts, timed unchecked and checked against their sites:")
    print(f"\n{'lift':<16} {'corners':>7} {'tightened':>9} {'stops':>5} {'refused':>7} {'tip off before m':>16} "
          f"{'after m':>8} {'duration before s':>17} {'after s':>8} {'CPU before ms':>13} {'after ms':>8} "
          f"{'check ms':>8}")
    totals = np.zeros(2)
    tightened_all, cpu_free, cpu_checked, check_cpu = 0, [], [], []
    worst = [0.0, 0.0]
    for name, (path, problem) in chosen.items():
        free_cpu, checked_cpu = [], []
        for _ in range(rounds):  # paired: the same round times both
            c = time.process_time()
            free = time_parametrize(crane, path)
            free_cpu.append(time.process_time() - c)
            c = time.process_time()
            checked = problem.time_parametrize(path)
            checked_cpu.append(time.process_time() - c)
        c = time.process_time()
        for _ in range(rounds):
            problem.motion_failures(checked.q)
        check_cpu.append((time.process_time() - c) / rounds)
        tightened = int((checked.corner_blends < 0.25).sum())
        stops = int((checked.corner_blends == 0.0).sum())
        before, after = tip_distance(crane, path, free.q), tip_distance(crane, path, checked.q)
        tightened_all += tightened
        worst = [max(worst[0], before), max(worst[1], after)]
        cpu_free.append(statistics.median(free_cpu))
        cpu_checked.append(statistics.median(checked_cpu))
        totals += [free.duration, checked.duration]
        print(f"{name:<16} {len(checked.corner_blends):>7} {tightened:>9} {stops:>5} {checked.refused.size:>7} "
              f"{before:>16.4f} {after:>8.4f} {free.duration:>17.2f} {checked.duration:>8.2f} "
              f"{cpu_free[-1] * 1e3:>13.1f} {cpu_checked[-1] * 1e3:>8.1f} {check_cpu[-1] * 1e3:>8.2f}")
    print(f"{len(cpu_free)} lifts: {tightened_all} corners tightened; the tip's largest distance from the lines "
          f"{worst[0]:.4f} m before, {worst[1]:.4f} m after; total duration {totals[0]:.2f} s before, "
          f"{totals[1]:.2f} s after; median CPU per lift {statistics.median(cpu_free) * 1e3:.1f} ms before, "
          f"{statistics.median(cpu_checked) * 1e3:.1f} ms after; the check alone "
          f"{statistics.median(check_cpu) * 1e3:.2f} ms (the answer's samples, mean of {rounds} calls)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lifts", type=int, default=3, help="scripted lifts per case")
    parser.add_argument("--rounds", type=int, default=5, help="timings per lift")
    parser.add_argument("--compare", action="store_true", help="time the lifts with ruckig too")
    parser.add_argument("--site", action="store_true", help="time the lifts checked against their sites too")
    parser.add_argument("--planner", default="scripted",
                        help="--site's lifts: the scripted planner's (default) or a planner's of the planning "
                             "benchmark's lifts (rrtconnect, ...)")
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
    if args.site:
        site_checked(crane, args.lifts, args.rounds, args.planner)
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
