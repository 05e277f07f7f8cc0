"""The lift-planning benchmark: every planner on the same published lifts, with the env replaying every path.

For each planner and case, :func:`benchmark` plans the first ``episodes`` lifts of the case's scenario file
(:mod:`robocrane.planning.scenarios`) with :func:`~robocrane.planning.plan.plan` and measures each answer:

- **replay**: the env's rules on the path (:meth:`~robocrane.planning.problem.LiftProblem.path_code`: every
  waypoint, and every motion between waypoints by the env's swept check), the path starting at the scenario's
  start configuration and its last hook within the goal tolerance of the target. A lift counts as a success
  only when the planner says so *and* the replay agrees; a claimed success the replay refuses is counted in
  ``invalid``;
- **planning time**: the wall time of :func:`plan` (every episode, successful or not; a failure of an OMPL
  planner takes its whole time limit);
- over the successful lifts: the hook's path length [m] (each joint-space motion sampled 50 times), the joint
  travel (slew, luff and fold [rad]; telescopes [m]), the smallest clearance (container to anything, booms to
  the container, sampled every 0.02 m of travel: :meth:`~robocrane.planning.problem.LiftProblem.clearance`;
  a path whose samples touch an obstacle, a contact shallower than the env's swept check resolves, is counted in
  ``touching``) and the executed duration (:func:`robocrane.motion.time_parametrize`, rest to rest within the
  joint speeds and accelerations, checked against the lift's obstacles between consecutive samples:
  :meth:`~robocrane.planning.problem.LiftProblem.time_parametrize`). A successful lift whose path the timing
  refuses (a :class:`~robocrane.errors.RobocraneError`) stays a success, without a duration, and is counted in
  ``untimed`` with the error in its episode: one path does not end the run.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from robocrane.env.distances import FloatArray
from robocrane.errors import InvalidInputError, RobocraneError
from robocrane.planning.plan import check_case, check_planner, check_time_limit, lift_env, plan
from robocrane.planning.problem import LiftProblem
from robocrane.planning.result import PlanResult
from robocrane.planning.scenarios import benchmark_scenarios
from robocrane.planning.validity import CODES, VALID

__all__ = ["BenchmarkRow", "Episode", "benchmark", "measure"]

#: Samples per joint-space motion for the hook's path length.
HOOK_SAMPLES = 50


@dataclass(frozen=True)
class Episode:
    """One planned lift, measured (:func:`measure`)."""

    planner: str
    case: int
    scenario: int
    claimed: bool
    """The planner's own verdict."""
    replay_valid: bool
    """Whether the env's replay of the path agrees: every waypoint and motion valid, start and arrival right."""
    replay_reason: str
    planning_time_s: float
    planning_cpu_s: float
    path_length_m: float
    joint_travel_rad: float
    extension_travel_m: float
    min_clearance_m: float
    duration_s: float
    reason: str
    timing_error: str = ""
    """Why the timing refused the path of a successful lift (its duration is then NaN); empty when timed."""

    @property
    def success(self) -> bool:
        """Claimed by the planner and confirmed by the replay."""
        return self.claimed and self.replay_valid


@dataclass(frozen=True)
class BenchmarkRow:
    """One planner on one case (the JSON row of ``robocrane benchmark --json``); NaN where no lift succeeded."""

    planner: str
    case: int
    episodes: int
    success: float
    """Share of the lifts planned and confirmed by the replay."""
    planning_time_median_s: float
    planning_time_p95_s: float
    planning_cpu_median_s: float
    """Median CPU time of the process over the planning [s] (below the wall time when the cores are shared)."""
    path_length_median_m: float
    """Median hook path length of the successful lifts [m]."""
    joint_travel_median_rad: float
    """Median travel of slew, luff and fold summed [rad]."""
    extension_travel_median_m: float
    """Median travel of the four telescopes summed [m]."""
    min_clearance_m: float
    """Median over the successful lifts of each path's smallest clearance [m]."""
    min_clearance_least_m: float
    """The smallest clearance of any successful lift [m]."""
    duration_median_s: float
    """Median executed duration (time-parametrized rest to rest) [s]."""
    valid: bool
    """Whether the env's replay confirmed every lift the planner claimed."""
    invalid: int
    """Claimed lifts the replay refused (not counted as successes)."""
    touching: int
    """Successful lifts whose densely sampled path touches an obstacle (smallest clearance 0): contacts shallower
    than the env's swept check resolves (0.1 m), which that check, and so the replay, lets pass."""
    untimed: int = 0
    """Successful lifts the timing refused (no duration; their episodes' ``timing_error`` says why)."""

    def to_dict(self) -> dict[str, Any]:
        """The row as plain data, NaN as None (JSON null)."""
        return {k: (None if isinstance(v, float) and math.isnan(v) else v) for k, v in asdict(self).items()}


