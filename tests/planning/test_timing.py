"""time_lift_in_site: an env lift timed and checked against the scenario it ran in."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from robocrane.errors import RobocraneError
from robocrane.planning import lift_problem, time_lift_in_site

pytest.importorskip("toppra")
pytest.importorskip("torch")  # robocrane.rl.lift's LiftTiming


@pytest.fixture(scope="module")
def scripted_lift():  # noqa: ANN201
    """The scripted planner's lift of case 2, seed 0, as a LiftTrajectory."""
    from robocrane.env import CraneLiftEnv, ScriptedPlanner
    from robocrane.rl.lift import LiftTrajectory

    env = CraneLiftEnv(case=2)
    planner = ScriptedPlanner(env)
    obs, info = env.reset(seed=0)
    lift = LiftTrajectory(2, 0, int(info["setup"]), list(env.hook), list(env.target), info["q"].tolist())
    while True:
        obs, _, terminated, truncated, info = env.step(planner(obs))
        lift.steps.append({"q": info["q"].tolist()})
        if terminated or truncated:
            break
    lift.success = bool(info["is_success"])
    return lift


def test_the_lift_is_timed_in_its_own_scenario(scripted_lift) -> None:  # noqa: ANN001
    problem = lift_problem(2, 0)
    np.testing.assert_allclose(problem.start, scripted_lift.start, atol=1e-12)
    timing, traj = time_lift_in_site(scripted_lift)
    assert traj is not None and traj.refused.size == 0
    expected = problem.time_parametrize(scripted_lift.path_q())
    np.testing.assert_array_equal(timing.q, expected.q)
    np.testing.assert_array_equal(timing.t, expected.t)
    assert timing.duration_s == pytest.approx(expected.duration)
    assert problem.motion_failures(timing.q).size == 0
    assert 0.0 < timing.max_utilization <= 1.0 and 0.0 < timing.max_swing_deg < 90.0
    crane = problem.world.crane
    np.testing.assert_allclose(timing.q[[0, -1]], scripted_lift.path_q()[[0, -1]], atol=1e-12)
    assert np.all(np.abs(timing.qd) <= crane.velocity_limits * (1 + 1e-9))
    assert timing.duration_s > 0 and np.all(np.diff(timing.t) > 0)
    assert list(timing.to_dict()) == ["duration_s", "max_swing_deg", "max_utilization", "trajectory"]


def test_a_lift_of_another_scenario_is_refused(scripted_lift) -> None:  # noqa: ANN001
    other = dataclasses.replace(scripted_lift, seed=1)
    with pytest.raises(RobocraneError, match="case 2, seed 1: the scenario drawn again starts at"):
        time_lift_in_site(other)


def test_a_lift_that_never_moved_is_one_sample(scripted_lift) -> None:  # noqa: ANN001
    still = dataclasses.replace(scripted_lift, steps=[])
    timing, traj = time_lift_in_site(still)
    assert traj is None and timing.t.tolist() == [0.0] and timing.q.shape == (1, 7)
