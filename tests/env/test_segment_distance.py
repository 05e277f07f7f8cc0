"""The exact segment-to-box distance of the booms' lidar, against hand values, a dense search and coal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.env.segment_distance import segment_box_distance, segment_box_distance_scalar

UNIT = ((-1.0, -1.0, -1.0), (1.0, 1.0, 1.0))


@pytest.mark.parametrize(("start", "end", "expected"), [
    ((0.0, 0.0, 5.0), (0.0, 0.0, 10.0), 4.0),                 # straight above: the near end
    ((3.0, -5.0, 0.0), (3.0, 5.0, 0.0), 2.0),                 # passing beside a face
    ((3.0, 3.0, -5.0), (3.0, 3.0, 5.0), math.sqrt(8.0)),      # passing an edge
    ((2.0, 0.0, 4.0), (4.0, 0.0, 2.0), math.sqrt(8.0)),      # oblique, x + z = 6: (3, 3) to the edge x = z = 1
    ((-5.0, 0.0, 0.0), (5.0, 0.0, 0.0), 0.0),                 # through the box
    ((0.5, 0.5, 0.5), (0.5, 0.5, 0.5), 0.0),                  # a point inside
    ((4.0, 5.0, 1.0), (4.0, 5.0, 1.0), 5.0),                  # a point outside: 3, 4, 0
])
def test_hand_values(start, end, expected) -> None:
    lo, hi = UNIT
    got = segment_box_distance_scalar(start, end, lo, hi)
    assert got == pytest.approx(expected, abs=1e-12)
    batch = segment_box_distance(np.array([start]), np.array([end]), np.array([lo]), np.array([hi]))
    assert batch[0] == pytest.approx(expected, abs=1e-12)


def _random_cases(rng: np.random.Generator, n: int) -> tuple[np.ndarray, ...]:
    start = rng.uniform(-3, 3, (n, 3))
    end = rng.uniform(-3, 3, (n, 3))
    end[: n // 10, 0] = start[: n // 10, 0]  # segments parallel to a face
    end[n // 10: n // 8, 1:] = start[n // 10: n // 8, 1:]  # along an axis
    end[n // 8: n // 6] = start[n // 8: n // 6]  # points
    center = rng.uniform(-1, 1, (n, 3))
    half = rng.uniform(0.1, 1.5, (n, 3))
    return start, end, center - half, center + half


def test_matches_a_dense_search_and_the_scalar_twin(rng: np.random.Generator) -> None:
    start, end, lo, hi = _random_cases(rng, 1500)
    got = segment_box_distance(start, end, lo, hi)
    t = np.linspace(0.0, 1.0, 20001)
    p = start[:, None, :] + t[None, :, None] * (end - start)[:, None, :]
    gap = p - np.clip(p, lo[:, None, :], hi[:, None, :])
    dense = np.sqrt((gap * gap).sum(axis=2)).min(axis=1)  # an upper bound, within 1e-4 m of the minimum
    assert np.all(got <= dense + 1e-12) and np.all(dense - got < 1e-4)
    assert (got == 0.0).sum() > 50 and (got > 0.5).sum() > 300
    scalar = [segment_box_distance_scalar(tuple(a), tuple(b), tuple(c), tuple(d))
              for a, b, c, d in zip(start.tolist(), end.tolist(), lo.tolist(), hi.tolist(), strict=True)]
    np.testing.assert_allclose(scalar, got, rtol=0, atol=1e-12)


def test_matches_coal(rng: np.random.Generator, coal_segment_box_distance) -> None:
    start, end, lo, hi = _random_cases(rng, 300)
    got = segment_box_distance(start, end, lo, hi)
    checked = 0
    for i in range(len(start)):
        if np.linalg.norm(end[i] - start[i]) < 1e-9:
            continue
        assert coal_segment_box_distance(start[i], end[i], lo[i], hi[i]) == pytest.approx(got[i], abs=1e-7)
        checked += 1
    assert checked > 200


def test_empty() -> None:
    assert segment_box_distance(*(np.zeros((0, 3)),) * 4).shape == (0,)
