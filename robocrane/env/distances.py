"""Exact distances between axis-aligned boxes, points and segments: the container's lidar and the booms' check.

Every obstacle of a site and the carried container are boxes aligned with the site axes (the load rotator
holds the container's yaw, and the site files place everything on the site grid), so the distance between two
of them is exact and cheap: for boxes ``A`` and ``B`` it is the distance from the centre of ``A`` to ``B``
grown by the half sizes of ``A`` (their Minkowski difference),

    d(A, B) = || max(0, |c_A - c_B| - (h_A + h_B)) ||    (per axis, then the Euclidean norm),

0 for touching or overlapping boxes (no penetration depth is needed: contact ends the episode).

The booms are segments swept by an axis-aligned cube of half width ``r``: a boom is at distance ``d`` from a
box exactly when its axis segment is at distance ``d`` from the box grown by ``r`` (the cube is symmetric).
For the segment ``P(u) = S + u D``, ``u`` in [0, 1], the squared distance ``f(u) = sum_a g_a(u)^2`` with
``g_a = P_a - clip(P_a, lo_a, hi_a)`` is convex and piecewise quadratic; its half-derivative
``phi(u) = sum_a g_a(u) D_a`` is non-decreasing and piecewise linear, so the minimiser is the first zero of
``phi`` on [0, 1], found on the piece between two breakpoints (an axis entering or leaving its slab) where
``phi`` changes sign (:func:`segment_box_distance`). The outer boom starts right above the centre of the
container's top face, which gives it a closed form (:func:`overhead_segment_box_distance`).

Every function is one scalar ``@njit`` kernel; tests check them against coal and a dense search.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from numba import njit

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

__all__ = ["box_distances", "merge_boxes", "nearest_box_distance", "overhead_segment_box_distance",
           "point_box_distance", "segment_box_distance"]

_TINY = 1e-300  # added to a weight: a ratio 0 / 0 comes out as 0, not nan


@njit(cache=True)
def point_box_distance(x, y, z, lo, hi):
    """Euclidean distance [m] from the point (x, y, z) to the box ``[lo, hi]`` (3-vectors), 0 inside."""
    gx = max(lo[0] - x, x - hi[0], 0.0)
    gy = max(lo[1] - y, y - hi[1], 0.0)
    gz = max(lo[2] - z, z - hi[2], 0.0)
    return math.sqrt(gx * gx + gy * gy + gz * gz)


@njit(cache=True)
def nearest_box_distance(x, y, z, lo, hi, n, bound):
    """Distance [m] from the point (x, y, z) to the nearest of the boxes ``[lo[j], hi[j]]``, ``j < n`` (rows of
    ``(m, 3)`` arrays), when it is below ``bound``; else ``bound``.

    A box whose gap along x alone is at least the nearest distance so far is skipped: its distance cannot be
    smaller. The answer is the minimum over every box, the same as without the skipping.
    """
    best = bound
    for j in range(n):
        if max(lo[j, 0] - x, x - hi[j, 0]) >= best:
            continue
        best = min(best, point_box_distance(x, y, z, lo[j], hi[j]))
    return best


@njit(cache=True)
def box_distances(centers, half, lo, hi, out):
    """Exact distances [m] between boxes ``(centers[i], half)`` and ``[lo[i], hi[i]]``, all ``(n, 3)``, into ``out``.

    Box ``A`` against box ``B`` is the centre of ``A`` against ``B`` grown by the half sizes of ``A``.
    """
    grown_lo, grown_hi = np.empty(3), np.empty(3)
    for i in range(centers.shape[0]):
        for a in range(3):
            grown_lo[a] = lo[i, a] - half[a]
            grown_hi[a] = hi[i, a] + half[a]
        out[i] = point_box_distance(centers[i, 0], centers[i, 1], centers[i, 2], grown_lo, grown_hi)
    return out


@njit(cache=True)
def _phi(s, d, lo, hi, t):
    """The half-derivative ``phi(t) = sum_a g_a(t) D_a`` of the squared distance (module docstring)."""
    out = 0.0
    for a in range(3):
        p = s[a] + t * d[a]
        out += (p - min(max(p, lo[a]), hi[a])) * d[a]
    return out


@njit(cache=True)
def segment_box_distance(sx, sy, sz, dx, dy, dz, lo, hi):
    """Exact distance [m] from the segment ``S -> S + D`` to the box ``[lo, hi]``, 0 on contact.

    ``phi`` is linear between breakpoints (``u`` where an axis enters or leaves its slab), so its first zero
    lies between the last breakpoint (or 0) where ``phi < 0`` and the first (or 1) where ``phi >= 0``: on
    that piece ``phi(u) = A u + B``, ``A = sum D_a^2`` and ``B = sum (S_a - bound_a) D_a`` over the axes
    outside their slab there, and the minimiser is ``-B / A``.
    """
    s, d = (sx, sy, sz), (dx, dy, dz)
    if _phi(s, d, lo, hi, 0.0) >= 0.0:
        best = 0.0
    elif _phi(s, d, lo, hi, 1.0) < 0.0:
        best = 1.0
    else:
        below, above = 0.0, 1.0  # phi(below) < 0 <= phi(above), no breakpoint between them at the end
        for a in range(3):
            if d[a] == 0.0:
                continue
            for bound in (lo[a], hi[a]):
                t = (bound - s[a]) / d[a]
                if below < t < above:
                    if _phi(s, d, lo, hi, t) < 0.0:
                        below = t
                    else:
                        above = t
        mid = 0.5 * (below + above)
        slope = offset = 0.0
        for a in range(3):
            p = s[a] + mid * d[a]
            if p < lo[a] or p > hi[a]:
                slope += d[a] * d[a]
                offset += (s[a] - (lo[a] if p < lo[a] else hi[a])) * d[a]
        best = min(max(-offset / slope, below), above) if slope > 0.0 else below  # (0: rounding at a face)
    return point_box_distance(sx + best * dx, sy + best * dy, sz + best * dz, lo, hi)


@njit(cache=True)
def overhead_segment_box_distance(ox, oy, oz, half_x, half_y, height):
    """Exact distance [m] to the box ``[-a_x, a_x] x [-a_y, a_y] x [-depth, 0]`` of a segment from ``(0, 0, c)``.

    The segment starts at height ``c = height > 0`` right above the centre of the top face and ends ``(ox,
    oy, oz)`` from there (the outer boom: from the tip above the hook to the knuckle). With ``u`` in [0, 1],
    ``e = |o_x|, |o_y|`` and ``w = -o_z``, the point is inside the slabs of x and y up to ``u = a / e`` and
    above the top face up to ``u = c / w``, where ``phi`` is already ``>= 0``: the bottom face never
    matters, and ``phi(u) = -w (c - w u) + sum_a max(0, e_a^2 u - e_a a_a)`` is the maximum over the subsets
    ``S`` of {x, y} of ``A_S u - B_S`` (``A_S = w^2 + sum_S e_a^2``, ``B_S = w c + sum_S e_a a_a``). Its root
    is the smallest ``B_S / A_S``; the minimiser is it clipped to [0, 1]. A knuckle not below the tip gives
    a root ``<= 0``: ``u = 0`` and the distance ``c``.
    """
    e_x, e_y = abs(ox), abs(oy)
    b0, b1, b2 = oz * -height, e_x * half_x, e_y * half_y
    a0, a1, a2 = oz * oz + _TINY, e_x * e_x, e_y * e_y
    u = min(b0 / a0, (b0 + b1) / (a0 + a1), (b0 + b2) / (a0 + a2), (b0 + (b1 + b2)) / (a0 + (a1 + a2)))
    u = min(max(u, 0.0), 1.0)
    g_z = max(oz * u + height, 0.0)
    g_x = max(e_x * u - half_x, 0.0)
    g_y = max(e_y * u - half_y, 0.0)
    return math.sqrt(g_z * g_z + g_x * g_x + g_y * g_y)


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
