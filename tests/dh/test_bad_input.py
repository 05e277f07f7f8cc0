"""Bad input to the DH layer never crashes: one InvalidInputError naming the argument, and no input is changed."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.dh import DHChain, DHLink, JointLimits, craig_from_standard
from robocrane.dh.convert import StandardDHRow
from robocrane.dh.export import to_pinocchio, to_urdf, to_urdf_string
from robocrane.errors import InvalidInputError


@pytest.fixture(scope="module")
def links() -> list[DHLink]:
    return [DHLink(0.0, 0.0, 0.0, 0.5, "revolute", -2.0, 2.0, "shoulder"),
            DHLink(0.0, 1.0, 0.0, 0.0, "prismatic", 0.0, 1.0, "slide")]


@pytest.fixture(scope="module")
def chain(links: list[DHLink]) -> DHChain:
    return DHChain(links)


# -- 2: check_limits' tolerance ---------------------------------------------------------------------------------
@pytest.mark.parametrize("tol", [math.nan, "a", None, -0.1, math.inf])
@pytest.mark.parametrize("q", [[0.0, 0.5], [5.0, 0.5]])
def test_check_limits_tol(chain: DHChain, tol: object, q: list[float]) -> None:
    with pytest.raises(InvalidInputError, match="tol must be a non-negative finite number"):
        chain.check_limits(q, tol=tol)  # type: ignore[arg-type]


# -- 6: random configurations -----------------------------------------------------------------------------------
@pytest.mark.parametrize("n", [-1, 1.5, "2", None, False])
def test_random_configurations_count(chain: DHChain, n: object) -> None:
    with pytest.raises(InvalidInputError, match="n must be a non-negative integer"):
        chain.random_configurations(n, np.random.default_rng(0))  # type: ignore[arg-type]


@pytest.mark.parametrize("rng", [np.random.RandomState(0), "x", -3, 1.5])
def test_random_configurations_rng(chain: DHChain, rng: object) -> None:
    with pytest.raises(InvalidInputError, match="rng must be a numpy Generator, a non-negative int seed or None"):
        chain.random_configurations(3, rng)  # type: ignore[arg-type]


def test_random_configurations_seed(chain: DHChain) -> None:
    expected = chain.random_configurations(5, np.random.default_rng(7))
    np.testing.assert_array_equal(chain.random_configurations(5, 7), expected)
    assert chain.random_configurations(0, None).shape == (0, 2)


# -- 7: JointLimits ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize(("kwargs", "match"), [
    ({"lower": None}, "JointLimits lower has a scalar but 2 are expected"),
    ({"upper": "ab"}, "JointLimits upper must be numeric"),
    ({"lower": np.array([1.0, 0.0])}, "joint a: lower limit 1.0 exceeds upper limit 0.5"),
    ({"lower": np.array([math.nan, 0.0])}, "not NaN"),
    ({"lower": np.array([0.0, 0.0, 0.0])}, "JointLimits lower has 3 values but 2 are expected"),
    ({"names": ("a", "b", "c")}, "3 names but 2 kinds"),
    ({"names": ("a", 5)}, "names must be a tuple of non-empty strings"),
    ({"kinds": ("revolute", "banana")}, "kinds must be a tuple of revolute or prismatic"),
    ({"lower": np.zeros((2, 2))}, "must be 2 numbers"),
])
def test_joint_limits_are_validated(kwargs: dict[str, object], match: str) -> None:
    args: dict[str, object] = {"lower": np.array([0.0, 0.0]), "upper": np.array([0.5, 1.0]),
                               "names": ("a", "b"), "kinds": ("revolute", "prismatic")}
    args.update(kwargs)
    with pytest.raises(InvalidInputError, match=match):
        JointLimits(**args)  # type: ignore[arg-type]


def test_joint_limits_leave_the_callers_arrays_alone() -> None:
    lower, upper = np.array([0.0, -math.inf]), np.array([0.5, math.inf])
    limits = JointLimits(lower=lower, upper=upper, names=("a", "b"), kinds=("revolute", "prismatic"))
    assert lower.flags.writeable and upper.flags.writeable
    lower[0] = -1.0
    assert limits.lower[0] == 0.0 and not limits.lower.flags.writeable
    from_lists = JointLimits(lower=[0.0], upper=[1.0], names=("a",), kinds=("revolute",))  # type: ignore[arg-type]
    assert from_lists.lower.dtype == np.float64 and bool(from_lists.contains([0.5]))


@pytest.mark.parametrize(("q", "match"), [([0.0, 0.0, 0.0], "q has 3 values but 2 are expected"),
                                          (["a", "b"], "q must be numeric"),
                                          (np.array([0.0, 0.5]) + 1j, "real numbers")])
def test_contains_refuses_malformed_q(chain: DHChain, q: object, match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        chain.limits.contains(q)


def test_contains_and_violations_tol(chain: DHChain) -> None:
    assert not bool(chain.limits.contains([math.nan, 0.5]))
    np.testing.assert_array_equal(chain.limits.contains([[0.0, 0.5], [5.0, 0.5]], tol=0.1), [True, False])
    for call in (lambda: chain.limits.contains([0.0, 0.5], tol=math.nan),
                 lambda: chain.limits.violations([5.0, 0.0], tol=math.nan)):
        with pytest.raises(InvalidInputError, match="tol must be a non-negative finite number"):
            call()
    assert len(chain.limits.violations([5.0, 0.0], tol=0.0)) == 1


# -- 8: DHLink limits and numpy scalars ---------------------------------------------------------------------------
@pytest.mark.parametrize(("field", "value"), [("lower", "abc"), ("upper", None), ("upper", [1])])
def test_link_limits_must_be_numbers(field: str, value: object) -> None:
    with pytest.raises(InvalidInputError, match=f"joint elbow: the {field} limit must be a number"):
        DHLink(0.0, 0.0, 0.0, 0.0, "revolute", name="elbow", **{field: value})  # type: ignore[arg-type]


def test_link_accepts_numpy_scalars() -> None:
    link = DHLink(np.float32(0.5), np.int64(1), np.float64(0.25), 0, "revolute", np.float32(-1.0), np.int32(1))
    assert (link.alpha, link.a, link.theta, link.d) == (0.5, 1.0, 0.25, 0.0)
    assert type(link.alpha) is float and (link.lower, link.upper) == (-1.0, 1.0)
    for bad in (np.array([0.5]), 1 + 2j, np.complex128(1.0)):
        with pytest.raises(InvalidInputError, match="must be finite, a real number"):
            DHLink(bad, 0.0, 0.0, 0.0)  # type: ignore[arg-type]


# -- 9: chains: links and names ---------------------------------------------------------------------------------
@pytest.mark.parametrize("bad", [None, 5, "links"])
def test_chain_links_must_be_a_sequence(bad: object) -> None:
    with pytest.raises(InvalidInputError, match="DHLink"):
        DHChain(bad)  # type: ignore[arg-type]


def test_chain_takes_any_iterable(links: list[DHLink], chain: DHChain) -> None:
    np.testing.assert_array_equal(DHChain(iter(links)).fk([0.3, 0.2]), chain.fk([0.3, 0.2]))


@pytest.mark.parametrize(("kwargs", "match"), [
    ({"name": None}, "name must be a non-empty string"),
    ({"name": ""}, "name must be a non-empty string"),
    ({"end_frame": 5}, "end_frame must be a non-empty string"),
    ({"end_frame": "world"}, "end_frame 'world' collides"),
    ({"end_frame": "link1"}, "end_frame 'link1' collides"),
    ({"end_frame": "slide"}, "'slide' collide"),
])
def test_chain_names(links: list[DHLink], kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        DHChain(links, **kwargs)  # type: ignore[arg-type]


@pytest.mark.parametrize("joint_name", ["base_fixed", "tool_fixed"])
def test_joint_names_must_not_collide_with_the_export(links: list[DHLink], joint_name: str) -> None:
    renamed = [links[0], DHLink(0.0, 1.0, 0.0, 0.0, "prismatic", 0.0, 1.0, joint_name)]
    with pytest.raises(InvalidInputError, match=f"'{joint_name}' collide"):
        DHChain(renamed)


def test_link_names_must_be_strings() -> None:
    with pytest.raises(InvalidInputError, match="the name of a DH link must be a string, got 5"):
        DHLink(0.0, 0.0, 0.0, 0.0, name=5)  # type: ignore[arg-type]


def test_valid_names_still_export(links: list[DHLink]) -> None:
    chain = DHChain(links, name="arm", end_frame="flange")
    text = to_urdf_string(chain)
    assert 'name="flange"' in text and 'name="flange_fixed"' in text
    model = to_pinocchio(chain)
    assert model.existFrame("flange") and model.nq == 2


# -- 10: standard DH tables ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("field", ["theta", "d", "a", "alpha"])
@pytest.mark.parametrize("bad", ["x", None, math.nan, [1.0]])
def test_standard_rows_are_validated(field: str, bad: object) -> None:
    values: dict[str, object] = {"theta": 0.0, "d": 0.0, "a": 0.0, "alpha": 0.0}
    values[field] = bad
    with pytest.raises(InvalidInputError, match=f"standard DH parameter {field} of row j1 must be finite"):
        StandardDHRow(**values, name="j1")  # type: ignore[arg-type]


@pytest.mark.parametrize("rows", [None, 5, [{"theta": 0.0}], [(0.0, 0.0, 0.0, 0.0)]])
def test_craig_from_standard_needs_rows(rows: object) -> None:
    with pytest.raises(InvalidInputError, match="StandardDHRow"):
        craig_from_standard(rows)  # type: ignore[arg-type]


@pytest.mark.parametrize("tool", ["abc", np.eye(3), np.full((4, 4), math.nan)])
def test_craig_from_standard_tool(tool: object) -> None:
    rows = [StandardDHRow(0.0, 0.0, 1.0, 0.0)]
    with pytest.raises(InvalidInputError, match="tool"):
        craig_from_standard(rows, tool=tool)  # type: ignore[arg-type]


def test_craig_from_standard_numpy_row() -> None:
    rows = [StandardDHRow(np.float32(0.0), 0.0, np.int64(1), 0.0, lower=-1.0, upper=1.0, name="j1")]
    chain = craig_from_standard(rows)
    np.testing.assert_allclose(chain.fk([0.0])[:3, 3], [1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(chain.fk([math.pi / 2])[:3, 3], [0.0, 1.0, 0.0], atol=1e-15)


# -- 11, 12: complex q, paths -------------------------------------------------------------------------------------
@pytest.mark.filterwarnings("error")
def test_chain_refuses_complex_q(chain: DHChain) -> None:
    for call in (chain.fk, chain.jacobian, chain.frames, chain.check_q):
        with pytest.raises(InvalidInputError, match="real numbers"):
            call(np.array([0.1, 0.2]) + 1j)


@pytest.mark.parametrize("path", [None, 123, b"robot.urdf"])
def test_to_urdf_path(chain: DHChain, path: object) -> None:
    with pytest.raises(InvalidInputError, match="URDF path must be a str or path-like object"):
        to_urdf(chain, path)  # type: ignore[arg-type]
