"""The setup curriculum: failure-weighted setups, counted from real episode ends of the lifting vector env."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from robocrane.env import make_vec  # noqa: E402
from robocrane.errors import InvalidInputError  # noqa: E402
from robocrane.rl.curriculum import SetupCurriculum  # noqa: E402


def _info(setups: list[int], success: list[bool]) -> dict[str, np.ndarray]:
    n = len(setups)
    return {"setup": np.array(setups), "_setup": np.ones(n, bool), "is_success": np.array(success),
            "_is_success": np.ones(n, bool)}


def test_weights_are_the_floor_plus_each_setups_failure_rate_and_the_pool_follows_them():
    envs = make_vec(1, 4, seed=0, pool_size=256)
    ids = list(envs.world.setup_ids)
    cur = SetupCurriculum(envs, seed=0, floor=0.1, decay=0.5)
    np.testing.assert_allclose(cur.weights(), np.full(len(ids), 1.1))  # nothing seen: every setup failing
    done, valid = np.ones(4, bool), np.array([True, True, True, False])  # the last one is a reset step
    cur.record(done, valid, _info([ids[0], ids[0], ids[1], ids[2]], [True, False, True, False]))
    cur.update()
    want = np.full(len(ids), 1.1)
    want[0], want[1] = 0.1 + 0.5, 0.1 + 0.0  # setup 0: 1 of 2 failed; setup 1: 0 of 1; setup 2's end was invalid
    np.testing.assert_allclose(cur.weights(), want)
    cur.record(done, valid, _info([ids[1], ids[1], ids[1], ids[1]], [False, False, False, True]))
    cur.update()  # counts halve, then add: setup 1 has 0.5 + 3 ends, 0.5 wins
    assert cur.weights()[1] == pytest.approx(0.1 + 1 - 0.5 / 3.5)
    # the redrawn pool keeps its size and draws setups in proportion to their weights (a large redraw)
    base = cur.base
    counts = np.zeros(len(ids))
    for _ in range(20):
        cur.update()  # nothing new: the counts decay, the weights' ratios stay
        counts += np.bincount(envs.pool.setup_row, minlength=len(ids))
    assert len(envs.pool) == len(base)
    share = counts / counts.sum()
    expected = cur.weights() * (np.bincount(base.setup_row, minlength=len(ids)) > 0)
    np.testing.assert_allclose(share, expected / expected.sum(), atol=0.01)


def test_the_curriculum_needs_the_lifting_env(make_scripted_env):
    from gymnasium.vector import SyncVectorEnv

    with pytest.raises(InvalidInputError, match="PPOConfig.curriculum needs the lifting env"):
        SetupCurriculum(SyncVectorEnv([lambda: make_scripted_env()]), seed=0)
