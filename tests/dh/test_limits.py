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


# -- the one limit rule at its boundaries (issue 20) -----------------------------------------------
#: Joints of every kind with both kinds of lower limit (negative and zero): (name, kind, lower, upper).
BOUNDARY_JOINTS = (
    ("luff", "revolute", -math.pi / 2, math.radians(10.0)),
    ("tele", "prismatic", 0.5, 2.5),
    ("tele0", "prismatic", 0.0, 2.9),
    ("fold", "revolute", 0.0, math.radians(162.0)),
)


@pytest.fixture
def boundary_limits() -> JointLimits:
    return JointLimits(lower=np.array([j[2] for j in BOUNDARY_JOINTS]), upper=np.array([j[3] for j in BOUNDARY_JOINTS]),
                       names=tuple(j[0] for j in BOUNDARY_JOINTS), kinds=tuple(j[1] for j in BOUNDARY_JOINTS))


def _middle() -> np.ndarray:
    return np.array([(j[2] + j[3]) / 2 for j in BOUNDARY_JOINTS])


def _boundary_cases(tol: float) -> list[tuple[int, str, float, bool]]:
    """(joint, side, value, within) around both limits of every joint, for the rule lower - tol <= v <= upper + tol."""
    cases = []
    for i, (_, _, lo, hi) in enumerate(BOUNDARY_JOINTS):
        for side, limit, out in (("lower", lo, -math.inf), ("upper", hi, math.inf)):
            edge = limit - tol if side == "lower" else limit + tol
            cases += [
                (i, side, float(np.nextafter(limit, -out)), True),   # just inside the limit
                (i, side, limit, True),                              # exactly at the limit
                (i, side, edge, True),                               # exactly at the limit's tolerance
                (i, side, float(np.nextafter(edge, out)), False),    # one ulp past the tolerance
                (i, side, edge + (1e-6 if side == "upper" else -1e-6), False),  # a micrometre / microradian past
                (i, side, edge + (1e-3 if side == "upper" else -1e-3), False),  # a millimetre / milliradian past
            ]
    return cases


@pytest.mark.parametrize("tol", [0.0, 1e-9, 1e-3])
def test_contains_violations_and_check_agree_at_every_boundary(boundary_limits: JointLimits, tol: float) -> None:
    for i, side, value, within in _boundary_cases(tol):
        q = _middle()
        q[i] = value
        name, kind = BOUNDARY_JOINTS[i][:2]
        assert bool(boundary_limits.contains(q, tol=tol)) is within, (name, side, value)
        sentences = boundary_limits.violations(q, tol=tol)
        if within:
            assert sentences == [], (name, side, value)
            np.testing.assert_array_equal(boundary_limits.check(q, tol=tol), q)
        else:
            assert len(sentences) == 1 and sentences[0].startswith(f"joint {name} = ")
            assert f"is {'below' if side == 'lower' else 'above'} its {side} limit" in sentences[0]
            with pytest.raises(JointLimitError) as err:
                boundary_limits.check(q, tol=tol)
            assert (err.value.joint, err.value.value) == (name, value)
            assert str(err.value) == sentences[0]


@pytest.mark.parametrize("tol", [0.0, 1e-9])
def test_contains_on_a_batch_equals_check_row_by_row(boundary_limits: JointLimits, tol: float) -> None:
    cases = _boundary_cases(tol)
    batch = np.tile(_middle(), (len(cases), 1))
    for row, (i, _, value, _) in enumerate(cases):
        batch[row, i] = value
    flags = boundary_limits.contains(batch, tol=tol)
    assert flags.shape == (len(cases),)
    np.testing.assert_array_equal(flags, [within for *_, within in cases])
    np.testing.assert_array_equal(flags.reshape(4, -1), boundary_limits.contains(batch.reshape(4, -1, 4), tol=tol))
    first_bad = int(np.flatnonzero(~flags)[0])
    with pytest.raises(JointLimitError, match=f"^configuration {first_bad}: "):
        boundary_limits.check(batch, tol=tol)


def test_issue20_a_luff_of_10_029_deg_is_out_of_a_10_deg_limit(boundary_limits: JointLimits) -> None:
    q = _middle()
    q[0] = math.radians(10.029)
    assert not boundary_limits.contains(q)
    assert boundary_limits.violations(q) == ["joint luff = 10.03 deg is above its upper limit 10 deg by 0.029 deg"]
    with pytest.raises(JointLimitError, match="joint luff = 10.03 deg is above its upper limit 10 deg"):
        boundary_limits.check(q)


