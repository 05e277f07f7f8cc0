"""JointLimits: the check names the joint, its value, the limit and by how much, in deg or m."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.dh import JointLimits
from robocrane.dh.limits import format_joint_value
from robocrane.errors import InvalidInputError, JointLimitError


@pytest.fixture
def limits() -> JointLimits:
    return JointLimits(lower=np.array([-math.pi / 2, 0.5]), upper=np.array([math.radians(10.0), 2.5]),
                       names=("luff", "tele"), kinds=("revolute", "prismatic"))


def test_within_limits_returns_float64(limits: JointLimits) -> None:
    out = limits.check([0, 1])
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, [0.0, 1.0])
    assert limits.size == 2


def test_revolute_violation_in_degrees(limits: JointLimits) -> None:
    with pytest.raises(JointLimitError) as err:
        limits.check([math.radians(25.0), 1.0])
    assert str(err.value) == "joint luff = 25 deg is above its upper limit 10 deg by 15 deg"
    assert err.value.joint == "luff"
    assert err.value.value == pytest.approx(math.radians(25.0))
    assert (err.value.lower, err.value.upper) == (-math.pi / 2, math.radians(10.0))


def test_prismatic_violation_in_metres(limits: JointLimits) -> None:
    with pytest.raises(JointLimitError) as err:
        limits.check([0.0, 0.2])
    assert str(err.value) == "joint tele = 0.2 m is below its lower limit 0.5 m by 0.3 m"
    assert isinstance(err.value, InvalidInputError)


def test_batch_names_the_configuration(limits: JointLimits) -> None:
    with pytest.raises(JointLimitError) as err:
        limits.check([[0.0, 1.0], [0.0, 1.0], [0.0, 3.0]])
    assert str(err.value) == "configuration 2: joint tele = 3 m is above its upper limit 2.5 m by 0.5 m"


def test_tolerance(limits: JointLimits) -> None:
    limits.check([0.0, 2.5 + 1e-10], tol=1e-9)
    with pytest.raises(JointLimitError):
        limits.check([0.0, 2.5 + 1e-8], tol=1e-9)


def test_contains_violations_clip(limits: JointLimits) -> None:
    q = np.array([[0.0, 1.0], [-2.0, 1.0], [0.0, 9.0]])
    np.testing.assert_array_equal(limits.contains(q), [True, False, False])
    assert limits.violations([-2.0, 9.0]) == [
        "joint luff = -114.6 deg is below its lower limit -90 deg by 24.59 deg",
        "joint tele = 9 m is above its upper limit 2.5 m by 6.5 m",
    ]
    np.testing.assert_array_equal(limits.clip(q), [[0.0, 1.0], [-math.pi / 2, 1.0], [0.0, 2.5]])


def test_bad_input(limits: JointLimits) -> None:
    with pytest.raises(InvalidInputError, match="q has 3 values but 2 are expected: luff, tele"):
        limits.check([0.0, 1.0, 2.0])
    with pytest.raises(InvalidInputError, match="non-finite"):
        limits.check([math.inf, 1.0])


def test_arrays_are_read_only(limits: JointLimits) -> None:
    with pytest.raises(ValueError):
        limits.lower[0] = 0.0


def test_format_joint_value() -> None:
    assert format_joint_value(math.pi, "revolute") == "180 deg"
    assert format_joint_value(0.125, "prismatic") == "0.125 m"
