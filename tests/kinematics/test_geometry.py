"""The crane's geometry value: its fields against the crane file, by hand, and its named-tuple twin for kernels."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics.geometry import GEOMETRY, Geometry, crane_geometry, reach_limits

DEG = math.pi / 180.0


def test_fields_of_the_copma510_by_hand(crane: robocrane.Crane) -> None:
    g = crane.geometry
    assert g.dtype == GEOMETRY and g.shape == (1,) and not g.flags.writeable
    r = g[0]
    assert (r["l1"], r["l3"], r["l3sq"]) == (3.0, 5.6, pytest.approx(31.36))
    assert (r["d_min"], r["d_max"]) == (pytest.approx(3.2), pytest.approx(13.6))
    assert r["t2_mid"] == pytest.approx(-35 * DEG) and r["t3_mid"] == pytest.approx(10 * DEG)
    assert r["n_fold"] == 2 and r["fold_all"] and r["n_fold_breaks"] == 1  # a 180-deg fold window: one line
    assert r["n_outer"] == 0 and not r["has_window"]
    np.testing.assert_allclose(r["weights"], [1 / (400 * DEG) ** 2, 1 / (90 * DEG) ** 2, 1 / (180 * DEG) ** 2,
                                              1 / 10.4 ** 2])
    np.testing.assert_allclose(r["tele_span"], [2.6, 2.6, 2.6, 2.6])
    assert r["tele_total"] == pytest.approx(10.4)


def test_the_named_tuple_holds_the_same_values(crane: robocrane.Crane) -> None:
    k = cf.unpack(crane.geometry)
    assert isinstance(k, Geometry) and k._fields == GEOMETRY.names
    r = crane.geometry[0]
    for name in GEOMETRY.names:
        np.testing.assert_array_equal(np.asarray(getattr(k, name)), r[name])


def test_an_outer_window_gives_two_lines() -> None:
    crane = robocrane.copma510()
    g = crane_geometry(crane.l1, crane.l3, crane.limits.lower, crane.limits.upper, (20 * DEG, 100 * DEG))[0]
    assert g["has_window"] and g["n_outer"] == 2 and g["n_outer_breaks"] == 2 and g["outer_all"]
    np.testing.assert_allclose(g["outer_cos"], [math.cos(20 * DEG), math.cos(100 * DEG)])


def test_reach_limits_by_hand(crane: robocrane.Crane) -> None:
    low, high = reach_limits(crane.geometry)
    assert high == pytest.approx(5.6 + 13.6)  # booms in line
    assert low == pytest.approx(5.6 * math.cos(80 * DEG))  # foot of the perpendicular on the folded outer boom
