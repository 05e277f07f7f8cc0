"""rl/lift.py: one lift with the shipped policy and with scripted actors, checked against the env's rules.

The env's documented rules (docs/env.md) are the reference: arrival within 0.5 m of the target ends the
episode with success, 200 steps without an end are a timeout, every step's q is within the crane's limits.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest

pytest.importorskip("torch")

import robocrane  # noqa: E402
from robocrane.rl.lift import LiftTrajectory, run_lift  # noqa: E402
from robocrane.rl.shipped import shipped_policy  # noqa: E402


class Still:
    """Commands no motion: the hook never arrives."""

    def act(self, obs: Any, deterministic: bool = True) -> np.ndarray:
        return np.zeros(3, dtype=np.float32)


@pytest.fixture(scope="module")
def lift() -> LiftTrajectory:
    return run_lift(shipped_policy(1), case=1, seed=5)


def test_a_shipped_lift_ends_by_the_env_rules(lift):
    assert (lift.case, lift.seed) == (1, 5) and len(lift.q_start) == 7 and len(lift.start) == len(lift.target) == 3
    assert 1 <= len(lift.steps) <= 200
    assert lift.success is (lift.outcome == "success")
    if lift.success:
        assert math.dist(lift.steps[-1]["hook"], lift.target) <= 0.5
        assert all(math.dist(step["hook"], lift.target) > 0.5 for step in lift.steps[:-1])
    limits = robocrane.copma510().limits
    for step in lift.steps:
        assert limits.contains(step["q"], tol=1e-9)
        assert len(step["action_m"]) == 3 and all(abs(a) <= 1.0 for a in step["action_m"])  # step size 1 m
        assert math.isfinite(step["reward"]) and math.isfinite(step["clearance"])


def test_the_same_seed_gives_the_same_lift(lift):
    assert run_lift(shipped_policy(1), case=1, seed=5).to_dict() == lift.to_dict()


def test_to_dict_is_json_and_complete(lift):
    data = json.loads(json.dumps(lift.to_dict()))
    assert list(data) == ["case", "seed", "setup", "start", "target", "q_start", "success", "outcome", "steps"]
    assert data["steps"] == lift.steps and data["setup"] == lift.setup


def test_a_still_policy_times_out_after_200_steps_and_draws(tmp_path):
    image = tmp_path / "lift.png"
    still = run_lift(Still(), case=1, seed=5, image=image)  # type: ignore[arg-type]
    assert (still.outcome, still.success, len(still.steps)) == ("timeout", False, 200)
    assert all(step["action_m"] == [0.0, 0.0, 0.0] for step in still.steps)
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