def test_two_joints_out_give_two_sentences_and_check_names_the_first(boundary_limits: JointLimits) -> None:
    q = np.array([-math.pi, 0.5, 3.0, 0.0])
    assert boundary_limits.violations(q) == [
        "joint luff = -180 deg is below its lower limit -90 deg by 90 deg",
        "joint tele0 = 3 m is above its upper limit 2.9 m by 0.1 m",
    ]
    with pytest.raises(JointLimitError) as err:
        boundary_limits.check(q)
    assert err.value.joint == "luff"


def test_nan_is_outside_for_contains_and_refused_by_check_and_violations(boundary_limits: JointLimits) -> None:
    q = _middle()
    q[1] = math.nan
    assert not boundary_limits.contains(q)
    assert not boundary_limits.contains(q, tol=1e3)
    for predicate in (boundary_limits.check, boundary_limits.violations):
        with pytest.raises(InvalidInputError, match="non-finite"):
            predicate(q)


def test_unbounded_joints_contain_every_finite_value() -> None:
    free = JointLimits(lower=np.array([-math.inf, 0.0]), upper=np.array([math.inf, math.inf]),
                       names=("slew", "rope"), kinds=("revolute", "prismatic"))
    q = np.array([1e300, 1e300])
    assert free.contains(q) and free.violations(q) == []
    np.testing.assert_array_equal(free.check(q), q)
    assert not free.contains([0.0, -1e-300])


def test_violations_refuses_a_batch(boundary_limits: JointLimits) -> None:
    message = r"violations judges one configuration of shape \(4,\), got shape \(2, 4\)"
    with pytest.raises(InvalidInputError, match=message):
        boundary_limits.violations(np.tile(_middle(), (2, 1)))


def test_clip_lands_inside_for_every_boundary_case(boundary_limits: JointLimits) -> None:
    for i, side, value, within in _boundary_cases(1e-3):
        q = _middle()
        q[i] = value
        clipped = boundary_limits.clip(q)
        assert boundary_limits.contains(clipped)
        expected = min(max(value, BOUNDARY_JOINTS[i][2]), BOUNDARY_JOINTS[i][3])
        assert clipped[i] == expected and (within or clipped[i] == BOUNDARY_JOINTS[i][2 if side == "lower" else 3])


@pytest.mark.parametrize("bad_tol", [-1e-9, math.inf, math.nan, True, "0"])
def test_every_predicate_refuses_a_bad_tolerance(boundary_limits: JointLimits, bad_tol: object) -> None:
    for predicate in (boundary_limits.contains, boundary_limits.violations, boundary_limits.check):
        with pytest.raises(InvalidInputError, match="tol must be a non-negative finite number"):
            predicate(_middle(), tol=bad_tol)


# -- closing the survivors of the mutation run (docs/testing.md) ----------------------------------
def test_shape_errors_name_the_joints(boundary_limits: JointLimits) -> None:
    message = "q has 3 values but 4 are expected: luff, tele, tele0, fold"
    for predicate in (boundary_limits.contains, boundary_limits.violations, boundary_limits.check):
        with pytest.raises(InvalidInputError, match=f"^{message}$"):
            predicate([0.0, 1.0, 1.0])
    with pytest.raises(InvalidInputError, match=f"^{message}$"):
        boundary_limits.contains(np.zeros(3))  # the float64-array path too


def test_check_with_a_tolerance_names_the_joint_beyond_it(boundary_limits: JointLimits) -> None:
    # luff is past its limit but within tol; tele is past by more than tol: the error is about tele.
    q = _middle()
    q[0] = math.radians(10.0) + 5e-4
    q[1] = 2.5 + 2e-3
    with pytest.raises(JointLimitError) as err:
        boundary_limits.check(q, tol=1e-3)
    assert err.value.joint == "tele"
    assert str(err.value).startswith("joint tele = 2.502 m is above its upper limit 2.5 m")
    assert boundary_limits.violations(q, tol=1e-3) == [str(err.value)]


def test_a_batch_of_two_names_its_row(boundary_limits: JointLimits) -> None:
    batch = np.tile(_middle(), (2, 1))
    batch[1, 2] = -0.5
    with pytest.raises(JointLimitError, match="^configuration 1: joint tele0 = -0.5 m is below its lower limit 0 m"):
        boundary_limits.check(batch)


def test_a_tolerance_of_another_number_type_is_read_as_its_value(boundary_limits: JointLimits) -> None:
    q = _middle()
    q[1] = 2.5 + 0.5
    for tol in (1, np.float32(1.0), np.int64(1)):
        assert boundary_limits.contains(q, tol=tol)  # type: ignore[arg-type]
    assert not boundary_limits.contains(q, tol=0)
    with pytest.raises(InvalidInputError, match="got -1"):
        boundary_limits.contains(q, tol=-1)
