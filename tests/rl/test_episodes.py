"""EpisodeTracker, info_flag and autoreset_mode against hand-counted rollouts (issue 20).

Two scripted environments run side by side: env 0 has 3-step episodes paying 1, 2, 3 (return 6) and
ending in success; env 1 has 2-step episodes paying 10, 20 (return 30) cut by the time limit. The
expected episode counts, returns and lengths below are counted by hand from that script.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

from robocrane.errors import InvalidInputError
from robocrane.rl.episodes import EpisodeStats, EpisodeTracker, autoreset_mode, ending_flag, info_flag


def scripted_pair(make_scripted_env, mode: AutoresetMode) -> SyncVectorEnv:
    return SyncVectorEnv([functools.partial(make_scripted_env, 0, 3, 1.0, "success"),
                          functools.partial(make_scripted_env, 1, 2, 10.0, "timeout")], autoreset_mode=mode)


def roll(envs: SyncVectorEnv, tracker: EpisodeTracker, steps: int) -> None:
    """Step as the trainer does: in NEXT_STEP mode the step after an episode's end is not a transition."""
    mode = autoreset_mode(envs)
    envs.reset(seed=0)
    prev_done = np.zeros(envs.num_envs, dtype=bool)
    for _ in range(steps):
        _, reward, terminated, truncated, info = envs.step(np.zeros((envs.num_envs, 3), dtype=np.float32))
        valid = ~prev_done if mode is AutoresetMode.NEXT_STEP else np.ones(envs.num_envs, dtype=bool)
        done = np.logical_or(terminated, truncated)
        tracker.step(reward, done, valid, info)
        prev_done = done


def test_next_step_autoreset_counts_only_real_transitions(make_scripted_env):
    # 8 vector steps. Env 0: episode at steps 1-3, autoreset at 4, episode at 5-7, autoreset at 8 -> 2
    # episodes of 3 steps. Env 1: 1-2, reset 3, 4-5, reset 6, 7-8 -> 3 episodes of 2 steps.
    tracker = EpisodeTracker(2)
    roll(scripted_pair(make_scripted_env, AutoresetMode.NEXT_STEP), tracker, 8)
    stats = tracker.pop()
    assert stats.count == 5
    assert stats.mean_length == pytest.approx((3 + 3 + 2 + 2 + 2) / 5)  # 2.4; 2.8 if resets counted
    assert stats.mean_return == pytest.approx((6 + 6 + 30 + 30 + 30) / 5)
    assert stats.success == pytest.approx(2 / 5)


def test_same_step_autoreset_counts_every_step(make_scripted_env):
    # 8 vector steps, no reset steps. Env 0: 1-3, 4-6 (7-8 still running); env 1: 1-2, 3-4, 5-6, 7-8.
    tracker = EpisodeTracker(2)
    roll(scripted_pair(make_scripted_env, AutoresetMode.SAME_STEP), tracker, 8)
    stats = tracker.pop()
    assert stats.count == 6
    assert stats.mean_length == pytest.approx((3 * 2 + 2 * 4) / 6)
    assert stats.mean_return == pytest.approx((6 * 2 + 30 * 4) / 6)
    assert stats.success == pytest.approx(2 / 6)
    # The unfinished episode of env 0 (steps 7-8, paying 1 + 2) is kept for the next pop.
    assert tracker.returns.tolist() == [3.0, 0.0] and tracker.lengths.tolist() == [2, 0]


def test_an_episode_across_pops_keeps_its_length_and_return(make_scripted_env):
    envs = scripted_pair(make_scripted_env, AutoresetMode.SAME_STEP)
    tracker = EpisodeTracker(2)
    roll(envs, tracker, 2)  # env 1 ends its first episode; env 0 is 2 steps into its first
    assert tracker.pop() == EpisodeStats(1, 30.0, 2.0, 0.0)
    _, reward, terminated, truncated, info = envs.step(np.zeros((2, 3), dtype=np.float32))
    tracker.step(reward, np.logical_or(terminated, truncated), np.ones(2, dtype=bool), info)
    assert tracker.pop() == EpisodeStats(1, 6.0, 3.0, 1.0)


