"""The exact box, segment-to-box and overhead distances of the lidar and the boom check: hand values, a dense
search, coal, and each kernel against the same function run uncompiled (``uncompiled(kernel)``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.env.distances import (
    box_distances,
    merge_boxes,
    nearest_box_distance,
    overhead_segment_box_distance,
    point_box_distance,
    segment_box_distance,
)

UNIT = (np.array([-1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0]))

def uncompiled(kernel):
    """The kernel's Python function (``kernel.py_func``; the function itself under ``NUMBA_DISABLE_JIT=1``)."""
    return getattr(kernel, "py_func", kernel)



def coal_box_distance(center_a, size_a, center_b, size_b) -> float:
    """Signed distance of two axis-aligned boxes by coal (negative when they overlap)."""
    coal = pytest.importorskip("coal")
    req, res = coal.DistanceRequest(), coal.DistanceResult()
    ta = coal.Transform3s(np.eye(3), np.asarray(center_a, dtype=float))
    tb = coal.Transform3s(np.eye(3), np.asarray(center_b, dtype=float))
    return float(coal.distance(coal.Box(*size_a), ta, coal.Box(*size_b), tb, req, res))


def segments(start: np.ndarray, end: np.ndarray, lo: np.ndarray, hi: np.ndarray, kernel=segment_box_distance):
    """The kernel on rows of segments ``start -> end`` and boxes, ``(n,)``."""
    return np.array([kernel(*a, *(b - a), c, d) for a, b, c, d in zip(start, end, lo, hi, strict=True)])


def test_box_distances_match_coal_and_the_uncompiled_kernel(rng: np.random.Generator) -> None:
    n = 400
    ca, cb = rng.uniform(-5, 5, (n, 3)), rng.uniform(-5, 5, (n, 3))
    sa, sb = rng.uniform(0.2, 6.0, (n, 3)), rng.uniform(0.2, 6.0, (n, 3))
    ours = np.array([box_distances(ca[i:i + 1], sa[i] / 2, cb[i:i + 1] - sb[i] / 2, cb[i:i + 1] + sb[i] / 2,
                                   np.empty(1))[0] for i in range(n)])
    ref = np.array([coal_box_distance(*args) for args in zip(ca, sa, cb, sb, strict=True)])
    separated = ref > 1e-6
    assert separated.sum() > 100 and (~separated).sum() > 20  # both kinds were drawn
    np.testing.assert_allclose(ours[separated], ref[separated], rtol=1e-9, atol=1e-9)
    assert np.all(ours[ref < -1e-6] == 0.0)  # overlapping boxes: contact, distance 0
    half = np.full(3, 0.5)
    many = box_distances(ca, half, cb - 1.0, cb + 1.0, np.empty(n))  # the batched loop = the scalar calls
    single = [point_box_distance(*ca[i], cb[i] - 1.0 - half, cb[i] + 1.0 + half) for i in range(n)]
    np.testing.assert_array_equal(many, single)
    np.testing.assert_array_equal(many, uncompiled(box_distances)(ca, half, cb - 1.0, cb + 1.0, np.empty(n)))


def test_point_box_distance_matches_coal(rng: np.random.Generator) -> None:
    pts = rng.uniform(-8, 8, (300, 3))
    lo = rng.uniform(-4, 0, (300, 3))
    hi = lo + rng.uniform(0.1, 5, (300, 3))
    pts[:40] = lo[:40] + rng.uniform(0, 1, (40, 3)) * (hi[:40] - lo[:40])  # some inside
    got = np.array([point_box_distance(*p, a, b) for p, a, b in zip(pts, lo, hi, strict=True)])
    ref = np.array([coal_box_distance(p, (1e-9,) * 3, (a + b) / 2, b - a) for p, a, b in zip(pts, lo, hi, strict=True)])
    outside = ref > 1e-6
    assert outside.sum() > 100 and (~outside).sum() > 10
    np.testing.assert_allclose(got[outside], ref[outside], atol=1e-7)
    assert np.all(got[~outside] < 1e-6)
    py = [uncompiled(point_box_distance)(*p, a, b) for p, a, b in zip(pts, lo, hi, strict=True)]
    np.testing.assert_array_equal(got, py)


