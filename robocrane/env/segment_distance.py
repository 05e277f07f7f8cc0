"""Exact distance from a segment to an axis-aligned box (the booms to the container, for the lidar).

For the segment ``P(t) = S + t D``, ``t`` in [0, 1], and the box ``[lo, hi]``, the squared distance
``f(t) = sum_a g_a(t)^2`` with ``g_a = P_a - clip(P_a, lo_a, hi_a)`` is convex and piecewise quadratic in
``t``; its half-derivative ``phi(t) = sum_a g_a(t) D_a`` is non-decreasing and piecewise linear, with its
breakpoints where ``P_a`` crosses ``lo_a`` or ``hi_a``. Evaluating ``phi`` at ``0``, ``1`` and the six
crossings (clipped to [0, 1]) brackets its root between two neighbouring candidates, where ``phi`` is linear:
the minimiser ``t*`` follows in closed form (``0`` when ``phi(0) >= 0``, ``1`` when ``phi(1) < 0``), and
the distance is ``sqrt(f(t*))``. A boom swept by a cube of half width ``r`` is at distance ``d`` from a box
exactly when its axis segment is at distance ``d`` from the box grown by ``r`` (the cube is symmetric).
Tests check both functions against coal.
"""

from __future__ import annotations

import math

import numpy as np

from robocrane.env.geometry import FloatArray

__all__ = ["segment_box_distance", "segment_box_distance_scalar"]


def segment_box_distance(start: FloatArray, end: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Exact distances [m] from segments ``start -> end`` to boxes ``[lo, hi]``, all ``(N, 3)``; 0 on contact.

    The algorithm of the module docstring: ``phi`` evaluated at ``t = 0``, ``1`` and the six face
    crossings, the minimiser in closed form between the last negative and the first non-negative one;
    computed axis-major, ``(candidates, axes, N)``, so that every numpy call runs over contiguous rows of
    N values (the environment's step calls it for two booms of 64-256 environments). The sums over the
    axes go x, y, z, as the scalar twin's.
    """
    s_t = np.ascontiguousarray(start.T)
    d_t = np.ascontiguousarray((end - start).T)
    lo_t = np.ascontiguousarray(lo.T)
    hi_t = np.ascontiguousarray(hi.T)
    n = s_t.shape[1]
    t = np.empty((8, 1, n))
    t[0] = 0.0
    t[1] = 1.0
    cross = t[2:, 0].reshape(2, 3, n)
    with np.errstate(divide="ignore", invalid="ignore"):
        np.subtract(lo_t, s_t, out=cross[0])
        np.subtract(hi_t, s_t, out=cross[1])
        cross /= d_t
    np.copyto(cross, 0.0, where=~np.isfinite(cross))
    np.maximum(cross, 0.0, out=cross)
    np.minimum(cross, 1.0, out=cross)
    p = t * d_t  # (8, 3, N): the candidate points
    p += s_t
    g = p - np.minimum(np.maximum(p, lo_t), hi_t)
    g *= d_t
    phi = g[:, 0] + g[:, 1]
    phi += g[:, 2]
    t = t[:, 0]
    neg = phi < 0.0
    t_left = np.where(neg, t, -1.0).max(axis=0)
    t_right = np.where(neg, 2.0, t).min(axis=0)
    phi_left = np.where(neg, phi, -np.inf).max(axis=0)
    phi_right = np.where(neg, np.inf, phi).min(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        root = t_left - phi_left * (t_right - t_left) / (phi_right - phi_left)
    best = np.where(neg[0], np.where(neg[1], 1.0, root), 0.0)
    p_best = best * d_t
    p_best += s_t
    gap = p_best - np.minimum(np.maximum(p_best, lo_t), hi_t)
    gap *= gap
    sq = gap[0] + gap[1]
    sq += gap[2]
    out: FloatArray = np.sqrt(sq)
    return out


def segment_box_distance_scalar(start: tuple[float, float, float], end: tuple[float, float, float],
                                lo: tuple[float, float, float], hi: tuple[float, float, float]) -> float:
    """Scalar twin of :func:`segment_box_distance` for one segment and one box (plain Python floats).

    The same minimiser, found by walking the breakpoints in order instead of evaluating ``phi`` at all of
    them: between two breakpoints every axis is below, inside or above its slab, so ``phi(t) = A t + B``
    with ``A = sum d_a^2`` and ``B = sum (S_a - bound_a) d_a`` over the axes outside; the first interval
    whose root lies in it (or whose start already has ``phi >= 0``) holds ``t*``.
    """
    a = b = 0.0
    events: list[tuple[float, float, float]] = []  # (t, change of A, change of B) at each breakpoint
    for s, e, lo_a, hi_a in ((start[0], end[0], lo[0], hi[0]), (start[1], end[1], lo[1], hi[1]),
                             (start[2], end[2], lo[2], hi[2])):
        d = e - s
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
    events.sort()
    best = 1.0
    t_prev = 0.0
    for t_event, da, db in events:
        if a * t_prev + b >= 0.0:
            best = t_prev
            break
        if a > 0.0 and a * t_event + b >= 0.0:
            best = -b / a
            break
        a += da
        b += db
        t_prev = t_event
    else:
        if a * t_prev + b >= 0.0:
            best = t_prev
        elif a > 0.0 and a + b >= 0.0:
            best = -b / a
    sq = 0.0
    for s, e, lo_a, hi_a in ((start[0], end[0], lo[0], hi[0]), (start[1], end[1], lo[1], hi[1]),
                             (start[2], end[2], lo[2], hi[2])):
        p = s + best * (e - s)
        g = lo_a - p if p < lo_a else (p - hi_a if p > hi_a else 0.0)
        sq += g * g
    return math.sqrt(sq)
