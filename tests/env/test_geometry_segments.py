"""The axis-major points-to-boxes distance of the vector step (the segment distances: test_segment_distance.py)."""

from __future__ import annotations

import numpy as np

from robocrane.env.geometry import point_box_distance_scalar, points_boxes_min_distance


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
