"""A symbolic proof: the chain product of Table 2 (equation 1 per row, equation 2) equals equations 3-6 exactly.

Equation 1 and Table 2 are typed here from the paper, independently of robocrane. Equation 6 is printed
with the label p_x; it is the third row of the translation, p_z.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane

sp = pytest.importorskip("sympy")

t1, t2, t3 = sp.symbols("theta1 theta2 theta3", real=True)
d4, d5, d6, d7, l1, l3 = sp.symbols("d4 d5 d6 d7 l1 l3", real=True)


def _equation_1(alpha: object, a: object, theta: object, d: object) -> object:
    ca, sa, ct, st = sp.cos(alpha), sp.sin(alpha), sp.cos(theta), sp.sin(theta)
    return sp.Matrix([[ct, -st, 0, a],
                      [st * ca, ct * ca, -sa, -sa * d],
                      [st * sa, ct * sa, ca, ca * d],
                      [0, 0, 0, 1]])


#: Table 2: alpha_{i-1}, a_{i-1}, theta_i, d_i.
TABLE_2 = [(0, 0, t1, l1), (-sp.pi / 2, 0, t2, 0), (0, l3, t3, 0), (sp.pi / 2, 0, 0, d4),
           (0, 0, 0, d5), (0, 0, 0, d6), (0, 0, 0, d7)]


def _chain_product() -> object:
    out = sp.eye(4)
    for row in TABLE_2:  # equation 2
        out = out * _equation_1(*row)
    return out


def _equations_3_to_6() -> object:
    ext = d4 + d5 + d6 + d7
    p_x = sp.cos(t1) * (ext * sp.sin(t2 + t3) + l3 * sp.cos(t2))   # equation 4
    p_y = sp.sin(t1) * (ext * sp.sin(t2 + t3) + l3 * sp.cos(t2))   # equation 5
    p_z = ext * sp.cos(t2 + t3) + l1 - l3 * sp.sin(t2)              # equation 6 (printed as "p_x")
    return sp.Matrix([[sp.cos(t1) * sp.cos(t2 + t3), -sp.sin(t1), sp.cos(t1) * sp.sin(t2 + t3), p_x],
                      [sp.sin(t1) * sp.cos(t2 + t3), sp.cos(t1), sp.sin(t1) * sp.sin(t2 + t3), p_y],
                      [-sp.sin(t2 + t3), 0, sp.cos(t2 + t3), p_z],
                      [0, 0, 0, 1]])                               # equation 3


@pytest.fixture(scope="module")
def product() -> object:
    return _chain_product()


def test_chain_product_equals_equations_3_to_6(product: object) -> None:
    difference = product - _equations_3_to_6()
    assert sp.simplify(difference) == sp.zeros(4, 4)
    for entry in difference:  # and entry by entry after expanding sums of angles
        assert sp.simplify(sp.expand_trig(entry)) == 0


def test_equation_6_is_the_height_not_p_x(product: object) -> None:
    ext = d4 + d5 + d6 + d7
    printed_6 = ext * sp.cos(t2 + t3) + l1 - l3 * sp.sin(t2)
    assert sp.simplify(sp.expand_trig(product[2, 3] - printed_6)) == 0
    assert sp.simplify(sp.expand_trig(product[0, 3] - printed_6)) != 0


def test_robocrane_table_is_table_2(crane: robocrane.Crane) -> None:
    values = {l1: crane.l1, l3: crane.l3}
    for link, (alpha, a, theta, d) in zip(crane.chain.links, TABLE_2, strict=True):
        assert link.alpha == pytest.approx(float(sp.N(alpha)), abs=1e-15)
        assert link.a == pytest.approx(float(sp.sympify(a).subs(values)), abs=1e-15)
        # A joint symbol in the theta column makes the row revolute, one in the d column prismatic;
        # robocrane stores the rest of the entry as the offset (zero for a bare symbol).
        if theta in (t1, t2, t3):
            assert (link.joint, link.theta) == ("revolute", 0.0)
            assert link.d == pytest.approx(float(sp.sympify(d).subs(values)), abs=1e-15)
        else:
            assert (link.joint, link.theta, link.d) == ("prismatic", float(theta), 0.0)
            assert d in (d4, d5, d6, d7)


def test_crane_fk_equals_the_proven_expression(product: object, crane: robocrane.Crane) -> None:
    numeric = sp.lambdify((t1, t2, t3, d4, d5, d6, d7, l1, l3), product, "numpy")
    q = crane.random_configurations(200, np.random.default_rng(3))
    got = crane.fk(q)
    for k in range(len(q)):
        expected = np.array(numeric(*q[k], crane.l1, crane.l3), dtype=float)
        np.testing.assert_allclose(got[k], expected, atol=1e-12)
    assert math.isclose(crane.l1, 3.0) and math.isclose(crane.l3, 5.6)
