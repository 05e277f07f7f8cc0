"""The published scenario files: their format, their content (the benchmark pool) and malformed files."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.planning.scenarios import FORMAT, benchmark_scenarios, read_scenarios, scenario_file


def test_each_case_publishes_100_lifts_of_the_held_out_pool() -> None:
    from robocrane.env import CraneLiftEnv
    from robocrane.planning.scenarios import BENCHMARK_POOL_SEED

    for case in (1, 2, 3, 4):
        lifts = benchmark_scenarios(case)
        assert lifts.case == case and len(lifts) == 100
        data = json.loads(scenario_file(case).read_text())
        assert data["format"] == FORMAT and data["version"] == 1 and data["goal_tolerance_m"] == 0.5
        pool = CraneLiftEnv(case=case, pool_seed=BENCHMARK_POOL_SEED).pool.take(np.arange(100))
        np.testing.assert_array_equal(lifts.q_start, pool.q_start)
        np.testing.assert_array_equal([s.target for s in lifts.scenarios], pool.target)
        np.testing.assert_array_equal([s.start for s in lifts.scenarios], pool.start)
        np.testing.assert_array_equal([s.others for s in lifts.scenarios], pool.others)


def _write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "lifts.json"
    path.write_text(json.dumps(data))
    return path


def test_malformed_files_are_one_clear_error(tmp_path: Path) -> None:
    good = json.loads(scenario_file(2).read_text())
    path = _write(tmp_path, good)
    assert len(read_scenarios(path)) == 100
    cases = [
        ({**good, "format": "x"}, f"is not a scenario file: expected \"format\": \"{FORMAT}\" and \"version\": 1"),
        ({**good, "case": 7}, "\"case\" must be 1, 2, 3 or 4, got 7"),
        ({**good, "scenarios": []}, "\"scenarios\" must be a non-empty list"),
        ({**good, "scenarios": [{**good["scenarios"][0], "start": [1.0, 2.0]}]},
         "scenarios[0].start must be 3 finite numbers, got [1.0, 2.0]"),
        ({**good, "scenarios": [{**good["scenarios"][0], "q_start": [float("nan")] * 7}]},
         "scenarios[0].q_start must be 7 finite numbers"),
        ({**good, "scenarios": [{**good["scenarios"][0], "setup": "3"}]},
         "scenarios[0].setup must be a setup id (an integer), got '3'"),
    ]
    for data, message in cases:
        with pytest.raises(ModelFileError) as err:
            read_scenarios(_write(tmp_path, data))
        assert message in str(err.value)
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ModelFileError, match="is not JSON"):
        read_scenarios(tmp_path / "bad.json")
    with pytest.raises(ModelFileError, match="cannot read the scenario file"):
        read_scenarios(tmp_path / "missing.json")
    with pytest.raises(InvalidInputError, match="case must be one of 1, 2, 3, 4, got 0"):
        benchmark_scenarios(0)


def test_the_benchmark_lifts_are_in_none_of_the_rl_pools() -> None:
    from robocrane.rl.evaluation import pool_vec
    from robocrane.rl.pools import POOLS

    for case in (1, 2):
        lifts = {tuple(np.round(s.target, 9)) for s in benchmark_scenarios(case).scenarios}
        for name in POOLS:
            pool = pool_vec(case, 1, name).pool
            assert not lifts & {tuple(np.round(t, 9)) for t in pool.target}, (case, name)
