"""The IK's argument checks: targets, starts, tolerances; one clear error each."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.kinematics.arguments import (
    check_ik_tol,
    check_max_iter,
    check_target,
    start_configuration,
    start_configurations,
)


@pytest.mark.parametrize("target", [[1.0, 2.0, 3.0], (1, 2, 3), np.array([1.0, 2.0, 3.0]), np.array([1, 2, 3]),
                                    [np.float32(1.0), 2.0, 3.0]])
def test_targets_become_read_only_float_arrays(target: object) -> None:
    point = check_target(target)
    assert point.dtype == np.float64 and point.tolist() == [1.0, 2.0, 3.0] and not point.flags.writeable
    if isinstance(target, np.ndarray):
        assert target.flags.writeable  # the caller's array is not touched


@pytest.mark.parametrize(("target", "message"), [([1.0, math.inf, 2.0], "non-finite"), ([1.0, 2.0], "2 values"),
                                                 ([[1.0, 2.0, 3.0]] * 2, "one point"), ("abc", "numeric")])
def test_bad_targets(target: object, message: str) -> None:
    with pytest.raises(robocrane.InvalidInputError, match=message):
        check_target(target)


def test_starts_are_checked_against_the_limits(crane: robocrane.Crane) -> None:
    assert start_configuration(crane, None) is crane.home
    inside = crane.limits.upper + 0.5e-9  # rounding past a limit: clipped
    np.testing.assert_array_equal(start_configuration(crane, inside), crane.limits.upper)
    with pytest.raises(robocrane.JointLimitError, match="joint luff"):
        start_configuration(crane, [0.0, 1.0, 0.0, 3.2, 0.0, 0.0, 0.0])
    with pytest.raises(robocrane.JointLimitError, match="configuration 1: joint tele2"):
        start_configurations(crane, [crane.home, [0.0, -0.5, 0.5, 3.2, -1.0, 0.0, 0.0]], 2)
    with pytest.raises(robocrane.InvalidInputError, match=r"shape \(7,\) or \(3, 7\)"):
        start_configurations(crane, np.zeros((2, 7)), 3)
    shared = start_configurations(crane, crane.home, 5)
    assert shared.shape == (5, 7) and shared.strides[0] == 0  # a broadcast view, no copies


@pytest.mark.parametrize("tol", [0.0, -1.0, math.nan, math.inf, True, "1e-6"])
def test_bad_tolerances(tol: object) -> None:
    with pytest.raises(robocrane.InvalidInputError, match="tol must be a positive number"):
        check_ik_tol(tol)


@pytest.mark.parametrize("max_iter", [0, -3, 2.5, True])
def test_bad_iteration_limits(max_iter: object) -> None:
    with pytest.raises(robocrane.InvalidInputError, match="max_iter must be a positive integer"):
        check_max_iter(max_iter)
    assert check_max_iter(np.int64(7)) == 7


# -- the mutation run's survivors (docs/testing.md) -------------------------------------------------------------
def test_max_iter_of_one_is_accepted() -> None:
    assert check_max_iter(1) == 1
    assert check_max_iter(np.int64(1)) == 1
    for bad in (0, -1, True, 1.0):
        with pytest.raises(robocrane.InvalidInputError, match="max_iter must be a positive integer"):
            check_max_iter(bad)


@pytest.mark.parametrize("rows", [1, 2])
def test_starts_within_the_rounding_tolerance_are_accepted(crane: robocrane.Crane, rows: int) -> None:
    # LIMIT_TOL = 1e-9: a luff 0.5e-9 rad past its upper limit is rounding and accepted; 1e-6 is refused.
    q0 = crane.home.copy()
    q0[1] = crane.limits.upper[1] + 0.5e-9
    starts = q0 if rows == 1 else np.vstack([q0, q0])
    assert start_configurations(crane, starts, 2).shape == (2, 7)
    assert start_configuration(crane, q0).shape == (7,)
    q0[1] = crane.limits.upper[1] + 1e-6
    starts = q0 if rows == 1 else np.vstack([q0, q0])
    with pytest.raises(robocrane.InvalidInputError):
        start_configurations(crane, starts, 2)
