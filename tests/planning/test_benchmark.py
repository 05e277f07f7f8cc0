"""The benchmark: the replay refuses what the env would refuse, and the rows' schema."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.errors import InvalidInputError, RobocraneError
from robocrane.planning import PlanResult, benchmark, benchmark_scenarios, measure
from robocrane.planning.plan import lift_env
from robocrane.planning.problem import LiftProblem

pytest.importorskip("torch")

#: The row schema of ``robocrane benchmark --json`` (issue 16), name -> type(s); None is allowed where no lift
#: succeeded.
ROW = {"planner": str, "case": int, "episodes": int, "success": float, "planning_time_median_s": float,
       "planning_time_p95_s": float, "path_length_median_m": (float, type(None)),
       "min_clearance_m": (float, type(None)), "duration_median_s": (float, type(None)), "valid": bool}


def check_rows(data: dict) -> None:
    """Raise AssertionError unless ``data`` is ``{"rows": [row, ...]}`` with every key of :data:`ROW`."""
    assert set(data) == {"rows"} and isinstance(data["rows"], list) and data["rows"]
    for row in data["rows"]:
        for key, kind in ROW.items():
            assert key in row, key
            assert isinstance(row[key], kind) and not (kind is int and isinstance(row[key], bool)), (key, row[key])
        assert 0.0 <= row["success"] <= 1.0 and row["episodes"] >= 1
        assert row["planning_time_p95_s"] >= row["planning_time_median_s"] > 0.0


def _result(q: np.ndarray, problem: LiftProblem) -> PlanResult:
    return PlanResult("scripted", 2, True, q, problem.hooks(q), 0.01, "claimed")


def test_the_replay_refuses_a_claimed_path_through_the_wall(walled) -> None:  # noqa: ANN001
    from robocrane.env.scenarios import Scenario
    from tests.planning.conftest import site_hook

    w = walled.world
    h0, h1 = site_hook(w, 0, walled.q0), site_hook(w, 0, walled.q1)
    scenario = Scenario(w.setup_ids[0], tuple(h0), tuple(h1), ((-900.0, -900.0, 0.25), (-950.0, -900.0, 0.25)))
    problem = LiftProblem(w, scenario, 0.5)
    problem.q_start = walled.q0.copy()  # the crane starts at q0 (the env would start it in its roomiest pose)
    through = np.stack([walled.q0, walled.q1])  # straight through the wall, both ends valid, the end on the target
    assert problem.arrives(through)
    episode = measure(problem, _result(through, problem), 0)
    assert episode.claimed and not episode.replay_valid and not episode.success
    assert episode.replay_reason == "motion to waypoint 1: a contact of the container or a boom"
    assert math.isnan(episode.path_length_m)


def test_the_replay_refuses_a_wrong_start_and_a_missed_target() -> None:
    env, lifts = lift_env(1), benchmark_scenarios(1)
    problem = LiftProblem(env.world, lifts.scenarios[0], 0.5)
    goal = problem.goals()[0]
    moved = problem.q_start.copy()
    moved[0] += 1e-3
    assert measure(problem, _result(np.stack([moved, goal]), problem), 0).replay_reason == \
        "the path does not start at the start configuration"
    assert measure(problem, _result(problem.q_start[None], problem), 0).replay_reason == \
        "the last hook is not within the goal tolerance of the target"


def test_a_path_the_timing_refuses_is_counted_and_the_run_goes_on(monkeypatch: pytest.MonkeyPatch) -> None:
    # The timing's own failure cannot be produced by a valid path any more (tests/motion/test_trajectory.py), so it
    # is injected: the benchmark must keep the lift, without a duration, and go on.
    def refuse(self: LiftProblem, path_q: np.ndarray, **options: object) -> None:
        raise RobocraneError("toppra found no timing for the straight motion to waypoint 1 (FailUncontrollable)")

    monkeypatch.setattr(LiftProblem, "time_parametrize", refuse)
    rows, episodes = benchmark([1], 2, ["scripted"], time_limit=5.0)
    assert [e.success for e in episodes] == [True, True] and all(math.isnan(e.duration_s) for e in episodes)
    assert all(e.timing_error.startswith("toppra found no timing") for e in episodes)
    assert rows[0].untimed == 2 and rows[0].success == 1.0 and math.isnan(rows[0].duration_median_s)
    assert rows[0].to_dict()["duration_median_s"] is None


def test_rows_follow_the_schema_and_count_the_replays() -> None:
    rows, episodes = benchmark([1, 4], 2, ["scripted", "ppo-i"], time_limit=5.0)
    assert [(r.planner, r.case) for r in rows] == [("scripted", 1), ("ppo-i", 1), ("scripted", 4), ("ppo-i", 4)]
    check_rows({"rows": [r.to_dict() for r in rows]})
    assert len(episodes) == 8
    for r in rows:
        mine = [e for e in episodes if (e.planner, e.case) == (r.planner, r.case)]
        assert r.success == sum(e.success for e in mine) / 2
        assert r.invalid == sum(e.claimed and not e.replay_valid for e in mine) and r.valid == (r.invalid == 0)
        assert r.touching == sum(e.success and e.min_clearance_m == 0.0 for e in mine)
        ok = [e for e in mine if e.success]
        if ok:  # medians of the successful lifts; a path is never shorter than the straight line
            assert r.path_length_median_m == pytest.approx(float(np.median([e.path_length_m for e in ok])))
            assert all(e.path_length_m >= np.linalg.norm(np.subtract(lifts_target(e), lifts_start(e))) - 0.5
                       for e in ok)
            assert all(e.duration_s > 0.0 and e.min_clearance_m > 0.0 for e in ok)


def lifts_start(e) -> tuple:  # noqa: ANN001
    return benchmark_scenarios(e.case).scenarios[e.scenario].start


def lifts_target(e) -> tuple:  # noqa: ANN001
    return benchmark_scenarios(e.case).scenarios[e.scenario].target


@pytest.mark.parametrize(("args", "message"), [
    (([], 1, ["scripted"]), "give at least one case and one planner"),
    (([1], 0, ["scripted"]), "episodes must be a positive integer, got 0"),
    (([1], 101, ["scripted"]), "episodes must be at most 100, the lifts of case 1's scenario file, got 101"),
    (([0], 1, ["scripted"]), "unknown case 0; the cases are 1, 2, 3, 4"),
    (([1], 1, ["dijkstra"]), "unknown planner 'dijkstra'; the planners are ppo-i, scripted, rrtconnect, rrtstar, "
                             "bitstar"),
])
def test_bad_input_is_one_clear_error(args: tuple, message: str) -> None:
    with pytest.raises(InvalidInputError) as err:
        benchmark(*args)
    assert str(err.value) == message
