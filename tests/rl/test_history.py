"""rl/history.py: the run record's JSON, steps to a success level, and the summaries' median."""

from __future__ import annotations

import json

import pytest

from robocrane.errors import ModelFileError
from robocrane.rl.history import format_steps, median_steps, read_run, steps_to_success, write_json

EVALS = [{"global_step": 10_000, "success": 0.5}, {"global_step": 20_000, "success": 0.97},
         {"global_step": 30_000, "success": 0.99}]


def test_steps_to_success_is_the_first_evaluation_at_or_above_the_threshold():
    assert steps_to_success(EVALS) == 20_000  # 0.97 counts: the threshold is inclusive
    assert steps_to_success(EVALS, 0.98) == 30_000
    assert steps_to_success(EVALS, 0.999) is None
    assert steps_to_success([]) is None


@pytest.mark.parametrize("values, median", [
    ([3, 1, 2], 2),
    ([4, 1, 3, 2], 2.5),
    ([None, 1, 2], 2),            # never reached counts as infinitely late
    ([None, None, 1], None),
    ([None, 1, 2, 3], 2.5),
    ([None, 1, 2, None], None),   # a middle value is never reached
    ([7], 7),
    ([], None),
])
def test_median_steps(values, median):
    assert median_steps(values) == median


def test_format_steps():
    assert format_steps(140_000) == "140k"
    assert format_steps(2_500) == "2k"  # rounds half to even, as Python's format does
    assert format_steps(None) == "not reached"


def test_write_json_then_read_run(tmp_path):
    write_json(tmp_path / "run.json", {"settings": {"case": 1}, "config": {}})
    write_json(tmp_path / "history.json", {"updates": [], "evals": EVALS})
    run = read_run(tmp_path)
    assert run["settings"] == {"case": 1} and run["evals"] == EVALS and run["path"] == str(tmp_path)
    assert not list(tmp_path.glob("*.tmp"))


def test_read_run_names_the_missing_or_malformed_file(tmp_path):
    with pytest.raises(ModelFileError, match=r"is not a training run folder \(no run.json\)"):
        read_run(tmp_path)
    (tmp_path / "run.json").write_text(json.dumps({}))
    (tmp_path / "history.json").write_text("{not json")
    with pytest.raises(ModelFileError, match="holds a malformed run file"):
        read_run(tmp_path)
