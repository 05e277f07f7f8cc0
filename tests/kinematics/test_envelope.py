"""Tests for robocrane/kinematics/envelope.py: boundary curves against hand geometry.

The COPMA 510 in the (signed R, Z) plane (angles measured from +Z towards +R, as the module does): the
luff pivot is O = (0, l1) = (0, 3) m, the knuckle K(t2) = (l3 cos t2, l1 - l3 sin t2) with l3 = 5.6 m,
and the tip K(t2) + D (sin phi, cos phi) with phi = t2 + t3, D in [3.2, 13.6] m, luff [-80, 10] deg and
fold [-80, 100] deg. With the boom in line (t3 = 90 deg) the tip is l3 + D from O in the direction
(cos t2, -sin t2), whose angle from +Z is 90 deg + t2: the farthest reach, l3 + Dmax = 19.2 m, sweeps
the arc about O from 10 deg (t2 = -80) to 100 deg (t2 = 10).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import envelope

L1, L3, DMIN, DMAX = 3.0, 5.6, 3.2, 13.6
LUFF = (math.radians(-80.0), math.radians(10.0))
FOLD = (math.radians(-80.0), math.radians(100.0))


@pytest.fixture(scope="module")
def lim() -> envelope.Planar:
    return envelope.Planar(robocrane.copma510().geometry)


def arcs_of(curves: envelope.Curves) -> list[tuple[float, ...]]:
    return [(float(c[0]), float(c[1]), float(r), float(s), float(w))
            for c, r, s, w in zip(curves.centers, curves.radii, curves.starts, curves.sweeps, strict=True)]


def has_arc(curves: envelope.Curves, arc: tuple[float, ...]) -> bool:
    return any(all(abs(a - b) < 1e-9 for a, b in zip(mine, arc, strict=True)) for mine in arcs_of(curves))


def test_planar_reads_the_crane_file(lim: envelope.Planar) -> None:
    assert (lim.l1, lim.l3, lim.d_min, lim.d_max) == pytest.approx((L1, L3, DMIN, DMAX), abs=1e-12)
    assert (lim.t2_lo, lim.t2_hi) == pytest.approx(LUFF, abs=1e-12)
    assert (lim.t3_lo, lim.t3_hi) == pytest.approx(FOLD, abs=1e-12)
    assert lim.fold_limited and not lim.t2_full and lim.outer_phis == ()


def test_max_reach_arc_about_the_pivot(lim: envelope.Planar) -> None:
    curves = envelope.boundary_curves(lim)
    assert has_arc(curves, (0.0, L1, L3 + DMAX, math.radians(10.0), math.radians(90.0)))
    assert has_arc(curves, (0.0, L1, L3 + DMIN, math.radians(10.0), math.radians(90.0)))


@pytest.mark.parametrize("t2_deg", [-80.0, 10.0])
def test_extension_arcs_about_the_knuckle_at_the_luff_limits(lim: envelope.Planar, t2_deg: float) -> None:
    t2 = math.radians(t2_deg)
    kr, kz = L3 * math.cos(t2), L1 - L3 * math.sin(t2)
    curves = envelope.boundary_curves(lim)
    for d in (DMIN, DMAX):  # the fold window, 180 deg wide, starting at t2 + fold_lo
        assert has_arc(curves, (kr, kz, d, t2 + FOLD[0], math.radians(180.0)))
    # The fold-limit segments: from K + Dmin v(t2 + a) to K + Dmax v(t2 + a).
    segs = np.hstack([curves.seg_starts, curves.seg_ends])
    for a in FOLD:
        s, c = math.sin(t2 + a), math.cos(t2 + a)
        want = np.array([kr + DMIN * s, kz + DMIN * c, kr + DMAX * s, kz + DMAX * c])
        assert np.min(np.max(np.abs(segs - want), axis=1)) < 1e-9


def test_wrap_scalar() -> None:
    assert envelope.wrap_scalar(math.radians(190.0)) == pytest.approx(math.radians(-170.0), abs=1e-12)
    assert envelope.wrap_scalar(math.radians(-190.0)) == pytest.approx(math.radians(170.0), abs=1e-12)
    assert envelope.wrap_scalar(0.3) == 0.3


def test_boundary_polylines_reach_exactly_the_max_reach(lim: envelope.Planar) -> None:
    lines = envelope.boundary_polylines(lim)
    points = np.vstack(lines)
    from_o = np.hypot(points[:, 0], points[:, 1] - L1)
    assert from_o.max() == pytest.approx(L3 + DMAX, abs=1e-9)
    assert from_o.min() >= 0.0
    # Every boundary point is the tip of some configuration: its distance from O is in [.., l3 + Dmax] and
    # the region is closed: the chained polylines form closed loops.
    for line in lines:
        np.testing.assert_allclose(line[0], line[-1], atol=1e-7)
    # The max-reach arc is on the boundary: its mid point (angle 55 deg from +Z, t2 = -35 deg) is sampled.
    mid = np.array([0.0, L1]) + (L3 + DMAX) * np.array([math.sin(math.radians(55.0)), math.cos(math.radians(55.0))])
    assert np.min(np.hypot(points[:, 0] - mid[0], points[:, 1] - mid[1])) < 0.05
