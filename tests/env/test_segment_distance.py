"""The exact segment-to-box distances of the booms' lidar, against hand values, a dense search and coal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.env.segment_distance import (
    overhead_segment_box_distance,
    overhead_segment_box_distance_scalar,
    segment_box_distance,
    segment_box_distance_axis_major,
    segment_box_distance_scalar,
    segment_box_gap,
)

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


def _dense_search(start: np.ndarray, end: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                  samples: int) -> np.ndarray:
    """Smallest distance over ``samples`` evenly spaced points of each segment (an upper bound of the minimum)."""
    t = np.linspace(0.0, 1.0, samples)
    p = start[:, None, :] + t[None, :, None] * (end - start)[:, None, :]
    gap = p - np.clip(p, lo[:, None, :], hi[:, None, :])
    out: np.ndarray = np.sqrt((gap * gap).sum(axis=2)).min(axis=1)
    return out


def test_matches_a_dense_search_and_the_scalar_twin(rng: np.random.Generator) -> None:
    start, end, lo, hi = _random_cases(rng, 1500)
    got = segment_box_distance(start, end, lo, hi)
    # the squared distance is convex along the segment: its minimiser lies within one step of the best of
    # 1001 points, and 1001 points on those two steps come within 1e-6 of it (1e-6 |D| < 1.1e-5 m)
    coarse = np.linspace(0.0, 1.0, 1001)
    p = start[:, None, :] + coarse[None, :, None] * (end - start)[:, None, :]
    gap = p - np.clip(p, lo[:, None, :], hi[:, None, :])
    best = coarse[np.argmin((gap * gap).sum(axis=2), axis=1)][:, None]
    a = np.clip(best - 1e-3, 0.0, 1.0)
    b = np.clip(best + 1e-3, 0.0, 1.0)
    step = end - start
    dense = _dense_search(start + a * step, start + b * step, lo, hi, 1001)
    assert np.all(got <= dense + 1e-12) and np.all(dense - got < 2e-5)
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


@pytest.mark.parametrize(("start", "end", "expected"), [
    ((-5.0, 0.0, 1.0), (5.0, 0.0, 1.0), 0.0),                 # sliding on the top face
    ((-5.0, 3.0, 1.0), (5.0, 3.0, 1.0), 2.0),                 # parallel to the top face's plane, beside it
    ((1.0, 1.0, 3.0), (1.0, 1.0, 1.0), 0.0),                  # down onto a corner
    ((1.0, 2.0, 3.0), (1.0, 2.0, -3.0), 1.0),                 # down along the plane x = 1, beside y = 1
    ((3.0, 0.0, 0.0), (1.0, 0.0, 0.0), 0.0),                  # ends on a face
])
def test_hand_values_on_faces(start, end, expected) -> None:
    """Axes that do not move and segments on a face's plane: the 0 / 0 ratios of the batched minimiser."""
    lo, hi = UNIT
    assert segment_box_distance_scalar(start, end, lo, hi) == pytest.approx(expected, abs=1e-12)
    for a, b in ((start, end), (end, start)):
        batch = segment_box_distance(np.array([a]), np.array([b]), np.array([lo]), np.array([hi]))
        assert batch[0] == pytest.approx(expected, abs=1e-12)


def test_grid_cases_match_the_scalar_twin_and_a_dense_search(rng: np.random.Generator) -> None:
    """Integer corners and ends: many axes at rest, ends on faces and ties between breakpoints."""
    n = 3000
    start = rng.integers(-3, 4, (n, 3)).astype(float)
    end = rng.integers(-3, 4, (n, 3)).astype(float)
    lo = rng.integers(-2, 1, (n, 3)).astype(float)
    hi = lo + rng.integers(0, 3, (n, 3))  # some boxes flat on an axis
    got = segment_box_distance(start, end, lo, hi)
    scalar = [segment_box_distance_scalar(tuple(a), tuple(b), tuple(c), tuple(d))
              for a, b, c, d in zip(start.tolist(), end.tolist(), lo.tolist(), hi.tolist(), strict=True)]
    np.testing.assert_allclose(got, scalar, rtol=0, atol=1e-12)
    dense = _dense_search(start, end, lo, hi, 4001)  # within 11 * 6 / 4000 m of the minimum
    assert np.all(got <= dense + 1e-12) and np.all(dense - got < 0.02)
    assert (got == 0.0).sum() > 200 and (got > 1.0).sum() > 200


