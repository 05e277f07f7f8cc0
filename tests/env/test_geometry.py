"""Box distances and the boom slab test against coal (the collision library shipped with Pinocchio)."""

from __future__ import annotations

import numpy as np
import pytest

from robocrane.env.geometry import (
    box_box_distance,
    merge_boxes,
    point_box_distance,
    point_box_distance_scalar,
    points_boxes_min_distance,
)

coal = pytest.importorskip("coal")


def coal_box_distance(center_a, size_a, center_b, size_b) -> float:
    """Signed distance of two axis-aligned boxes by coal (negative when they overlap)."""
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    ta = coal.Transform3s(np.eye(3), np.asarray(center_a, dtype=float))
    tb = coal.Transform3s(np.eye(3), np.asarray(center_b, dtype=float))
    return float(coal.distance(coal.Box(*size_a), ta, coal.Box(*size_b), tb, req, res))


def random_pairs(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    ca = rng.uniform(-5, 5, (n, 3))
    cb = rng.uniform(-5, 5, (n, 3))
    sa = rng.uniform(0.2, 6.0, (n, 3))
    sb = rng.uniform(0.2, 6.0, (n, 3))
    return ca, sa, cb, sb


def test_box_box_distance_matches_coal(rng: np.random.Generator) -> None:
    ca, sa, cb, sb = random_pairs(rng, 400)
    ours = box_box_distance(ca, sa / 2, cb - sb / 2, cb + sb / 2)
    ref = np.array([coal_box_distance(*args) for args in zip(ca, sa, cb, sb, strict=True)])
    separated = ref > 1e-6
    assert separated.sum() > 100 and (~separated).sum() > 20  # both kinds were drawn
    np.testing.assert_allclose(ours[separated], ref[separated], rtol=1e-9, atol=1e-9)
    assert np.all(ours[ref < -1e-6] == 0.0)  # overlapping boxes: contact, distance 0


def test_point_box_distance_scalar_twin(rng: np.random.Generator) -> None:
    pts = rng.uniform(-8, 8, (300, 3))
    lo = rng.uniform(-4, 0, (300, 3))
    hi = lo + rng.uniform(0.1, 5, (300, 3))
    vec = point_box_distance(pts, lo, hi)
    for p, a, b, d in zip(pts, lo, hi, vec, strict=True):
        assert point_box_distance_scalar(*p, (*a, *b)) == pytest.approx(d, abs=1e-12)
    ref = np.array([coal_box_distance(p, (1e-9,) * 3, (a + b) / 2, b - a) for p, a, b in zip(pts, lo, hi, strict=True)])
    outside = ref > 1e-6
    np.testing.assert_allclose(vec[outside], ref[outside], atol=1e-7)


def test_merge_boxes_keeps_the_union(rng: np.random.Generator) -> None:
    # a 4 x 3 grid of unit cells with one cell missing, stacked twice, plus a stray box
    cells = [(i, j, k) for i in range(4) for j in range(3) for k in range(2) if (i, j) != (2, 1)]
    lo = np.array(cells, dtype=float)
    lo = np.vstack([lo, [10.0, 10.0, 0.0]])
    hi = lo + 1.0
    m_lo, m_hi = merge_boxes(lo, hi)
    assert len(m_lo) < len(lo) // 3
    pts = rng.uniform(-1, 12, (5000, 3))
    inside = lambda a, b: np.any(np.all((pts[:, None] >= a) & (pts[:, None] <= b), axis=2), axis=1)  # noqa: E731
    np.testing.assert_array_equal(inside(lo, hi), inside(m_lo, m_hi))
    np.testing.assert_allclose(point_box_distance(pts[:, None], lo, hi).min(axis=1),
                               point_box_distance(pts[:, None], m_lo, m_hi).min(axis=1), atol=1e-12)


def test_points_boxes_min_distance_equals_the_scalar_twin(rng: np.random.Generator) -> None:
    n, m = 200, 15
    points = rng.uniform(-6, 6, (n, 3))
    centre = rng.uniform(-5, 5, (3, m, n))
    half = rng.uniform(0.1, 2.0, (3, m, n))
    lo_t, hi_t = centre - half, centre + half
    got = points_boxes_min_distance(np.ascontiguousarray(points.T), lo_t, hi_t)
    for i in range(n):
        boxes = [tuple(lo_t[:, j, i].tolist() + hi_t[:, j, i].tolist()) for j in range(m)]
        assert got[i] == min(point_box_distance_scalar(*points[i].tolist(), box) for box in boxes)
    assert (got == 0.0).sum() > 10 and (got > 0.3).sum() > 50
