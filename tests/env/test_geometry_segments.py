"""The batched segment-to-box distance (more cases) and the axis-major points-to-boxes distance."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.env.geometry import point_box_distance_scalar, points_boxes_min_distance
from robocrane.env.segment_distance import segment_box_distance, segment_box_distance_scalar


def _cases(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    start = rng.uniform(-3, 3, (n, 3))
    end = rng.uniform(-3, 3, (n, 3))
    end[: n // 10, 0] = start[: n // 10, 0]  # parallel to a pair of faces
    end[n // 10: n // 8, 1:] = start[n // 10: n // 8, 1:]  # along an axis
    end[n // 8: n // 6] = start[n // 8: n // 6]  # points
    center = rng.uniform(-1, 1, (n, 3))
    half = rng.uniform(0.1, 1.5, (n, 3))
    return start, end, center - half, center + half


def test_hand_values() -> None:
    lo, hi = np.array([[-1.0, -1.0, -1.0]] * 7), np.array([[1.0, 1.0, 1.0]] * 7)
    start = np.array([[0.0, 0.0, 5.0], [3.0, 3.0, -5.0], [2.0, 0.0, 4.0], [-5.0, 0.0, 0.0], [4.0, 5.0, 1.0],
                      [1.0, -3.0, 0.0], [1.0, 3.0, 0.0]])
    end = np.array([[0.0, 0.0, 10.0], [3.0, 3.0, 5.0], [4.0, 0.0, 2.0], [5.0, 0.0, 0.0], [4.0, 5.0, 1.0],
                    [1.0, 3.0, 0.0], [1.0, 3.0, 0.0]])
    # above a face: the near end at 4; beside an edge: sqrt(8); oblique x + z = 6: (3, 3) to the edge x = z = 1;
    # through the box; a point beside it (3, 4, 0); across a face in its plane (0 / 0 crossings); a point in
    # a face's plane, 2 beyond the box
    expected = [4.0, math.sqrt(8.0), math.sqrt(8.0), 0.0, 5.0, 0.0, 2.0]
    np.testing.assert_allclose(segment_box_distance(start, end, lo, hi), expected, rtol=0, atol=1e-12)


def test_equals_the_scalar_twin_and_a_dense_search(rng: np.random.Generator) -> None:
    start, end, lo, hi = _cases(rng, 800)
    got = segment_box_distance(start, end, lo, hi)
    scalar = [segment_box_distance_scalar(tuple(a), tuple(b), tuple(c), tuple(d))
              for a, b, c, d in zip(start.tolist(), end.tolist(), lo.tolist(), hi.tolist(), strict=True)]
    np.testing.assert_allclose(got, scalar, rtol=0, atol=1e-12)
    t = np.linspace(0.0, 1.0, 20001)[:, None, None]
    for i in range(0, 300, 100):  # the first 300 (parallel, axis-aligned and point cases among them)
        rows = slice(i, i + 100)
        p = start[rows] + t * (end - start)[rows]
        gap = p - np.clip(p, lo[rows], hi[rows])
        dense = np.sqrt((gap * gap).sum(axis=2)).min(axis=0)  # an upper bound within 1e-4 m of the minimum
        assert np.all(got[rows] <= dense + 1e-12) and np.all(dense - got[rows] < 1e-4)
    assert (got == 0.0).sum() > 30 and (got > 0.5).sum() > 150


def test_matches_coal(rng: np.random.Generator) -> None:
    coal = pytest.importorskip("coal")
    start, end, lo, hi = _cases(rng, 300)
    got = segment_box_distance(start, end, lo, hi)
    checked = 0
    for i in range(len(start)):
        length = float(np.linalg.norm(end[i] - start[i]))
        if length < 1e-9:
            continue
        axis = (end[i] - start[i]) / length
        x = np.cross(axis, [1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.cross(axis, [0.0, 1.0, 0.0])
        x /= np.linalg.norm(x)
        rot = np.column_stack([x, np.cross(axis, x), axis])
        ref = coal.distance(coal.Capsule(1e-9, length), coal.Transform3s(rot, (start[i] + end[i]) / 2),
                            coal.Box(*(hi[i] - lo[i])), coal.Transform3s(np.eye(3), (lo[i] + hi[i]) / 2),
                            coal.DistanceRequest(), coal.DistanceResult())
        assert max(ref, 0.0) == pytest.approx(got[i], abs=1e-7)
        checked += 1
    assert checked > 200


def test_empty() -> None:
    assert segment_box_distance(*(np.zeros((0, 3)),) * 4).shape == (0,)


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
