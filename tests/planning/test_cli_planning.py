"""``robocrane benchmark``: the JSON against the issue's schema, the table, and bad input as one line, exit 2."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from robocrane.cli import cli
from tests.planning.test_benchmark import check_rows

pytest.importorskip("torch")


def _run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(cli, ["benchmark", *args], prog_name="robocrane")
    return result.exit_code, result.stdout, result.stderr


def test_json_rows_follow_the_schema() -> None:
    pytest.importorskip("ompl")
    code, out, err = _run("--cases", "1", "3", "--episodes", "1", "--planners", "scripted,rrtconnect",
                          "--time-limit", "0.5", "--json")
    assert code == 0, err
    data = json.loads(out)
    check_rows(data)
    assert [(r["planner"], r["case"]) for r in data["rows"]] == [("scripted", 1), ("rrtconnect", 1),
                                                                  ("scripted", 3), ("rrtconnect", 3)]
    assert all(r["episodes"] == 1 for r in data["rows"])


def test_the_table_names_every_row() -> None:
    code, out, err = _run("--cases", "2", "--episodes", "1", "--planners", "scripted")
    assert code == 0, err
    assert out.splitlines()[0].startswith("Lift planning: 1 lifts per case, time limit 5 s (t50, t95: median and ")
    assert out.splitlines()[-2] == "Claimed lifts the env's replay refused (not counted as successes): none"
    assert out.splitlines()[-1].startswith("Successful lifts touching an obstacle between the swept check's samples")
    assert any(line.split()[:3] == ["scripted", "2", "1.00"] for line in out.splitlines())


def test_the_table_names_the_lifts_the_timing_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    # injected, as in tests/planning/test_benchmark.py: no valid path makes the timing fail any more
    from robocrane.errors import RobocraneError
    from robocrane.planning.problem import LiftProblem

    def refuse(self: LiftProblem, path_q: object, **options: object) -> None:
        raise RobocraneError("toppra found no timing for the straight motion to waypoint 1 (FailUncontrollable)")

    monkeypatch.setattr(LiftProblem, "time_parametrize", refuse)
    code, out, err = _run("--cases", "2", "--episodes", "1", "--planners", "scripted")
    assert code == 0, err
    assert out.splitlines()[-1] == "Successful lifts the timing refused (no duration): scripted case 2: 1"
    assert any(line.split()[:3] == ["scripted", "2", "1.00"] for line in out.splitlines())


@pytest.mark.parametrize(("args", "message"), [
    (["--planners", "ppo-i,astar"],
     "Error: unknown planner 'astar'; the planners are ppo-i, scripted, rrtconnect, rrtstar, bitstar"),
    (["--time-limit", "-1"], "Error: time_limit must be a positive finite number of seconds, got -1.0"),
    (["--time-limit", "nan"], "Error: time_limit must be a positive finite number of seconds, got nan"),
    (["--time-limit", "0"], "Error: time_limit must be a positive finite number of seconds, got 0.0"),
    (["--cases", "5"], "Error: unknown case 5; the cases are 1, 2, 3, 4"),
    (["--cases", "1", "0"], "Error: unknown case 0; the cases are 1, 2, 3, 4"),
    (["--cases", "x"], "Error: Invalid value for '--cases': 'x' is not a valid integer. "
                       "(see 'robocrane benchmark --help')"),
    (["--episodes", "0"], "Error: Invalid value for '--episodes': 0 is not in the range x>=1. "
                          "(see 'robocrane benchmark --help')"),
    (["--episodes", "101"], "Error: episodes must be at most 100, the lifts of case 1's scenario file, got 101"),
    (["3"], "Error: unexpected argument(s) 3: give cases as --cases N [N ...]"),
    (["--planners", " , "], "Error: --planners must name at least one planner, got ' , '"),
])
def test_bad_input_is_one_line_and_exit_2(args: list[str], message: str) -> None:
    code, out, err = _run(*args)
    assert code == 2
    assert out == "" and err.splitlines() == [message]
