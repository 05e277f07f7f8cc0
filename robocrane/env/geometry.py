"""Exact distances between axis-aligned boxes, vectorized in numpy, with scalar twins for one environment.

Every obstacle of a site and the carried container are boxes aligned with the site axes (the load
rotator holds the container's yaw, and the site files place everything on the site grid), so the
distance between two of them is exact and cheap: for boxes ``A`` and ``B`` it is the distance from
the centre of ``A`` to ``B`` grown by the half sizes of ``A`` (their Minkowski difference),

    d(A, B) = || max(0, |c_A - c_B| - (h_A + h_B)) ||    (per axis, then the Euclidean norm).

It is 0 for touching or overlapping boxes (no penetration depth is needed: contact ends the episode).
A box is stored as ``lo``/``hi`` corner arrays of shape ``(..., 3)`` [m].

The crane's booms are segments swept by an axis-aligned cube of half width ``r``; their distances to the
container are in :mod:`robocrane.env.segment_distance`.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

__all__ = [
    "box_box_distance",
    "point_box_distance",
    "merge_boxes",
    "points_boxes_min_distance",
]


def point_box_distance(points: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Euclidean distance [m] from points to boxes, 0 inside; broadcasts ``(..., 3)`` against ``(..., 3)``."""
    gap = np.maximum(lo - points, points - hi)
    np.maximum(gap, 0.0, out=gap)
    return np.sqrt(np.einsum("...k,...k->...", gap, gap))


def box_box_distance(center_a: FloatArray, half_a: FloatArray, lo_b: FloatArray, hi_b: FloatArray) -> FloatArray:
    """Exact distance [m] between axis-aligned boxes ``A`` (centre, half sizes) and ``B`` (corners), 0 on contact.

    All arguments broadcast against each other on their leading axes; the last axis has 3 entries.
    """
    return point_box_distance(center_a, lo_b - half_a, hi_b + half_a)


def points_boxes_min_distance(points_t: FloatArray, lo_t: FloatArray, hi_t: FloatArray) -> FloatArray:
    """Distance [m] from each of N points to the nearest of its M boxes, axis-major; 0 inside.

    Args:
        points_t: Points ``(3, N)`` [m].
        lo_t: Lower box corners ``(3, M, N)`` [m] (box ``j`` of point ``i`` at ``[:, j, i]``).
        hi_t: Upper box corners ``(3, M, N)`` [m].

    Returns:
        ``(N,)`` distances; the squares are summed x, y, z as in :func:`point_box_distance_scalar`. With
        N innermost every numpy call runs over contiguous rows (the vector step's lidar, M about 15).
    """
    centre = points_t[:, None, :]
    gap = lo_t - centre
    np.maximum(gap, centre - hi_t, out=gap)
    np.maximum(gap, 0.0, out=gap)
    gap *= gap
    sq = gap[0] + gap[1]
    sq += gap[2]
    out: FloatArray = np.sqrt(sq.min(axis=0))
    return out


def point_box_distance_scalar(x: float, y: float, z: float, box: tuple[float, ...]) -> float:
    """Scalar twin of :func:`point_box_distance`: ``box = (x_lo, y_lo, z_lo, x_hi, y_hi, z_hi)`` [m]."""
    gx = max(box[0] - x, x - box[3], 0.0)
    gy = max(box[1] - y, y - box[4], 0.0)
    gz = max(box[2] - z, z - box[5], 0.0)
    return math.sqrt(gx * gx + gy * gy + gz * gz)


def merge_boxes(lo: FloatArray, hi: FloatArray, *, tol: float = 1e-9) -> tuple[FloatArray, FloatArray]:
    """Merge boxes whose union is exactly one box, until no pair merges; the union of the set is unchanged.

    Two boxes merge when they share their extent on two axes and touch or overlap on the third. The
    distance from any box to the set is a minimum over its members, so it is the same before and after.

    Args:
        lo: Lower corners ``(n, 3)`` [m].
        hi: Upper corners ``(n, 3)`` [m].
        tol: Tolerance on equal coordinates [m].

    Returns:
        The merged ``(lo, hi)`` with ``m <= n`` rows, in a deterministic order.
    """
    boxes = [(tuple(a), tuple(b)) for a, b in zip(lo.tolist(), hi.tolist(), strict=True)]
    merged = True
    while merged:
        merged = False
        for i in range(len(boxes)):
            for j in range(i + 1, len(boxes)):
                union = _union_if_box(boxes[i], boxes[j], tol)
                if union is not None:
                    boxes[i] = union
                    del boxes[j]
                    merged = True
                    break
            if merged:
                break
    out_lo = np.array([b[0] for b in boxes], dtype=np.float64).reshape(-1, 3)
    out_hi = np.array([b[1] for b in boxes], dtype=np.float64).reshape(-1, 3)
    return out_lo, out_hi


def _union_if_box(a: tuple[tuple[float, ...], tuple[float, ...]], b: tuple[tuple[float, ...], tuple[float, ...]],
                  tol: float) -> tuple[tuple[float, ...], tuple[float, ...]] | None:
    (alo, ahi), (blo, bhi) = a, b
    same = [abs(alo[k] - blo[k]) <= tol and abs(ahi[k] - bhi[k]) <= tol for k in range(3)]
    if sum(same) < 2:
        return None
    if all(same):
        return a
    axis = same.index(False)
    if blo[axis] > ahi[axis] + tol or alo[axis] > bhi[axis] + tol:
        return None
    new_lo = list(alo)
    new_hi = list(ahi)
    new_lo[axis] = min(alo[axis], blo[axis])
    new_hi[axis] = max(ahi[axis], bhi[axis])
    return tuple(new_lo), tuple(new_hi)
