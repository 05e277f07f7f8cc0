"""The exact workspace of the boom tip: reachability, nearest reachable points, reasons, envelopes.

A point is reachable when one of its two slew candidates (front: slew = atan2(y, x); over the top:
slew + 180 deg with a negative signed radius) is inside the slew window and the planar problem has a
feasible luff. The planar test is the one the closed-form solver uses
(:func:`robocrane.kinematics.planar.reachable_planar`), so the two never disagree. The derivation is
in docs/ik.md.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_vector
from robocrane.kinematics import envelope
from robocrane.kinematics.batch import slew
from robocrane.kinematics.planar import TAU, IKConstants, PlanarLimits, constants, reachable_planar

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

_BLOCK = 8192
#: Points farther than this from the inner-boom pivot [m] are searched for their nearest reachable point at this
#: distance on their ray from the pivot: the answer moves by less than reach^2 / FAR_M (4e-10 m for the COPMA 510),
#: while a search at the full distance loses it past about 1e14 m (|p - q|^2 swamps the differences of candidates).
FAR_M = 1e12


def reachable(crane: Crane, points: Any) -> np.ndarray:
    """Exact workspace test of boom-tip points [m]: ``(..., 3) -> (...)`` booleans.

    Raises:
        InvalidInputError: On a wrong last axis or non-finite values.
    """
    arr = check_vector(points, 3, "points", hint="x, y, z in metres")
    flat = arr.reshape(-1, 3)
    k = constants(crane)
    out = np.empty(flat.shape[0], dtype=bool)
    for lo in range(0, flat.shape[0], _BLOCK):
        out[lo:lo + _BLOCK] = reachable_flat(k, flat[lo:lo + _BLOCK])
    return out.reshape(arr.shape[:-1])


def reachable_flat(k: IKConstants, pts: FloatArray, lim: PlanarLimits | None = None,
                   slew_window: tuple[float, float] | None = None) -> np.ndarray:
    """:func:`reachable` of ``(N, 3)`` points, optionally with other planar limits or slew window."""
    lim = k.lim if lim is None else lim
    front, back = _slew_ok(k, pts, slew_window)
    with np.errstate(over="ignore", invalid="ignore"):  # past ~1e154 m, |p|^2 is inf: out of reach, as it is
        r = np.hypot(pts[:, 0], pts[:, 1])
        both = reachable_planar(lim, np.concatenate((r, -r)), np.tile(pts[:, 2], 2))
    n = pts.shape[0]
    return np.asarray((front & both[:n]) | (back & both[n:]))


def _slew_ok(k: IKConstants, pts: FloatArray, window: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = (k.t1_lo, k.t1_hi) if window is None else window
    probe = k if window is None else _Window(lo, hi)
    alpha = np.arctan2(pts[:, 1], pts[:, 0])
    mid = np.full(pts.shape[0], 0.5 * (lo + hi))
    axis = (pts[:, 0] == 0.0) & (pts[:, 1] == 0.0)
    return slew(probe, alpha, mid)[1] | axis, slew(probe, alpha + math.pi, mid)[1] | axis  # type: ignore[arg-type]


class _Window:
    """Just the slew window, for :func:`robocrane.kinematics.batch.slew` with relaxed limits."""

    def __init__(self, lo: float, hi: float) -> None:
        self.t1_lo, self.t1_hi = lo, hi


def reachable_rz(crane: Crane, r_signed: Any, z: Any) -> np.ndarray:
    """Exact planar test on a grid: signed radius ``r_signed`` and height ``z`` [m], broadcast together.

    A negative radius is the over-the-top side (boom folded back past the slew axis).
    """
    r_arr, z_arr = np.broadcast_arrays(np.asarray(r_signed, dtype=np.float64), np.asarray(z, dtype=np.float64))
    lim = constants(crane).lim
    flat = reachable_planar(lim, r_arr.ravel().copy(), z_arr.ravel().copy())
    return flat.reshape(r_arr.shape)


def envelope_rz(crane: Crane, step_m: float = 0.05) -> list[FloatArray]:
    """The boundary of the reachable (signed R, Z) region as closed polylines ``(M, 2)`` [m].

    The full 3-D workspace is this region turned about the slew axis (both signs of R: the front and
    over-the-top sides) within the slew window; for a side view in unsigned radius, draw it with R and
    with -R. Arcs are sampled every ``step_m`` metres and at most 2 degrees.
    """
    return envelope.boundary_polylines(constants(crane).lim, step_m)


def reach_limits(crane: Crane) -> tuple[float, float]:
    """Least and greatest distance of the boom tip from the inner-boom pivot (0, 0, l1) [m]."""
    return _reach_limits(constants(crane).lim)


def _reach_limits(lim: PlanarLimits) -> tuple[float, float]:
    # |tip - pivot|^2 = l3^2 + D^2 + 2 l3 D sin(t3) whatever the luff: extreme at extreme sin(t3).
    sines = [math.sin(lim.t3_lo), math.sin(lim.t3_hi)] if lim.fold_lines else []
    for inline in (0.5 * math.pi, -0.5 * math.pi):
        a = inline - TAU * round((inline - lim.t3_mid) / TAU)
        if not lim.fold_lines or lim.t3_lo <= a <= lim.t3_hi:
            sines.append(math.sin(a))
    s_min, s_max = min(sines), max(sines)
    d_star = min(max(-lim.l3 * s_min, lim.d_min), lim.d_max)
    low = math.sqrt(max(lim.l3 ** 2 + d_star ** 2 + 2 * lim.l3 * d_star * s_min, 0.0))
    high = math.sqrt(lim.l3 ** 2 + lim.d_max ** 2 + 2 * lim.l3 * lim.d_max * s_max)
    return low, high


def nearest_reachable(crane: Crane, point: Any) -> FloatArray:
    """The reachable boom-tip point nearest to ``point`` [m] (``point`` itself when reachable)."""
    arr = check_vector(point, 3, "point", hint="x, y, z in metres")
    if arr.ndim != 1:
        return nearest_many(crane, arr.reshape(-1, 3))[0].reshape(arr.shape)
    return nearest_many(crane, arr[None, :])[0][0]


def nearest_many(crane: Crane, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Nearest reachable points of ``(N, 3)`` points and their distances [m] (0 where reachable)."""
    k = constants(crane)
    out = pts.copy()
    dist = np.zeros(pts.shape[0])
    far = np.flatnonzero(~reachable_flat(k, pts))
    if far.size:
        query = pts[far]
        rel = query - (0.0, 0.0, k.lim.l1)
        scale = np.abs(rel).max(axis=1)  # (norms of rel / scale stay finite for any finite point)
        big = np.flatnonzero(scale > FAR_M)
        if big.size:
            unit = rel[big] / scale[big, None]
            unit /= _norm(unit)[:, None]
            query = query.copy()
            query[big] = unit * FAR_M
            query[big, 2] += k.lim.l1
        out[far], dist[far] = _nearest_outside(k, query)
        if big.size:
            rows = far[big]
            diff = pts[rows] - out[rows]
            size = np.abs(diff).max(axis=1)
            with np.errstate(over="ignore"):  # a distance beyond the largest float is inf
                dist[rows] = size * _norm(diff / size[:, None])
    return out, dist


