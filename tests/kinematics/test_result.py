"""Tests for robocrane/kinematics/result.py: read-only arrays, when they are copied, frozen results."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError
from robocrane.kinematics.result import IKBatchResult, IKBranch, IKResult, Reasons, read_only

Q = [0.1, -0.2, 0.3, 3.2, 0.0, 0.5, 0.0]


def owned_read_only(values: list[float]) -> np.ndarray:
    arr = np.array(values, dtype=np.float64)
    arr.setflags(write=False)
    return arr


def test_result_arrays_are_read_only_float64_copies() -> None:
    q = np.array(Q)
    target = np.array([1.0, 2.0, 3.0])
    res = IKResult(q, True, 0.0, "closed-form", target=target)
    assert res.q.dtype == np.float64 and res.target.dtype == np.float64
    assert not res.q.flags.writeable and not res.target.flags.writeable
    with pytest.raises(ValueError):
        res.q[0] = 1.0
    q[0] = 99.0  # the caller's array stays the caller's
    target[0] = 99.0
    assert res.q[0] == 0.1 and res.target[0] == 1.0
    assert q.flags.writeable  # and is not frozen behind the caller's back


def test_read_only_owned_float64_array_is_kept() -> None:
    arr = owned_read_only(Q)
    assert read_only(arr, "q") is arr
    assert IKResult(arr, True, 0.0, "m").q is arr


@pytest.mark.parametrize("make", [
    lambda: np.array(Q),                                    # writeable
    lambda: owned_read_only(Q + Q)[:7],                     # read-only but a view: its base could change
    lambda: owned_read_only(Q).astype(np.float32),          # another dtype
    lambda: Q,                                              # a list
    lambda: np.array(Q, dtype=np.int64),
])
def test_anything_else_is_copied(make) -> None:
    value = make()
    got = read_only(value, "q")
    assert got is not value
    assert got.dtype == np.float64 and not got.flags.writeable
    if isinstance(value, np.ndarray):
        assert not np.shares_memory(got, value)
    np.testing.assert_array_equal(got, np.asarray(value, dtype=np.float64))


def test_read_only_view_of_writeable_base_is_copied() -> None:
    base = np.array(Q)
    view = base[:]
    view.setflags(write=False)
    got = read_only(view, "q")
    base[0] = 42.0  # the view changes; the result must not
    assert got[0] == 0.1


def test_subclass_is_copied() -> None:
    class Sub(np.ndarray):
        pass

    arr = owned_read_only(Q).view(Sub)
    assert read_only(arr, "q") is not arr


def test_non_numeric_is_refused() -> None:
    with pytest.raises(InvalidInputError, match="IKResult q must be numeric"):
        IKResult(["a"] * 7, False, 1.0, "m")
    with pytest.raises(InvalidInputError, match="IKResult target must be numeric"):
        IKResult(Q, False, 1.0, "m", target=[object()])


def test_defaults_and_truth() -> None:
    res = IKResult(Q, False, 0.5, "m")
    np.testing.assert_array_equal(res.target, [0.0, 0.0, 0.0])
    assert (res.iterations, res.reason, res.method, res.position_error) == (0, "", "m", 0.5)
    assert not res and not bool(res)
    assert IKResult(Q, True, 0.0, "m")


def test_frozen_and_replace() -> None:
    res = IKResult(Q, False, 0.5, "m", iterations=3, reason="why", target=[1.0, 2.0, 3.0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.success = True  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.q = np.zeros(7)  # type: ignore[misc]
    new = dataclasses.replace(res, success=True, reason="")
    assert new.success and new.reason == "" and new.iterations == 3 and new.method == "m"
    np.testing.assert_array_equal(new.q, Q)
    np.testing.assert_array_equal(new.target, [1.0, 2.0, 3.0])
    assert not new.q.flags.writeable
    assert new.q is res.q  # read-only, owned: shared, not copied
    assert not res.success  # the original is untouched
    moved = dataclasses.replace(res, q=[0.0] * 7)
    assert not moved.q.flags.writeable and moved.q[0] == 0.0


def test_batch_len() -> None:
    batch = IKBatchResult(np.zeros((3, 7)), np.array([True, False, True]), np.zeros(3), ("", "no", ""), "m")
    assert len(batch) == 3
    assert len(IKBatchResult(np.zeros((0, 7)), np.zeros(0, dtype=bool), np.zeros(0), (), "m")) == 0
    with pytest.raises(dataclasses.FrozenInstanceError):
        batch.method = "x"  # type: ignore[misc]


@pytest.mark.parametrize(("reachable", "within", "success"), [
    (True, True, True), (True, False, False), (False, True, False), (False, False, False)])
def test_branch_success(reachable: bool, within: bool, success: bool) -> None:
    b = IKBranch(q=list(Q), side="front", slew_turns=0, knuckle="up", extension=3.7, reachable=reachable,
                 within_limits=within, position_error=0.0)
    assert b.success is success


def test_branch_q_read_only_copy() -> None:
    q = np.array(Q)
    b = IKBranch(q=q, side="front", slew_turns=0, knuckle="up", extension=3.7, reachable=True,
                 within_limits=True, position_error=0.0)
    assert b.q is not q and not b.q.flags.writeable and b.q.dtype == np.float64
    q[0] = 5.0
    assert b.q[0] == 0.1
    with pytest.raises(InvalidInputError, match="IKBranch q must be numeric"):
        IKBranch(q="abc", side="front", slew_turns=0, knuckle="up", extension=3.7, reachable=True,
                 within_limits=True, position_error=0.0)


def test_reasons_are_worded_once_when_first_read() -> None:
    calls = []

    def word() -> dict[int, str]:
        calls.append(1)
        return {1: "too far"}

    reasons = Reasons(3, word)
    assert len(reasons) == 3 and calls == []  # the length needs no wording
    assert reasons[1] == "too far" and reasons[0] == "" and calls == [1]
    assert list(reasons) == ["", "too far", ""] and reasons[1:] == ("too far", "") and calls == [1]
    assert reasons == ("", "too far", "") and reasons == ["", "too far", ""] and reasons != ("", "", "")
    assert reasons != "x" and Reasons(2) == ("", "")


def test_a_batch_reads_its_reasons_after_the_caller_changes_its_arrays() -> None:
    crane = robocrane.copma510()
    batch = crane.ik_batch([[30.0, 0.0, 5.0], [6.0, 2.0, 8.0]])
    single = crane.ik([30.0, 0.0, 5.0])
    if batch.q.flags.writeable:  # the words do not depend on later changes of the arrays
        batch.q[...] = 0.0
    assert batch.reasons == (single.reason, "")


def test_from_read_only_keeps_the_arrays_it_is_given() -> None:
    q, target = owned_read_only(Q), owned_read_only([1.0, 2.0, 3.0])
    res = IKResult.from_read_only(q, False, 0.5, "m", 3, "why", target)
    built = IKResult(q, False, 0.5, "m", iterations=3, reason="why", target=target)
    assert res.q is q and res.target is target
    assert [getattr(res, f.name) for f in dataclasses.fields(IKResult)] == \
        [getattr(built, f.name) for f in dataclasses.fields(IKResult)]
    assert repr(res) == repr(built) and not res
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.success = True  # type: ignore[misc]