def test_nearest_box_distance_is_the_least_distance_below_the_bound(rng: np.random.Generator) -> None:
    # a site's worth of boxes and points among them: the skipping kernel gives the least of the point-to-box
    # distances (by coal) when it is below the bound, the bound otherwise, the same compiled and uncompiled
    lo = rng.uniform(-20, 20, (15, 3))
    hi = lo + rng.uniform(0.1, 8, (15, 3))
    pts = rng.uniform(-25, 25, (300, 3))
    pts[:30] = lo[rng.integers(0, 15, 30)] + 0.05  # inside a box: distance 0
    ref = np.array([min(max(coal_box_distance(p, (1e-9,) * 3, (a + b) / 2, b - a), 0.0)
                        for a, b in zip(lo, hi, strict=True)) for p in pts])
    assert np.sum(ref == 0.0) >= 30 and np.sum(ref > 3.0) >= 30
    for bound in (math.inf, 3.0, 0.0):
        got = np.array([nearest_box_distance(*p, lo, hi, 15, bound) for p in pts])
        np.testing.assert_allclose(got, np.minimum(ref, bound), atol=1e-7)
        py = [uncompiled(nearest_box_distance)(*p, lo, hi, 15, bound) for p in pts]
        np.testing.assert_array_equal(got, py)
    # only the first n rows count
    more_lo, more_hi = np.vstack([lo, lo[:1] - 30.0]), np.vstack([hi, lo[:1] - 29.0])
    np.testing.assert_array_equal([nearest_box_distance(*p, more_lo, more_hi, 15, math.inf) for p in pts],
                                  [nearest_box_distance(*p, lo, hi, 15, math.inf) for p in pts])
    corner = lo[0] - 29.5
    assert nearest_box_distance(*corner, more_lo, more_hi, 16, math.inf) == 0.0
    assert nearest_box_distance(*corner, more_lo, more_hi, 15, math.inf) > 0.0


def test_merge_boxes_keeps_the_union(rng: np.random.Generator) -> None:
    # a 4 x 3 grid of unit cells with one cell missing, stacked twice, plus a stray box
    cells = [(i, j, k) for i in range(4) for j in range(3) for k in range(2) if (i, j) != (2, 1)]
    lo = np.vstack([np.array(cells, dtype=float), [10.0, 10.0, 0.0]])
    hi = lo + 1.0
    m_lo, m_hi = merge_boxes(lo, hi)
    assert len(m_lo) < len(lo) // 3
    pts = rng.uniform(-1, 12, (3000, 3))
    inside = lambda a, b: np.any(np.all((pts[:, None] >= a) & (pts[:, None] <= b), axis=2), axis=1)  # noqa: E731
    np.testing.assert_array_equal(inside(lo, hi), inside(m_lo, m_hi))
    nearest = lambda a, b: [min(point_box_distance(*p, x, y) for x, y in zip(a, b, strict=True))  # noqa: E731
                            for p in pts[:300]]
    np.testing.assert_allclose(nearest(lo, hi), nearest(m_lo, m_hi), atol=1e-12)