def measure(problem: LiftProblem, result: PlanResult, scenario: int) -> Episode:
    """Replay and measure one answer of :func:`plan` (module docstring)."""
    q = np.asarray(result.q_path, dtype=np.float64)
    code, index = problem.path_code(q)
    if not np.allclose(q[0], problem.q_start, rtol=0.0, atol=1e-9):
        replay, why = False, "the path does not start at the start configuration"
    elif code != VALID:
        replay, why = False, f"{'waypoint' if index == 0 else 'motion to waypoint'} {index}: {CODES[code]}"
    elif not problem.arrives(q):
        replay, why = False, "the last hook is not within the goal tolerance of the target"
    else:
        replay, why = True, "valid"
    nan = math.nan
    length = travel = extension = clearance = duration = nan
    timing = ""
    if result.success and replay:
        length = _hook_length(problem, q)
        travel = float(np.abs(np.diff(q[:, :3], axis=0)).sum())
        extension = float(np.abs(np.diff(q[:, 3:], axis=0)).sum())
        clearance = problem.clearance(q)
        try:
            duration = _duration(problem, q)
        except RobocraneError as exc:
            timing = str(exc)
    return Episode(result.planner, result.case, scenario, result.success, replay, why, result.planning_time_s,
                   result.planning_cpu_s, length, travel, extension, clearance, duration, result.reason, timing)


def benchmark(cases: Sequence[int], episodes: int, planners: Sequence[str], time_limit: float = 5.0,
              seed: int = 0, progress: Callable[[Episode], None] | None = None) -> tuple[list[BenchmarkRow],
                                                                                           list[Episode]]:
    """Every planner on the first ``episodes`` published lifts of every case.

    Args:
        cases: Case studies (1-4).
        episodes: Lifts per case (at most the file's 100).
        planners: Planner names (:data:`~robocrane.planning.plan.PLANNERS`).
        time_limit: Each planner's budget per lift [s] (:func:`~robocrane.planning.plan.plan`).
        seed: OMPL's seed, taken at the first OMPL plan of the process (:func:`~robocrane.planning.plan.plan`): a
            run is reproducible as a whole, from a fresh process.
        progress: Called with each measured episode.

    Returns:
        ``(rows, episodes)``: one row per (planner, case), in the order given, and every episode.

    Raises:
        InvalidInputError: For an unknown case or planner, no case or planner, episodes < 1 or more than the
            file holds, or a bad time limit or seed.
    """
    cases = [check_case(c) for c in cases]
    planners = [check_planner(p) for p in planners]
    if not cases or not planners:
        raise InvalidInputError("give at least one case and one planner")
    if isinstance(episodes, bool) or not isinstance(episodes, (int, np.integer)) or episodes < 1:
        raise InvalidInputError(f"episodes must be a positive integer, got {episodes!r}")
    check_time_limit(time_limit)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    rows, done = [], []
    for case in cases:
        lifts = benchmark_scenarios(case)
        if episodes > len(lifts):
            raise InvalidInputError(f"episodes must be at most {len(lifts)}, the lifts of case {case}'s scenario "
                                    f"file, got {episodes}")
        env = lift_env(case)
        for planner in planners:
            runs = []
            for i in range(int(episodes)):
                problem = LiftProblem(env.world, lifts.scenarios[i], env.dynamics.goal_tolerance)
                result = plan(case, lifts.scenarios[i], planner, time_limit, int(seed))
                runs.append(measure(problem, result, i))
                if progress is not None:
                    progress(runs[-1])
            rows.append(_row(planner, case, runs))
            done += runs
    return rows, done


def _row(planner: str, case: int, runs: list[Episode]) -> BenchmarkRow:
    ok = [r for r in runs if r.success]
    times = np.array([r.planning_time_s for r in runs])

    def median(values: list[float]) -> float:
        return float(np.median(values)) if values else math.nan

    invalid = sum(r.claimed and not r.replay_valid for r in runs)
    return BenchmarkRow(
        planner=planner, case=case, episodes=len(runs), success=len(ok) / len(runs),
        planning_time_median_s=float(np.median(times)), planning_time_p95_s=float(np.percentile(times, 95)),
        planning_cpu_median_s=float(np.median([r.planning_cpu_s for r in runs])),
        path_length_median_m=median([r.path_length_m for r in ok]),
        joint_travel_median_rad=median([r.joint_travel_rad for r in ok]),
        extension_travel_median_m=median([r.extension_travel_m for r in ok]),
        min_clearance_m=median([r.min_clearance_m for r in ok]),
        min_clearance_least_m=min((r.min_clearance_m for r in ok), default=math.nan),
        duration_median_s=median([r.duration_s for r in ok if not r.timing_error]), valid=invalid == 0,
        invalid=int(invalid), touching=sum(r.min_clearance_m == 0.0 for r in ok),
        untimed=sum(bool(r.timing_error) for r in ok))


def _hook_length(problem: LiftProblem, q: FloatArray) -> float:
    s = np.linspace(0.0, 1.0, HOOK_SAMPLES + 1)[1:, None]
    dense = [q[:1]] + [a + s * (b - a) for a, b in zip(q[:-1], q[1:], strict=True)]
    hooks = problem.hooks(np.concatenate(dense))
    return float(np.linalg.norm(np.diff(hooks, axis=0), axis=1).sum())


def _duration(problem: LiftProblem, q: FloatArray) -> float:
    """The executed duration [s]: the timing checked against the lift's obstacles (LiftProblem.time_parametrize)."""
    if len(q) < 2:
        return 0.0
    return float(problem.time_parametrize(q).duration)
