"""DHLink: one Craig row, validated on construction."""

from __future__ import annotations

import math

import pytest

from robocrane.dh import DHLink
from robocrane.errors import InvalidInputError


def test_defaults_and_units() -> None:
    link = DHLink(0, 1, 0, 2)
    assert (link.alpha, link.a, link.theta, link.d) == (0.0, 1.0, 0.0, 2.0)
    assert isinstance(link.a, float)
    assert link.joint == "revolute" and link.is_movable and link.unit == "rad"
    assert (link.lower, link.upper) == (-math.inf, math.inf)
    assert DHLink(0, 0, 0, 0, "prismatic").unit == "m"
    fixed = DHLink(0, 0, 0, 0, "fixed")
    assert not fixed.is_movable and fixed.unit == ""


def test_unknown_joint_kind() -> None:
    with pytest.raises(InvalidInputError) as err:
        DHLink(0, 0, 0, 0, "spherical")  # type: ignore[arg-type]
    assert str(err.value) == "joint must be one of revolute, prismatic, fixed, got 'spherical'"


@pytest.mark.parametrize("bad", [math.nan, math.inf, "1.0", None])
def test_non_finite_parameters(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="DH parameter a of link boom must be finite"):
        DHLink(0.0, bad, 0.0, 0.0, name="boom")  # type: ignore[arg-type]


def test_limits_order() -> None:
    with pytest.raises(InvalidInputError) as err:
        DHLink(0, 0, 0, 0, "prismatic", 2.0, 1.0, name="tele")
    assert str(err.value) == "joint tele has limits [2.0, 1.0]: lower must not exceed upper"
    with pytest.raises(InvalidInputError):
        DHLink(0, 0, 0, 0, "revolute", math.nan, 1.0)


def test_frozen() -> None:
    link = DHLink(0, 0, 0, 0)
    with pytest.raises(AttributeError):
        link.a = 3.0  # type: ignore[misc]