def test_masked_transitions_add_neither_reward_nor_length():
    tracker = EpisodeTracker(2)
    tracker.step([1.0, 5.0], [False, True], [True, True], {})
    tracker.step([99.0, 99.0], [False, False], [True, False], {})  # env 1: the autoreset step
    tracker.step([1.0, 2.0], [True, True], [True, True], {"is_success": np.array([True, True]),
                                                          "_is_success": np.array([True, False])})
    stats = tracker.pop()
    assert stats.count == 3
    assert stats.mean_return == pytest.approx((5.0 + 101.0 + 2.0) / 3)
    assert stats.mean_length == pytest.approx((1 + 3 + 1) / 3)
    assert stats.success == pytest.approx(1 / 3)  # env 1's flag is masked out by "_is_success"


def test_pop_without_episodes_gives_nan_and_empties():
    tracker = EpisodeTracker(3)
    tracker.step([1.0, 1.0, 1.0], [True, False, False], [True, True, True], {})
    assert tracker.pop().count == 1
    empty = tracker.pop()
    assert empty.count == 0 and all(math.isnan(v) for v in (empty.mean_return, empty.mean_length, empty.success))


def test_a_wrong_reward_count_is_refused():
    with pytest.raises(InvalidInputError, match=r"expected 2 rewards, got shape \(3,\)"):
        EpisodeTracker(2).step([1.0, 2.0, 3.0], [False] * 3, [True] * 3, {})


def test_info_flag_reads_values_under_their_mask():
    info = {"is_success": np.array([True, True, False]), "_is_success": np.array([True, False, True])}
    assert info_flag(info, "is_success", 3).tolist() == [True, False, False]
    assert info_flag({"is_success": np.array([1, 0])}, "is_success", 2).tolist() == [True, False]
    assert info_flag({}, "collision", 2).tolist() == [False, False]


def test_autoreset_mode_defaults_to_next_step_and_refuses_disabled(make_scripted_env):
    factory = [functools.partial(make_scripted_env)]
    assert autoreset_mode(SyncVectorEnv(factory)) is AutoresetMode.NEXT_STEP
    assert autoreset_mode(SyncVectorEnv(factory, autoreset_mode=AutoresetMode.SAME_STEP)) is AutoresetMode.SAME_STEP
    with pytest.raises(InvalidInputError, match="autoreset disabled; use NEXT_STEP or SAME_STEP"):
        autoreset_mode(SyncVectorEnv(factory, autoreset_mode=AutoresetMode.DISABLED))


def test_ending_flag_reads_final_info_where_a_same_step_reset_replaced_the_info(make_scripted_env):
    # Issue 20: under SAME_STEP autoreset, info["is_success"] of an env that just finished is its reset's
    # (False); the ending step's flag is in info["final_info"]. Env 0 succeeds at step 2, env 1 runs on.
    envs = SyncVectorEnv([functools.partial(make_scripted_env, 0, 2), functools.partial(make_scripted_env, 1, 3)],
                         autoreset_mode=AutoresetMode.SAME_STEP)
    envs.reset(seed=0)
    envs.step(np.zeros((2, 3), dtype=np.float32))
    *_, info = envs.step(np.zeros((2, 3), dtype=np.float32))
    assert info_flag(info, "is_success", 2).tolist() == [False, False]
    assert ending_flag(info, "is_success", 2).tolist() == [True, False]
    plain = {"is_success": np.array([True, False])}
    assert ending_flag(plain, "is_success", 2).tolist() == [True, False]  # no final_info: info itself
    mixed = {"is_success": np.array([False, True]), "final_info": {"is_success": np.array([True, False])},
             "_final_info": np.array([True, False])}
    assert ending_flag(mixed, "is_success", 2).tolist() == [True, True]


def test_integer_dones_and_valid_flags_are_flags_not_indices():
    tracker = EpisodeTracker(3)
    tracker.step([1.0, 2.0, 3.0], [0, 0, 1], [1, 1, 1], {})
    assert tracker.pop() == EpisodeStats(1, 3.0, 1.0, 0.0)
    assert tracker.returns.tolist() == [1.0, 2.0, 0.0] and tracker.lengths.tolist() == [1, 1, 0]
    tracker.step([1.0, 1.0, 1.0], [1, 0, 0], [1, 0, 1], {})
    assert tracker.pop() == EpisodeStats(1, 2.0, 2.0, 0.0)
    assert tracker.returns.tolist() == [0.0, 2.0, 1.0] and tracker.lengths.tolist() == [0, 1, 1]
