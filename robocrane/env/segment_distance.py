"""Exact distance from a segment to an axis-aligned box (the booms to the container, for the lidar).

For the segment ``P(u) = S + u D``, ``u`` in [0, 1], and the box ``[lo, hi]``, the squared distance
``f(u) = sum_a g_a(u)^2`` with ``g_a = P_a - clip(P_a, lo_a, hi_a)`` is convex and piecewise quadratic;
its half-derivative ``phi(u) = sum_a g_a(u) D_a`` is non-decreasing and piecewise linear. The minimiser on
[0, 1] is the smallest root of ``phi`` (over all ``u``) clipped to [0, 1], and the distance is
``sqrt(f(u*))``. A boom swept by a cube of half width ``r`` is at distance ``d`` from a box exactly when
its axis segment is at distance ``d`` from the box grown by ``r`` (the cube is symmetric).

The batched function finds the root without a search. An axis with ``D_a != 0`` is inside its slab for
``u`` in ``[t1_a, t2_a]`` (the two face crossings, sorted), so with ``w_a = D_a^2``

    phi(u) = sum_a w_a max(u - t2_a, 0) - sum_a w_a max(t1_a - u, 0).

A sum of positive parts is a maximum over subsets, ``sum_a max(x_a, 0) = max_S sum_(a in S) x_a``, so
``phi(u) >= 0`` exactly when some ``S`` has ``sum_S w_a (u - t2_a) >= sum_T w_a (t1_a - u)`` for every
``T``. The ``T`` disjoint from ``S`` suffice: the test with them still implies ``phi(u) >= 0``, since
moving the terms of the axes of ``S`` out of the right side leaves each of them with
``w_a (u - t2_a) + w_a max(t1_a - u, 0) <= w_a max(u - t2_a, 0)`` on the left. Each inequality reads
``u >= r(S, T) = (sum_S w_a t2_a + sum_T w_a t1_a) / sum_(S+T) w_a``, so the smallest root is
``min_S max_T r(S, T)``: 27 disjoint pairs, 22 once ``S = {}`` keeps only the single axes (its ratios
are weighted means of ``t1``, never above the largest). The products ``w_a t1_a`` and ``w_a t2_a`` are
the smaller and the larger of ``D_a (lo_a - S_a)`` and ``D_a (hi_a - S_a)``, so nothing is divided by
``D_a``. An axis with ``D_a = 0`` has no crossing; a pair whose axes all have ``D_a = 0`` stands for no
condition (``r = -inf``) and comes out as ``0`` (every weight gets 1e-300 added, which changes no weight
above 1e-284): that can raise a group's maximum only to 0, which leaves the root clipped to [0, 1] as
it was. The scalar twin walks the breakpoints instead.
Tests check both against coal, a dense search and each other.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from robocrane.env.geometry import FloatArray

__all__ = ["overhead_segment_box_distance", "overhead_segment_box_distance_scalar", "segment_box_distance",
           "segment_box_distance_axis_major", "segment_box_distance_scalar"]

_TINY = 1e-300  # added to the weights: a ratio 0 / 0 comes out as 0, not nan
_BLOCK = 1024  # columns per product of segment_box_gap: (32, 6) x (6, 1024) stays on one thread


def _pair_selection() -> tuple[FloatArray, FloatArray]:
    """The pairs (S, T) as 0/1 rows: ``(32, 6)`` over ``(w t2, w t1)`` per axis (numerators), ``(32, 3)`` over ``w``.

    8 groups of 4 (one per ``S``, each ``T`` disjoint from it; short groups repeat their last pair,
    which leaves the group's maximum as it is); ``S = {}`` holds the three single axes.
    """
    num, den = [], []
    for size in range(4):
        for s in itertools.combinations(range(3), size):
            rest = [a for a in range(3) if a not in s]
            ts = [(a,) for a in rest] if not s else \
                [t for k in range(len(rest) + 1) for t in itertools.combinations(rest, k)]
            ts += [ts[-1]] * (4 - len(ts))
            for t in ts:
                num.append([float(a in s) for a in range(3)] + [float(a in t) for a in range(3)])
                den.append([float(a in s or a in t) for a in range(3)])
    return np.array(num), np.array(den)


_PAIRS_NUM, _PAIRS_DEN = _pair_selection()


def segment_box_distance(start: FloatArray, end: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Exact distances [m] from segments ``start -> end`` to boxes ``[lo, hi]``, all ``(N, 3)``; 0 on contact.

    The ``(N, 3)`` entry point of :func:`segment_box_distance_axis_major`.
    """
    return segment_box_distance_axis_major(np.ascontiguousarray(start.T), np.ascontiguousarray((end - start).T),
                                           np.stack((lo.T, hi.T)))


def segment_box_distance_axis_major(start: FloatArray, step: FloatArray, bounds: FloatArray) -> FloatArray:
    """Exact distances [m] from segments ``start -> start + step`` to boxes, axis-major; 0 on contact.

    Args:
        start: Segment starts ``(3, N)`` [m].
        step: Segment end minus start ``(3, N)`` [m].
        bounds: The boxes' lower and upper corners ``(2, 3, N)``, or ``(2, 3, 1)`` for one box [m].
    """
    gap = segment_box_gap(start, step, bounds)
    gap *= gap
    sq = gap[0] + gap[1]  # x, y, z: as the scalar twin
    sq += gap[2]
    out: FloatArray = np.sqrt(sq, out=sq)
    return out


def segment_box_gap(start: FloatArray, step: FloatArray, bounds: FloatArray,
                    out: FloatArray | None = None) -> FloatArray:
    """The closest point of each segment minus its nearest point of the box, ``(3, N)`` [m] (its norm is the distance).

    The minimiser of the module docstring: ``min_S max_T r(S, T)`` clipped to [0, 1]. Arguments as
    :func:`segment_box_distance_axis_major`; ``out`` receives the result when given.
    """
    n = start.shape[1]
    if n > _BLOCK:  # in blocks: numpy's BLAS runs larger products on several threads, slower here
        out = np.empty((3, n)) if out is None else out
        for i in range(0, n, _BLOCK):
            cols = slice(i, i + _BLOCK)
            segment_box_gap(start[:, cols], step[:, cols], bounds if bounds.shape[2] == 1 else bounds[:, :, cols],
                            out=out[:, cols])
        return out
    face = bounds - start  # (2, 3, N)
    face *= step  # D (lo - S), D (hi - S)
    parts = np.empty((2, 3, n))  # w t2, w t1
    np.maximum(face[0], face[1], out=parts[0])
    np.minimum(face[0], face[1], out=parts[1])
    weight = step * step
    weight += _TINY
    num = _PAIRS_NUM @ parts.reshape(6, n)  # (32, N)
    num /= _PAIRS_DEN @ weight
    u = np.minimum.reduce(np.maximum.reduce(num.reshape(8, 4, n), axis=1), axis=0)
    np.maximum(u, 0.0, out=u)
    np.minimum(u, 1.0, out=u)
    point = np.multiply(step, u, out=out)
    point += start
    near = np.maximum(point, bounds[0])
    np.minimum(near, bounds[1], out=near)
    point -= near
    return point


def segment_box_distance_scalar(start: tuple[float, float, float], end: tuple[float, float, float],
                                lo: tuple[float, float, float], hi: tuple[float, float, float]) -> float:
    """Scalar twin of :func:`segment_box_distance` for one segment and one box (plain Python floats).

    The same minimiser, found by walking the breakpoints in order: between two breakpoints every axis is
    below, inside or above its slab, so ``phi(t) = A t + B`` with ``A = sum d_a^2`` and
    ``B = sum (S_a - bound_a) d_a`` over the axes outside; the first interval whose root lies in it (or
    whose start already has ``phi >= 0``) holds ``t*``.
    """
    a = b = 0.0
    events: list[tuple[float, float, float]] = []  # (t, change of A, change of B) at each breakpoint
    sx, sy, sz = start
    dx, dy, dz = end[0] - sx, end[1] - sy, end[2] - sz
    for s, d, lo_a, hi_a in ((sx, dx, lo[0], hi[0]), (sy, dy, lo[1], hi[1]), (sz, dz, lo[2], hi[2])):
        if d == 0.0:
            continue  # the axis never changes side: phi gets nothing from it
        if d < 0.0:  # mirror the axis: the same events and terms, the segment now moving up
            s, lo_a, hi_a, d = -s, -hi_a, -lo_a, -d
        if s < lo_a:
            a += d * d
            b += (s - lo_a) * d
            t_in = (lo_a - s) / d
            if t_in < 1.0:
                events.append((t_in, -d * d, -(s - lo_a) * d))
        if s <= hi_a:
            t_out = (hi_a - s) / d
            if t_out < 1.0:
                events.append((t_out, d * d, (s - hi_a) * d))
        else:
            a += d * d
            b += (s - hi_a) * d
    best = _walk(events, a, b) if events else (0.0 if b >= 0.0 else (-b / a if a > 0.0 and a + b >= 0.0 else 1.0))
    px, py, pz = sx + best * dx, sy + best * dy, sz + best * dz
    lx, ly, lz = lo
    hx, hy, hz = hi
    gx = lx - px if px < lx else (px - hx if px > hx else 0.0)
    gy = ly - py if py < ly else (py - hy if py > hy else 0.0)
    gz = lz - pz if pz < lz else (pz - hz if pz > hz else 0.0)
    return math.sqrt(gx * gx + gy * gy + gz * gz)


def _walk(events: list[tuple[float, float, float]], a: float, b: float) -> float:
    """The minimiser [0, 1] of :func:`segment_box_distance_scalar` from ``phi``'s start ``A, B`` and its events."""
    if len(events) > 1:
        events.sort()
    t_prev = 0.0
    for t_event, da, db in events:
        if a * t_prev + b >= 0.0:
            return t_prev
        if a > 0.0 and a * t_event + b >= 0.0:
            return -b / a
        a += da
        b += db
        t_prev = t_event
    if a * t_prev + b >= 0.0:
        return t_prev
    return -b / a if a > 0.0 and a + b >= 0.0 else 1.0


def overhead_segment_box_distance(offset: FloatArray, half_x: float, half_y: float, height: float) -> FloatArray:
    """Exact distances [m] to a box from segments that start right above the centre of its top face; 0 on contact.

    The norm of :func:`overhead_segment_box_gap`; arguments as there.
    """
    gap = overhead_segment_box_gap(offset, overhead_bound(half_x, half_y, height))
    gap *= gap
    sq = gap[0] + gap[1]
    sq += gap[2]
    out: FloatArray = np.sqrt(sq, out=sq)
    return out


def overhead_bound(half_x: float, half_y: float, height: float) -> FloatArray:
    """The constants ``(-c, a_x, a_y)`` of :func:`overhead_segment_box_gap`, ``(3, 1)``."""
    return np.array([[-height], [half_x], [half_y]])


def overhead_segment_box_gap(offset: FloatArray, bound: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """Closest-point gaps ``(c - w u, e_x u - a_x, e_y u - a_y)`` clipped at 0, ``(3, N)`` [m] (z first).

    The box is ``[-a_x, a_x] x [-a_y, a_y] x [-depth, 0]`` (any depth), every segment starts at
    ``(0, 0, c)``, ``c > 0``, and ends ``offset`` from there (the outer boom: from the tip above the hook
    to the knuckle). With ``u`` in [0, 1] along the segment, ``e = |offset_x|, |offset_y|`` (the box is
    symmetric) and ``w = -offset_z``, the point is inside the slabs of x and y up to ``u = a / e`` and
    above the top face up to ``u = c / w``, where ``phi`` (module docstring) is already ``>= 0``: the
    bottom face never matters, and ``phi(u) = -w (c - w u) + sum_a max(0, e_a^2 u - e_a a_a)`` is the
    maximum over the subsets ``S`` of {x, y} of ``A_S u - B_S``, ``A_S = w^2 + sum_S e_a^2``,
    ``B_S = w c + sum_S e_a a_a``. Its root is the smallest ``B_S / A_S`` (``w > 0``: all ``A_S > 0``);
    the minimiser is it clipped to [0, 1]. A knuckle not below the tip (``w <= 0``) gives a root
    ``<= 0`` (with ``w = 0`` the floor of ``A_S`` makes ``B_{} / A_{} = 0``): ``u = 0`` and the distance ``c``.

    Args:
        offset: Segment end minus start ``(3, N)`` [m].
        bound: :func:`overhead_bound` of ``a_x, a_y > 0`` [m] and ``c > 0`` [m].
        out: Receives the result when given.
    """
    n = offset.shape[1]
    m = np.empty((3, n))  # (offset_z, e_x, e_y): z first, so that B_S and A_S come out as slices
    np.copyto(m[0], offset[2])
    np.abs(offset[:2], out=m[1:])
    nd = np.empty((2, 4, n))  # B_S, A_S for S = {}, {x}, {y}, {x, y}
    np.multiply(m, bound, out=nd[0, :3])
    np.multiply(m, m, out=nd[1, :3])
    nd[1, 0] += _TINY
    np.add(nd[:, 1], nd[:, 2], out=nd[:, 3])
    nd[:, 1:] += nd[:, :1]
    nd[0] /= nd[1]
    u = np.minimum.reduce(nd[0], axis=0)
    np.maximum(u, 0.0, out=u)
    np.minimum(u, 1.0, out=u)
    gap = np.multiply(m, u, out=out)
    gap -= bound
    np.maximum(gap, 0.0, out=gap)
    return gap


def overhead_segment_box_distance_scalar(offset_x: float, offset_y: float, offset_z: float, half_x: float,
                                         half_y: float, height: float) -> float:
    """Scalar twin of :func:`overhead_segment_box_distance` (the same operations in the same order)."""
    e_x, e_y = abs(offset_x), abs(offset_y)
    b0, b1, b2 = offset_z * -height, e_x * half_x, e_y * half_y
    a0, a1, a2 = offset_z * offset_z + _TINY, e_x * e_x, e_y * e_y
    u = min(b0 / a0, (b0 + b1) / (a0 + a1), (b0 + b2) / (a0 + a2), (b0 + (b1 + b2)) / (a0 + (a1 + a2)))
    u = min(max(u, 0.0), 1.0)
    g_z = max(offset_z * u + height, 0.0)
    g_x = max(e_x * u - half_x, 0.0)
    g_y = max(e_y * u - half_y, 0.0)
    return math.sqrt(g_z * g_z + g_x * g_x + g_y * g_y)
