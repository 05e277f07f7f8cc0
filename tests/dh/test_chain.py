"""DHChain: FK (equation 2) against the matrix product, frames, base/tool, the Jacobian against differences."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.dh import DHChain, DHLink
from robocrane.dh.transforms import craig_transform, rot_x, translation
from robocrane.errors import InvalidInputError, JointLimitError


def _product(chain: DHChain, q: np.ndarray) -> np.ndarray:
    """Reference FK for one configuration: base @ prod(equation 1 per row) @ tool, row by row."""
    out = np.array(chain.base)
    j = 0
    for link in chain.links:
        theta, d = link.theta, link.d
        if link.joint == "revolute":
            theta += q[j]
            j += 1
        elif link.joint == "prismatic":
            d += q[j]
            j += 1
        out = out @ craig_transform(link.alpha, link.a, theta, d)
    return out @ chain.tool


def _all_prismatic() -> DHChain:
    # A Cartesian gantry: x, y, z slides, with a twist and offsets in between.
    return DHChain([DHLink(0.0, 0.0, 0.0, 0.5, "prismatic", 0.0, 2.0),
                    DHLink(-math.pi / 2, 0.1, -math.pi / 2, 0.0, "prismatic", 0.0, 2.0),
                    DHLink(-math.pi / 2, 0.0, 0.0, 0.2, "prismatic", -1.0, 1.0)], name="gantry")


def _rpr() -> DHChain:
    return DHChain([DHLink(0.0, 0.0, 0.3, 0.8, "revolute", -3.0, 3.0),
                    DHLink(math.pi / 2, 0.4, 0.0, 0.1, "prismatic", 0.2, 1.5),
                    DHLink(-0.7, 0.25, 0.0, -0.15, "revolute", -3.0, 3.0)],
                   base=translation(0.1, -0.2, 0.3) @ rot_x(0.2), tool=translation(0.0, 0.05, 0.12), name="rpr")


def _with_fixed() -> DHChain:
    return DHChain([DHLink(0.0, 0.0, 0.0, 0.2, "revolute", -3.0, 3.0),
                    DHLink(0.5, 0.3, 0.4, 0.1, "fixed"),
                    DHLink(-math.pi / 2, 0.0, 0.0, 0.0, "prismatic", 0.0, 1.0),
                    DHLink(0.0, 0.6, -0.2, 0.0, "revolute", -3.0, 3.0)], name="rfpr")


CHAINS = {"gantry": _all_prismatic, "rpr": _rpr, "rfpr": _with_fixed, "crane": lambda: robocrane.copma510().chain}


@pytest.fixture(params=sorted(CHAINS))
def chain(request: pytest.FixtureRequest) -> DHChain:
    return CHAINS[request.param]()


def test_fk_equals_the_matrix_product(chain: DHChain, rng: np.random.Generator) -> None:
    q = chain.random_configurations(50, rng)
    batch = chain.fk(q)
    for i in range(len(q)):
        expected = _product(chain, q[i])
        np.testing.assert_allclose(chain.fk(q[i]), expected, atol=1e-13)
        np.testing.assert_allclose(batch[i], expected, atol=1e-13)


def test_frames_are_the_partial_products(chain: DHChain, rng: np.random.Generator) -> None:
    q = chain.random_configurations(3, rng)
    frames = chain.frames(q)
    assert frames.shape == (3, len(chain.links) + 2, 4, 4)
    np.testing.assert_allclose(frames[:, 0], np.broadcast_to(chain.base, (3, 4, 4)), atol=0)
    np.testing.assert_allclose(frames[:, -1], chain.fk(q), atol=1e-13)
    for k in range(3):
        partial = np.array(chain.base)
        for i, t in enumerate(chain.link_transforms(q[k]), start=1):
            partial = partial @ t
            np.testing.assert_allclose(frames[k, i], partial, atol=1e-13)


def test_fk_batch_shapes_equal_a_loop(chain: DHChain, rng: np.random.Generator) -> None:
    q = chain.random_configurations(24, rng).reshape(2, 3, 4, chain.dof)
    out = chain.fk(q)
    assert out.shape == (2, 3, 4, 4, 4)
    for idx in np.ndindex(2, 3, 4):
        np.testing.assert_allclose(out[idx], chain.fk(q[idx]), atol=1e-13)
    assert chain.fk(q[0, 0, 0]).shape == (4, 4)
    assert chain.fk(np.zeros((0, chain.dof))).shape == (0, 4, 4)


def test_fk_of_a_long_batch_crosses_blocks(rng: np.random.Generator) -> None:
    chain = _rpr()
    q = chain.random_configurations(10_000, rng)  # more than one block of robocrane.dh.kernel.BLOCK rows
    out = chain.fk(q)
    for i in (0, 4095, 4096, 8191, 8192, 9999):
        np.testing.assert_allclose(out[i], _product(chain, q[i]), atol=1e-13)


def _jacobian_fd(chain: DHChain, q: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """Central differences: linear rows from the tip position, angular rows from dR R^T (vee)."""
    jac = np.zeros((6, chain.dof))
    rot = chain.fk(q)[:3, :3]
    for j in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[j] = h
        plus, minus = chain.fk(q + dq), chain.fk(q - dq)
        jac[:3, j] = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        omega = (plus[:3, :3] - minus[:3, :3]) / (2 * h) @ rot.T
        jac[3:, j] = (omega[2, 1], omega[0, 2], omega[1, 0])
    return jac


def test_jacobian_against_finite_differences(chain: DHChain, rng: np.random.Generator) -> None:
    for q in chain.random_configurations(20, rng):
        np.testing.assert_allclose(chain.jacobian(q), _jacobian_fd(chain, q), atol=1e-8)


def test_prismatic_columns_are_the_joint_axis(rng: np.random.Generator) -> None:
    chain = _all_prismatic()
    q = chain.random_configurations(5, rng)
    jac = chain.jacobian(q)
    frames = chain.frames(q)
    for col in range(3):
        np.testing.assert_allclose(jac[:, :3, col], frames[:, col + 1, :3, 2], atol=1e-15)
        np.testing.assert_array_equal(jac[:, 3:, col], 0.0)


def test_batched_jacobian_equals_a_loop(chain: DHChain, rng: np.random.Generator) -> None:
    q = chain.random_configurations(12, rng).reshape(3, 4, chain.dof)
    jac = chain.jacobian(q)
    assert jac.shape == (3, 4, 6, chain.dof)
    for idx in np.ndindex(3, 4):
        np.testing.assert_allclose(jac[idx], chain.jacobian(q[idx]), atol=1e-14)


def test_base_and_tool_wrap_the_product(rng: np.random.Generator) -> None:
    plain = DHChain(_rpr().links)
    base, tool = _rpr().base, _rpr().tool
    q = plain.random_configurations(10, rng)
    np.testing.assert_allclose(_rpr().fk(q), base @ plain.fk(q) @ tool, atol=1e-13)


def test_description_and_names() -> None:
    chain = _with_fixed()
    assert chain.dof == 3
    assert chain.joint_names == ("joint1", "joint3", "joint4")
    assert chain.joint_kinds == ("revolute", "prismatic", "revolute")
    assert repr(chain) == "DHChain(name='rfpr', links=4, dof=3)"
    np.testing.assert_array_equal(chain.limits.lower, [-3.0, 0.0, -3.0])


def test_construction_errors() -> None:
    with pytest.raises(InvalidInputError, match="at least one link"):
        DHChain([])
    with pytest.raises(InvalidInputError, match="must be a DHLink"):
        DHChain([(0.0, 0.0, 0.0, 0.0)])  # type: ignore[list-item]
    with pytest.raises(InvalidInputError, match="unique"):
        DHChain([DHLink(0, 0, 0, 0, name="a"), DHLink(0, 0, 0, 0, name="a")])
    with pytest.raises(InvalidInputError, match="not a rotation"):
        DHChain([DHLink(0, 0, 0, 0)], base=np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(InvalidInputError, match="4x4"):
        DHChain([DHLink(0, 0, 0, 0)], tool=np.eye(3))


def test_fk_input_errors() -> None:
    chain = _rpr()
    with pytest.raises(InvalidInputError) as err:
        chain.fk([0.0, 0.5])
    assert str(err.value) == "q has 2 values but 3 are expected: chain 'rpr' has joints joint1, joint2, joint3"
    with pytest.raises(InvalidInputError, match=r"non-finite value \(nan\) at index \(1,\)"):
        chain.fk([0.0, math.nan, 0.0])
    with pytest.raises(InvalidInputError, match="must be numeric"):
        chain.jacobian(["a", "b", "c"])
    with pytest.raises(InvalidInputError, match="finite limits"):
        DHChain([DHLink(0, 0, 0, 0)]).random_configurations(3, np.random.default_rng(0))


def test_as_single_takes_only_plain_finite_vectors() -> None:
    chain = _rpr()
    assert chain.as_single(np.array([0.1, 0.5, -0.2])) == [0.1, 0.5, -0.2]
    assert chain.as_single([0, 0.5, 1]) == [0.0, 0.5, 1.0]
    assert chain.as_single((0.0, 0.5, 1.0)) == [0.0, 0.5, 1.0]
    for other in (np.array([0.1, 0.5, -0.2], dtype=np.float32), np.zeros((1, 3)), [True, 0.5, 1.0],
                  [0.0, math.nan, 1.0], [0.0, 0.5, math.inf], [0.0, 0.5], ["0", "0.5", "1"],
                  [np.float32(0.1), 0.5, 1.0], [1e308, 1e308, 0.0]):
        assert chain.as_single(other) is None
        # Whatever as_single declines, fk validates (and computes when valid) the same way; text
        # is refused even where numpy would parse it.
        if any(isinstance(v, str) for v in other):
            with pytest.raises(InvalidInputError, match="must be numeric, got text"):
                chain.fk(other)
            continue
        try:
            expected = chain.fk(np.asarray(other, dtype=np.float64))
        except InvalidInputError:
            with pytest.raises(InvalidInputError):
                chain.fk(other)
        else:
            np.testing.assert_allclose(chain.fk(other), expected, atol=0)


def test_check_limits_is_the_limits_rule_with_its_tolerance() -> None:
    # issue 20's mutation run: nothing called DHChain.check_limits.
    chain = _rpr()
    np.testing.assert_array_equal(chain.check_limits([3.0, 0.2, -3.0]), [3.0, 0.2, -3.0])
    with pytest.raises(JointLimitError, match="^joint joint2 = 0.19 m is below its lower limit 0.2 m by 0.01 m$"):
        chain.check_limits([0.0, 0.19, 0.0])
    chain.check_limits([0.0, 0.19, 0.0], tol=0.02)


def test_random_configurations_refuse_one_infinite_limit() -> None:
    half_open = DHChain([DHLink(0.0, 0.0, 0.0, 0.0, "prismatic", 0.0, math.inf)])
    with pytest.raises(InvalidInputError, match="random configurations need finite limits on every joint"):
        half_open.random_configurations(2, 0)
    with pytest.raises(InvalidInputError, match="^n must be a non-negative integer"):
        _rpr().random_configurations(-1, 0)
