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
    """Distances [m] from segments ``start -> end`` ``(N, 3)`` to boxes ``[lo, hi]`` ``(N, 3)``, 0 on contact."""
    d = end - start
    with np.errstate(divide="ignore", invalid="ignore"):
        cross = np.concatenate(((lo - start) / d, (hi - start) / d), axis=1)  # (N, 6)
    cross = np.where(np.isfinite(cross), cross, 0.0)
    np.clip(cross, 0.0, 1.0, out=cross)
    n = start.shape[0]
    t = np.concatenate((np.zeros((n, 1)), np.ones((n, 1)), cross), axis=1)  # (N, 8)
    p = start[:, None, :] + t[:, :, None] * d[:, None, :]
    g = p - np.minimum(np.maximum(p, lo[:, None, :]), hi[:, None, :])
    phi = np.einsum("nka,na->nk", g, d)
    neg = phi < 0.0
    t_left = np.where(neg, t, -1.0).max(axis=1)
    t_right = np.where(neg, 2.0, t).min(axis=1)
    phi_left = np.where(neg, phi, -np.inf).max(axis=1)
    phi_right = np.where(neg, np.inf, phi).min(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        root = t_left - phi_left * (t_right - t_left) / (phi_right - phi_left)
    best = np.where(~neg[:, 0], 0.0, np.where(neg[:, 1], 1.0, root))
    p_best = start + best[:, None] * d
    gap = p_best - np.minimum(np.maximum(p_best, lo), hi)
    out: FloatArray = np.sqrt(np.einsum("na,na->n", gap, gap))
    return out


def _phi(start: tuple[float, ...], d: tuple[float, ...], lo: tuple[float, ...], hi: tuple[float, ...],
         t: float) -> float:
    total = 0.0
    for a in range(3):
        p = start[a] + t * d[a]
        total += (p - min(max(p, lo[a]), hi[a])) * d[a]
    return total


def segment_box_distance_scalar(start: tuple[float, float, float], end: tuple[float, float, float],
                                lo: tuple[float, float, float], hi: tuple[float, float, float]) -> float:
    """Scalar twin of :func:`segment_box_distance` for one segment and one box (plain Python floats)."""
    d = (end[0] - start[0], end[1] - start[1], end[2] - start[2])
    cands = [0.0, 1.0]
    for bound in (lo, hi):
        for a in range(3):
            c = (bound[a] - start[a]) / d[a] if d[a] != 0.0 else 0.0
            cands.append(min(max(c, 0.0), 1.0) if math.isfinite(c) else 0.0)
    t_left, phi_left, t_right, phi_right = -1.0, -math.inf, 2.0, math.inf
    for t in cands:
        phi = _phi(start, d, lo, hi, t)
        if phi < 0.0:
            if t > t_left:
                t_left = t
            if phi > phi_left:
                phi_left = phi
        else:
            if t < t_right:
                t_right = t
            if phi < phi_right:
                phi_right = phi
    if t_left < 0.0:
        best = 0.0
    elif t_right > 1.0:
        best = 1.0
    else:
        best = t_left - phi_left * (t_right - t_left) / (phi_right - phi_left)
    sq = 0.0
    for a in range(3):
        p = start[a] + best * d[a]
        g = p - min(max(p, lo[a]), hi[a])
        sq += g * g
    return math.sqrt(sq)