def test_axis_major_takes_one_box_for_all(rng: np.random.Generator) -> None:
    start, end, lo, hi = _random_cases(rng, 200)
    lo[:], hi[:] = lo[0], hi[0]
    one = np.stack((lo[0], hi[0]))[:, :, None]  # (2, 3, 1)
    got = segment_box_distance_axis_major(start.T.copy(), (end - start).T.copy(), one)
    np.testing.assert_array_equal(got, segment_box_distance(start, end, lo, hi))
    gap = segment_box_gap(start.T.copy(), (end - start).T.copy(), one)
    np.testing.assert_allclose(np.sqrt((gap * gap).sum(axis=0)), got, rtol=0, atol=1e-15)


# -- the outer boom: segments from above the centre of the top face -------------------------------
A_X, A_Y, C = 1.2, 0.8, 4.7  # the grown container's half widths and the tip's height above it [m]


def _overhead_reference(offset: np.ndarray, depth: float) -> np.ndarray:
    """The same distances by the generic batched function, with the box's depth explicit."""
    n = offset.shape[1]
    start = np.tile([[0.0], [0.0], [C]], (1, n))
    bounds = np.array([[-A_X, -A_Y, -depth], [A_X, A_Y, 0.0]])[:, :, None]
    return segment_box_distance_axis_major(start, offset, bounds)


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
    got = overhead_segment_box_distance(np.array(offset)[:, None], A_X, A_Y, C)
    assert got[0] == pytest.approx(expected, abs=1e-12)
    assert overhead_segment_box_distance_scalar(*offset, A_X, A_Y, C) == pytest.approx(expected, abs=1e-12)


def test_overhead_oblique_hand_value() -> None:
    """From (0, 0, 1) by (4, 0, -2) to the box [-1, 1]^2 x [-depth, 0]: the edge x = 1, z = 0 at u = 0.3."""
    got = overhead_segment_box_distance(np.array([[4.0], [0.0], [-2.0]]), 1.0, 1.0, 1.0)
    assert got[0] == pytest.approx(math.sqrt(0.2), abs=1e-12)  # gaps 0.2 (x) and 0.4 (z)


def test_overhead_matches_the_generic_distance_coal_and_its_scalar_twin(
        rng: np.random.Generator, coal_segment_box_distance) -> None:
    n = 2000
    offset = rng.uniform(-15.0, 15.0, (3, n))
    offset[2] -= 5.0  # mostly down, as the outer boom from the tip
    offset[:, : n // 10] = np.round(offset[:, : n // 10])  # some on the slabs' and the face's planes
    offset[0, n // 10: n // 5] = 0.0
    offset[2, n // 5: n // 4] = 0.0
    offset[:2, n // 4: n // 2] *= 0.1  # steep: many through the top face
    got = overhead_segment_box_distance(offset, A_X, A_Y, C)
    for depth in (0.0, 2.6, 40.0):  # the bottom face never matters
        np.testing.assert_allclose(got, _overhead_reference(offset, depth), rtol=0, atol=1e-12)
    scalar = [overhead_segment_box_distance_scalar(*row, A_X, A_Y, C) for row in offset.T.tolist()]
    np.testing.assert_array_equal(got, scalar)  # the same operations in the same order
    assert (got == 0.0).sum() > 100 and (got == C).sum() > 100 and ((got > 0) & (got < C)).sum() > 500
    start = np.array([0.0, 0.0, C])
    lo, hi = np.array([-A_X, -A_Y, -2.6]), np.array([A_X, A_Y, 0.0])
    for i in range(0, n, 20):
        if np.linalg.norm(offset[:, i]) > 1e-9:
            ref = coal_segment_box_distance(start, start + offset[:, i], lo, hi)
            assert got[i] == pytest.approx(ref, abs=1e-7)
