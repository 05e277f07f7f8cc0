"""A lift's record and motion: the drawn hook follows the environment's hook; bad arguments are one clear error."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("meshcat")
pytest.importorskip("gymnasium")

from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.viewer import JointTrajectory, record_lift  # noqa: E402
from robocrane.viewer.lift import resample  # noqa: E402
from robocrane.viewer.scene import motion  # noqa: E402


@pytest.fixture(scope="module")
def lift():
    return record_lift(2, 3)


def test_drawn_hook_follows_the_environment(lift) -> None:
    assert lift.outcome == "success" and lift.source == "scripted"
    m = motion(lift.crane, lift.q, lift.setup.base.crane2site(), lift.rope_length, lift.site.container_size)
    hook = m.poses[:, m.names.index("rigging/hook"), :3, 3]
    np.testing.assert_allclose(hook, lift.hook, atol=1e-6)  # the env's own stepping, through FK and the setup pose
    np.testing.assert_allclose(hook[0], lift.scenario.start, atol=1e-6)
    assert np.linalg.norm(hook[-1] - np.asarray(lift.scenario.target)) <= 0.5  # the goal tolerance
    load = m.poses[:, m.names.index("rigging/load"), :3, 3]
    np.testing.assert_allclose(load, hook - [0.0, 0.0, lift.site.container_size[2] / 2], atol=1e-12)
    np.testing.assert_allclose(np.diff(lift.t), 0.5)


def test_same_seed_same_lift_and_callable_policy(lift) -> None:
    again = record_lift(2, 3, policy=lambda obs: np.zeros(3, dtype=np.float32))
    assert again.scenario == lift.scenario and again.outcome == "timeout" and again.source == "callable"
    np.testing.assert_allclose(again.q, np.broadcast_to(lift.q[0], again.q.shape))  # never moved


def test_trajectory_replaces_the_policy(crane) -> None:
    q = np.array([crane.home, crane.home + [0.2, 0.1, 0.1, 0.5, 0.0, 0.0, 0.0]])
    record = record_lift(1, 0, trajectory=JointTrajectory(np.array([2.0, 3.0]), q))
    assert record.outcome == "trajectory" and record.hook is None and record.t.tolist() == [0.0, 1.0]


def test_resample_keeps_the_instants_and_interpolates_joints() -> None:
    t, q = resample([0.0, 0.25, 1.0], [[0.0] * 7, [1.0] * 7, [4.0] * 7], fps=4.0)
    assert t.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    np.testing.assert_allclose(q[:, 0], [0.0, 1.0, 2.0, 3.0, 4.0])


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"case": 0, "seed": 0}, "unknown case 0: the cases are 1, 2, 3, 4"),
    ({"case": "2", "seed": 0}, "unknown case '2': the cases are 1, 2, 3, 4"),
    ({"case": 1, "seed": -1}, "seed must be a non-negative int, got -1"),
    ({"case": 1, "seed": 0, "policy": 42}, "policy must be 'scripted', 'shipped', a policy file, an object with "
                                           "act(obs) or a callable obs -> action, got 42"),
    ({"case": 1, "seed": 0, "trajectory": 3}, "trajectory must be a JointTrajectory or a CSV file path, got 3"),
])
def test_bad_arguments(kwargs, message) -> None:
    with pytest.raises(InvalidInputError) as err:
        record_lift(**kwargs)
    assert str(err.value) == message
