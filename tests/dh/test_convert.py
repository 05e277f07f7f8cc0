"""craig_from_standard: a standard (distal) DH table re-expressed in Craig's convention has the same FK."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.dh import StandardDHRow, craig_from_standard
from robocrane.dh.transforms import rot_x, translation
from robocrane.errors import InvalidInputError


def _elementary(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """RotZ(theta) TransZ(d) TransX(a) RotX(alpha), composed from the elementary matrices."""
    ct, st, ca, sa = math.cos(theta), math.sin(theta), math.cos(alpha), math.sin(alpha)
    rz = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    rx = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
    return rz @ translation(0.0, 0.0, d) @ translation(a, 0.0, 0.0) @ rx


def _standard_fk(rows: list[StandardDHRow], q: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    for row, value in zip(rows, q, strict=True):
        theta = row.theta + (value if row.joint == "revolute" else 0.0)
        d = row.d + (value if row.joint == "prismatic" else 0.0)
        out = out @ _elementary(theta, d, row.a, row.alpha)
    return out


@pytest.mark.parametrize("seed", range(5))
def test_random_standard_tables(seed: int) -> None:
    gen = np.random.default_rng(seed)
    rows = [StandardDHRow(theta=gen.uniform(-3, 3), d=gen.uniform(-1, 1), a=gen.uniform(-1, 1),
                          alpha=gen.uniform(-3, 3), joint="prismatic" if gen.random() < 0.4 else "revolute")
            for _ in range(6)]
    chain = craig_from_standard(rows)
    assert chain.dof == 6 and chain.joint_kinds == tuple(r.joint for r in rows)
    for q in gen.uniform(-2, 2, (20, 6)):
        np.testing.assert_allclose(chain.fk(q), _standard_fk(rows, q), atol=1e-13)


def test_base_tool_names_and_limits() -> None:
    rows = [StandardDHRow(0.0, 0.3, 0.5, math.pi / 2, lower=-1.0, upper=1.0, name="shoulder"),
            StandardDHRow(0.2, 0.0, 0.4, 0.0, "prismatic", 0.0, 0.5, name="slide")]
    base, tool = translation(1.0, 2.0, 3.0), rot_x(0.3)
    chain = craig_from_standard(rows, base=base, tool=tool, name="arm", end_frame="flange")
    assert chain.joint_names == ("shoulder", "slide") and chain.name == "arm" and chain.end_frame == "flange"
    np.testing.assert_array_equal(chain.limits.lower, [-1.0, 0.0])
    np.testing.assert_array_equal(chain.limits.upper, [1.0, 0.5])
    # The first Craig row has no twist or length; the second carries the first standard row's.
    assert (chain.links[0].alpha, chain.links[0].a) == (0.0, 0.0)
    assert (chain.links[1].alpha, chain.links[1].a) == (math.pi / 2, 0.5)
    q = np.array([0.4, 0.2])
    np.testing.assert_allclose(chain.fk(q), base @ _standard_fk(rows, q) @ tool, atol=1e-14)


def test_default_chain_and_tool_frame_names() -> None:
    chain = craig_from_standard([StandardDHRow(0.0, 0.1, 0.2, 0.0, "revolute")])
    assert (chain.name, chain.end_frame) == ("robot", "tool")


def test_messages_name_the_unnamed_row_and_the_tool() -> None:
    with pytest.raises(InvalidInputError, match=r"standard DH parameter d of row \?"):
        StandardDHRow(0.0, "x", 0.0, 0.0, "revolute")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="^tool must be a 4x4 homogeneous transform"):
        craig_from_standard([StandardDHRow(0.0, 0.1, 0.2, 0.0, "revolute")], tool=np.eye(3))
