"""Bad input to the crane never crashes: one ModelFileError for a file, one InvalidInputError for an argument."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.kinematics.crane_file import MAX_LENGTH_M, builtin_path
from robocrane.kinematics.result import IKResult

Q = [0.0, -0.5, 0.5, 3.5, 0.5, 0.0, 0.0]
T = [6.0, 2.0, 8.0]
TT = [[6.0, 2.0, 8.0], [5.0, -1.0, 7.0]]


@pytest.fixture(scope="module")
def text() -> str:
    return builtin_path("copma510").read_text()


def _write(tmp_path: Path, content: str) -> Path:
    path = tmp_path / "crane.toml"
    path.write_text(content)
    return path


# -- 1: lengths and telescope limits beyond the documented bound ------------------------------------------------
@pytest.mark.parametrize(("old", "new", "key"), [
    ("l3 = 5.6 ", "l3 = 1e308 ", "l3"),
    ("l1 = 3.0 ", "l1 = 1e308 ", "l1"),
    ("l1 = 3.0 ", "l1 = -2e6 ", "l1"),
    ("upper = 5.8", "upper = 1e308", "tele1"),
    ('name = "tele4"      # d7\nkind = "prismatic"\nlower = 0.0\nupper = 2.6',
     'name = "tele4"      # d7\nkind = "prismatic"\nlower = 0.0\nupper = 1.5e6', "tele4"),
])
def test_huge_lengths_are_refused_on_load(tmp_path: Path, text: str, old: str, new: str, key: str) -> None:
    assert old in text
    path = _write(tmp_path, text.replace(old, new, 1))
    with pytest.raises(ModelFileError, match=re.escape(str(path)) + ".*" + key + ".*1e\\+06 m"):
        robocrane.Crane.from_file(path)


def test_lengths_at_the_bound_load_and_solve(tmp_path: Path, text: str) -> None:
    path = _write(tmp_path, text.replace("l1 = 3.0 ", f"l1 = {MAX_LENGTH_M!r} ", 1))
    crane = robocrane.Crane.from_file(path)
    assert crane.l1 == 1e6
    result = crane.ik([6.0, 2.0, 1e6 + 5.0])
    assert result.success, result.reason


@pytest.mark.parametrize("field", ["l1", "l3"])
def test_huge_lengths_are_refused_by_the_constructor(crane: robocrane.Crane, field: str) -> None:
    spec = dataclasses.replace(crane.spec, **{field: 1e308})
    with pytest.raises(InvalidInputError, match=f"{field} = 1e\\+308 m exceeds"):
        robocrane.Crane(spec)


def test_huge_telescope_limit_is_refused_by_the_constructor(crane: robocrane.Crane) -> None:
    upper = crane.spec.upper.copy()
    upper[5] = 1e308
    with pytest.raises(InvalidInputError, match="tele3.*upper"):
        robocrane.Crane(dataclasses.replace(crane.spec, upper=upper))


@pytest.mark.parametrize("spec", [None, "copma510.toml", {"name": "x"}])
def test_constructor_needs_a_spec(spec: object) -> None:
    with pytest.raises(InvalidInputError, match="CraneSpec"):
        robocrane.Crane(spec)  # type: ignore[arg-type]


# -- 2: check_limits' tolerance ---------------------------------------------------------------------------------
@pytest.mark.parametrize("tol", [math.nan, -1.0, math.inf, "x", None, [0.1]])
@pytest.mark.parametrize("q", [Q, [0.0, -0.5, 0.5, 3.5, 0.5, 0.0, 9.0]])
def test_check_limits_tol_is_validated(crane: robocrane.Crane, tol: object, q: list[float]) -> None:
    with pytest.raises(InvalidInputError, match="tol must be a non-negative finite number"):
        crane.check_limits(q, tol=tol)  # type: ignore[arg-type]


def test_check_limits_tol_still_works(crane: robocrane.Crane) -> None:
    q = [0.0, -0.5, 0.5, 3.5, 0.5, 0.0, 2.6 + 1e-3]
    with pytest.raises(robocrane.errors.JointLimitError):
        crane.check_limits(q)
    np.testing.assert_array_equal(crane.check_limits(q, tol=2e-3), q)


# -- 3: ik_batch's tolerance as ik's ----------------------------------------------------------------------------
@pytest.mark.parametrize("tol", [math.nan, -1.0, 0.0, "a", None])
def test_ik_batch_tol_is_validated(crane: robocrane.Crane, tol: object) -> None:
    with pytest.raises(InvalidInputError, match="tol must be a positive number of metres"):
        crane.ik_batch(TT, tol=tol)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="tol must be a positive number of metres"):
        crane.ik(T, tol=tol)  # type: ignore[arg-type]


# -- 4: method names that are not strings -----------------------------------------------------------------------
@pytest.mark.parametrize("method", [["qp"], {"a": 1}, None, 5])
def test_method_must_be_a_name(crane: robocrane.Crane, method: object) -> None:
    for call in (lambda: crane.ik(T, method=method), lambda: crane.ik_batch(TT, method=method)):
        with pytest.raises(InvalidInputError, match="closed-form, qp, pinocchio, placo"):
            call()


# -- 5: ik_all's options ----------------------------------------------------------------------------------------
@pytest.mark.parametrize(("options", "match"), [
    ({"extension": "abc"}, "extension must be a number"),
    ({"extension": [5]}, "extension must be a number"),
    ({"extension": True}, "extension must be a number"),
    ({"extension": 1e9}, "outside the telescopes' range"),
    ({"telescoping": ["sequential"]}, "telescoping must be one of"),
    ({"bogus": 1}, "unknown ik_all option.*bogus.*q0, extension, telescoping"),
    ({"policy": "luff"}, "unknown ik_all option.*policy"),
])
def test_ik_all_options(crane: robocrane.Crane, options: dict[str, object], match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        crane.ik_all(T, **options)


def test_ik_all_valid_options_still_work(crane: robocrane.Crane) -> None:
    branches = crane.ik_all(T, q0=Q, extension=6.0, telescoping="synchronous")
    assert branches and all(b.extension == 6.0 for b in branches)
    assert any(b.success for b in branches)


# -- 6: random configurations -----------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [2.5, True, "3", None, -1])
def test_random_configurations_count(crane: robocrane.Crane, n: object) -> None:
    with pytest.raises(InvalidInputError, match="n must be a non-negative integer"):
        crane.random_configurations(n, np.random.default_rng(0))  # type: ignore[arg-type]


def test_random_configurations_seed_or_none(crane: robocrane.Crane) -> None:
    seeded = crane.random_configurations(3, 42)
    np.testing.assert_array_equal(seeded, crane.random_configurations(3, np.random.default_rng(42)))
    fresh = crane.random_configurations(np.int64(4), None)
    assert fresh.shape == (4, 7) and bool(np.all(crane.limits.contains(fresh)))
    with pytest.raises(InvalidInputError, match="rng must be a numpy Generator"):
        crane.random_configurations(3, "seed")  # type: ignore[arg-type]


# -- 7: IKResult copies its arrays ------------------------------------------------------------------------------
def test_ik_result_copies_q_and_target() -> None:
    q, target = np.array(Q), np.array(T)
    result = IKResult(q=q, success=True, position_error=0.0, method="x", target=target)
    assert q.flags.writeable and target.flags.writeable
    q[0] = 1.0
    assert result.q[0] == 0.0 and not result.q.flags.writeable
    from_list = IKResult(q=list(Q), success=False, position_error=1.0, method="x")  # type: ignore[arg-type]
    np.testing.assert_array_equal(from_list.q, Q)
    with pytest.raises(InvalidInputError, match="IKResult q must be numeric"):
        IKResult(q={"a": 1}, success=False, position_error=1.0, method="x")  # type: ignore[arg-type]


# -- 11: complex numbers are not real -----------------------------------------------------------------------------
@pytest.mark.filterwarnings("error")
def test_complex_arrays_are_refused(crane: robocrane.Crane) -> None:
    calls = [lambda: crane.position(np.array(Q) + 1j), lambda: crane.fk(np.array(Q) + 0j),
             lambda: crane.check_q(np.array(Q, dtype=complex)), lambda: crane.ik(np.array(T) + 5j),
             lambda: crane.ik(np.array(T) + 5j, method="qp"), lambda: crane.reachable(np.array(T) + 1j),
             lambda: crane.ik_batch(np.array(TT) + 1j), lambda: crane.limits.contains(np.array(Q) + 1j)]
    for call in calls:
        with pytest.raises(InvalidInputError, match="real numbers, got an array of dtype complex128"):
            call()


def test_datetime_arrays_are_refused(crane: robocrane.Crane) -> None:
    with pytest.raises(InvalidInputError, match="real numbers"):
        crane.position(np.zeros(7, dtype="datetime64[s]"))


# -- 12: paths ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("path", [None, 123, b"crane.toml"])
def test_paths_must_be_paths(crane: robocrane.Crane, path: object) -> None:
    with pytest.raises(InvalidInputError, match="must be a str or path-like object"):
        robocrane.Crane.from_file(path)  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="must be a str or path-like object"):
        crane.to_urdf(path)  # type: ignore[arg-type]



def test_ik_takes_numpy_scalars_and_refuses_booleans_for_tol_and_max_iter(crane: robocrane.Crane) -> None:
    assert crane.ik(T, tol=np.float32(1e-6)).success
    assert crane.ik(T, method="qp", max_iter=np.int64(50)).success
    with pytest.raises(InvalidInputError, match="tol must be a positive number of metres, got True"):
        crane.ik(T, tol=True)  # a 1 m tolerance by accident
    with pytest.raises(InvalidInputError, match="max_iter must be a positive integer, got True"):
        crane.ik(T, method="qp", max_iter=True)


def test_outer_boom_window_takes_numpy_numbers(crane: robocrane.Crane) -> None:
    assert crane.with_outer_boom_window(np.int64(0), np.float32(1.5)).outer_boom_window == (0.0, pytest.approx(1.5))
    with pytest.raises(InvalidInputError, match="outer-boom window ends must be numbers of radians or None"):
        crane.with_outer_boom_window(True, None)