def _norm(v: FloatArray) -> FloatArray:
    """Euclidean norms of the rows of ``(N, 3)`` without overflow of the squares."""
    out: FloatArray = np.hypot(np.hypot(v[:, 0], v[:, 1]), v[:, 2])
    return out


def _nearest_outside(k: IKConstants, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
    # The nearest point lies in one of the vertical half-planes through the target's azimuth, its
    # opposite, or a slew limit (the distance to a rotated point grows with the slew difference).
    curves = _curves(k)
    x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
    alpha = np.arctan2(y, x)
    front, back = _slew_ok(k, pts, None)
    best = np.full(pts.shape[0], np.inf)
    out = np.zeros_like(pts)
    for merid, usable in ((alpha, front), (alpha + math.pi, back), (np.full_like(x, k.t1_lo), None),
                          (np.full_like(x, k.t1_hi), None)):
        c, s = np.cos(merid), np.sin(merid)
        r_near, z_near, d_plane = envelope.nearest_on_curves(curves, x * c + y * s, z)
        d = np.hypot(d_plane, x * s - y * c)
        if usable is not None:
            d[~usable] = np.inf
        better = d < best
        best[better] = d[better]
        out[better] = np.stack((r_near * c, r_near * s, z_near), axis=1)[better]
    return out, best


def _curves(k: IKConstants) -> envelope.Curves:
    if "curves" not in k.extra:
        # with an outer-boom window not every candidate curve is reachable: keep the boundary pieces only
        k.extra["curves"] = (envelope.pieces_as_curves(envelope.boundary_pieces(k.lim)) if k.lim.outer_lines
                             else envelope.boundary_curves(k.lim))
    found: envelope.Curves = k.extra["curves"]
    return found


def unreachable_reason(crane: Crane, point: Any) -> str:
    """Why ``point`` [m] cannot be reached, with the nearest reachable point; empty when it can.

    Examples: "the target is beyond the maximum reach by 2.3 m (...)", "the target is blocked by the
    upper limit of joint fold (100 deg)".
    """
    from robocrane.kinematics import reasons

    return reasons.unreachable_reason(crane, point)