@pytest.mark.parametrize(("start", "end", "expected"), [
    ((0.0, 0.0, 5.0), (0.0, 0.0, 10.0), 4.0),                 # straight above: the near end
    ((3.0, -5.0, 0.0), (3.0, 5.0, 0.0), 2.0),                 # passing beside a face
    ((3.0, 3.0, -5.0), (3.0, 3.0, 5.0), math.sqrt(8.0)),      # passing an edge
    ((2.0, 0.0, 4.0), (4.0, 0.0, 2.0), math.sqrt(8.0)),       # oblique, x + z = 6: (3, 3) to the edge x = z = 1
    ((-5.0, 0.0, 0.0), (5.0, 0.0, 0.0), 0.0),                 # through the box
    ((0.5, 0.5, 0.5), (0.5, 0.5, 0.5), 0.0),                  # a point inside
    ((4.0, 5.0, 1.0), (4.0, 5.0, 1.0), 5.0),                  # a point outside: 3, 4, 0
    ((-5.0, 0.0, 1.0), (5.0, 0.0, 1.0), 0.0),                 # sliding on the top face
    ((-5.0, 3.0, 1.0), (5.0, 3.0, 1.0), 2.0),                 # parallel to the top face's plane, beside it
    ((1.0, 1.0, 3.0), (1.0, 1.0, 1.0), 0.0),                  # down onto a corner
    ((1.0, 2.0, 3.0), (1.0, 2.0, -3.0), 1.0),                 # down along the plane x = 1, beside y = 1
    ((3.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.0),                  # ends on a face
])
def test_segment_hand_values(start, end, expected) -> None:
    lo, hi = UNIT
    for a, b in ((start, end), (end, start)):
        d = np.subtract(b, a)
        assert segment_box_distance(*a, *d, lo, hi) == pytest.approx(expected, abs=1e-12)
        assert uncompiled(segment_box_distance)(*a, *d, lo, hi) == pytest.approx(expected, abs=1e-12)


def _random_cases(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    start = rng.uniform(-3, 3, (n, 3))
    end = rng.uniform(-3, 3, (n, 3))
    end[: n // 10, 0] = start[: n // 10, 0]  # segments parallel to a face
    end[n // 10: n // 8, 1:] = start[n // 10: n // 8, 1:]  # along an axis
    end[n // 8: n // 6] = start[n // 8: n // 6]  # points
    center = rng.uniform(-1, 1, (n, 3))
    half = rng.uniform(0.1, 1.5, (n, 3))
    return start, end, center - half, center + half


def _dense_search(start: np.ndarray, end: np.ndarray, lo: np.ndarray, hi: np.ndarray, samples: int) -> np.ndarray:
    """Smallest distance over ``samples`` evenly spaced points of each segment (an upper bound of the minimum)."""
    t = np.linspace(0.0, 1.0, samples)
    p = start[:, None, :] + t[None, :, None] * (end - start)[:, None, :]
    gap = p - np.clip(p, lo[:, None, :], hi[:, None, :])
    out: np.ndarray = np.sqrt((gap * gap).sum(axis=2)).min(axis=1)
    return out


def test_segment_matches_a_dense_search_and_the_uncompiled_kernel(rng: np.random.Generator) -> None:
    start, end, lo, hi = _random_cases(rng, 1500)
    got = segments(start, end, lo, hi)
    # the squared distance is convex along the segment: its minimiser lies within one step of the best of
    # 1001 points, and 1001 points on those two steps come within 1e-6 of it (1e-6 |D| < 1.1e-5 m)
    coarse = np.linspace(0.0, 1.0, 1001)
    p = start[:, None, :] + coarse[None, :, None] * (end - start)[:, None, :]
    gap = p - np.clip(p, lo[:, None, :], hi[:, None, :])
    best = coarse[np.argmin((gap * gap).sum(axis=2), axis=1)][:, None]
    a, b = np.clip(best - 1e-3, 0.0, 1.0), np.clip(best + 1e-3, 0.0, 1.0)
    step = end - start
    dense = _dense_search(start + a * step, start + b * step, lo, hi, 1001)
    assert np.all(got <= dense + 1e-12) and np.all(dense - got < 2e-5)
    assert (got == 0.0).sum() > 50 and (got > 0.5).sum() > 300
    np.testing.assert_array_equal(got, segments(start, end, lo, hi, uncompiled(segment_box_distance)))


def test_segment_grid_cases_match_a_dense_search(rng: np.random.Generator) -> None:
    """Integer corners and ends: many axes at rest, ends on faces and ties between breakpoints."""
    n = 3000
    start = rng.integers(-3, 4, (n, 3)).astype(float)
    end = rng.integers(-3, 4, (n, 3)).astype(float)
    lo = rng.integers(-2, 1, (n, 3)).astype(float)
    hi = lo + rng.integers(0, 3, (n, 3))  # some boxes flat on an axis
    got = segments(start, end, lo, hi)
    dense = _dense_search(start, end, lo, hi, 4001)  # within 11 * 6 / 4000 m of the minimum
    assert np.all(got <= dense + 1e-12) and np.all(dense - got < 0.02)
    assert (got == 0.0).sum() > 200 and (got > 1.0).sum() > 200
    np.testing.assert_array_equal(got, segments(start, end, lo, hi, uncompiled(segment_box_distance)))


def test_segment_matches_coal(rng: np.random.Generator, coal_segment_box_distance) -> None:
    start, end, lo, hi = _random_cases(rng, 300)
    got = segments(start, end, lo, hi)
    checked = 0
    for i in range(len(start)):
        if np.linalg.norm(end[i] - start[i]) < 1e-9:
            continue
        assert coal_segment_box_distance(start[i], end[i], lo[i], hi[i]) == pytest.approx(got[i], abs=1e-7)
        checked += 1
    assert checked > 200


# -- the outer boom: segments from above the centre of the top face -------------------------------
A_X, A_Y, C = 1.2, 0.8, 4.7  # the grown container's half widths and the tip's height above it [m]


@pytest.mark.parametrize(("offset", "expected"), [
    ((3.0, -2.0, 1.5), C),                        # the knuckle above the tip: the start is the nearest point
    ((3.0, 2.0, 0.0), C),                         # level with the tip
    ((0.0, 0.0, 0.0), C),                         # a point
    ((0.5, -0.3, -C - 2.0), 0.0),                 # through the top face
    # ends level with the top face, 3 m beside it: nearest to the edge x = a_x, z = 0 (a 2-D point-line distance)
    ((A_X + 3.0, 0.0, -C), 3.0 * C / math.hypot(A_X + 3.0, C)),
    ((2.0 * A_X, 0.0, -2.0 * C), 0.0),            # through the edge x = a_x of the top face (at u = 1 / 2)
    ((0.0, 1.5 * A_Y, -1.5 * C), 0.0),            # through the edge y = a_y (at u = 2 / 3)
])
def test_overhead_hand_values(offset, expected) -> None:
    assert overhead_segment_box_distance(*offset, A_X, A_Y, C) == pytest.approx(expected, abs=1e-12)


def test_overhead_oblique_hand_value() -> None:
    """From (0, 0, 1) by (4, 0, -2) to the box [-1, 1]^2 x [-depth, 0]: the edge x = 1, z = 0 at u = 0.3."""
    assert overhead_segment_box_distance(4.0, 0.0, -2.0, 1.0, 1.0, 1.0) == pytest.approx(math.sqrt(0.2), abs=1e-12)


def test_overhead_matches_the_generic_distance_coal_and_the_uncompiled_kernel(
        rng: np.random.Generator, coal_segment_box_distance) -> None:
    n = 2000
    offset = rng.uniform(-15.0, 15.0, (n, 3))
    offset[:, 2] -= 5.0  # mostly down, as the outer boom from the tip
    offset[: n // 10] = np.round(offset[: n // 10])  # some on the slabs' and the face's planes
    offset[n // 10: n // 5, 0] = 0.0
    offset[n // 5: n // 4, 2] = 0.0
    offset[n // 4: n // 2, :2] *= 0.1  # steep: many through the top face
    got = np.array([overhead_segment_box_distance(*row, A_X, A_Y, C) for row in offset])
    start = np.array([0.0, 0.0, C])
    for depth in (0.0, 2.6, 40.0):  # the bottom face never matters
        lo, hi = np.array([-A_X, -A_Y, -depth]), np.array([A_X, A_Y, 0.0])
        generic = np.array([segment_box_distance(*start, *row, lo, hi) for row in offset])
        np.testing.assert_allclose(got, generic, rtol=0, atol=1e-12)
    py = [uncompiled(overhead_segment_box_distance)(*row, A_X, A_Y, C) for row in offset]
    np.testing.assert_array_equal(got, py)
    assert (got == 0.0).sum() > 100 and (got == C).sum() > 100 and ((got > 0) & (got < C)).sum() > 500
    lo, hi = np.array([-A_X, -A_Y, -2.6]), np.array([A_X, A_Y, 0.0])
    for i in range(0, n, 20):
        if np.linalg.norm(offset[i]) > 1e-9:
            ref = coal_segment_box_distance(start, start + offset[i], lo, hi)
            # coal's GJK stops within about 5e-8 of the segment's length (up to 26 m here; a dense search of
            # the worst row agrees with ours to 3e-12)
            assert got[i] == pytest.approx(ref, abs=5e-8 * max(1.0, float(np.linalg.norm(offset[i]))))
