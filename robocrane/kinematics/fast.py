"""The default closed-form IK of one target, inlined for speed: the lifting environment's per-step path.

:func:`solve_point` is policy "nearest" with sequential telescoping, the same math as
:func:`robocrane.kinematics.scalar.solve` and the vectorized
:func:`robocrane.kinematics.batch.solve_arrays` (tests compare all three), written with local
variables and no helper calls in the loops: a few microseconds per call in CPython.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

from robocrane.kinematics.planar import (
    ACOS_TOL,
    CACHE_ATTR,
    EPS_M,
    EPS_RAD,
    FAST_MARGIN_M,
    TAU,
    IKConstants,
    constants,
)

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

Q7 = tuple[float, float, float, float, float, float, float]
_INF = math.inf
_PI = math.pi


def solve_point(crane: Crane, x: float, y: float, z: float, q0: Sequence[float]) -> Q7 | None:
    """Closed-form IK of one boom-tip target by the default policy, in plain Python (no numpy).

    The same answer as ``crane.ik(target, q0=q0)`` (policy "nearest", sequential telescoping).

    Args:
        crane: The crane (its constants are derived on the first call and cached on it).
        x, y, z: Boom-tip target [m] in the crane's base frame.
        q0: Current configuration, 7 values [rad, m] (slew and luff are clipped into their limits).

    Returns:
        The 7 joint values [rad, m] within the limits, or None when the target is unreachable or
        not finite.
    """
    k = crane.__dict__.get(CACHE_ATTR)
    if k is None:
        k = constants(crane)
    if not math.isfinite(x + y + z):
        return None
    return solve_nearest(k, x, y, z, q0)


def solve_nearest(k: IKConstants, x: float, y: float, z: float, q0: Sequence[float]) -> Q7 | None:
    """:func:`solve_point` on the crane's constants ``k`` (finite inputs)."""
    l1, l3, t3_lo, t3_hi, t3_mid, d_min, d_max, t1_lo, t1_hi, w1, w2, w3, wd, tele = k.fast_solve
    t2_lo, t2_hi = k.lim.t2_lo, k.lim.t2_hi
    t1_0 = q0[0]
    t1_0 = t1_lo if t1_0 < t1_lo else (t1_hi if t1_0 > t1_hi else t1_0)
    t2_0 = q0[1]
    t2_0 = t2_lo if t2_0 < t2_lo else (t2_hi if t2_0 > t2_hi else t2_0)
    t3_0 = q0[2]
    ext_0 = q0[3] + q0[4] + q0[5] + q0[6]
    r = math.hypot(x, y)
    p_z = z - l1
    t1_front: float | None = t1_0
    t1_back: float | None = t1_0
    if r != 0.0:
        alpha = math.atan2(y, x)
        t1_front = _slew(t1_lo, t1_hi, alpha, t1_0)
        t1_back = _slew(t1_lo, t1_hi, alpha + _PI, t1_0)
    c0, s0 = math.cos(t2_0), math.sin(t2_0)
    if t1_front is None or (t1_back is not None and abs(t1_back - t1_0) < abs(t1_front - t1_0)):
        sides = ((t1_back, -r, False), (t1_front, r, True))
    else:
        sides = ((t1_front, r, True), (t1_back, -r, False))
    best_cost = _INF
    b1 = b2 = b3 = b4 = 0.0
    found = False
    for t1, p_r, front in sides:
        if t1 is None:
            continue
        d1 = t1 - t1_0
        if w1 * d1 * d1 > best_cost:
            continue
        t2 = luff_nearest(k, p_r, p_z, t2_0, c0, s0)
        if t2 is None:
            continue
        t2 = t2_lo if t2 < t2_lo else (t2_hi if t2 > t2_hi else t2)
        if t2 == t2_0:
            c, s = c0, s0
        else:
            c, s = math.cos(t2), math.sin(t2)
        w_r = p_r - l3 * c
        w_z = p_z + l3 * s
        ext = math.hypot(w_r, w_z)
        ext = d_min if ext < d_min else (d_max if ext > d_max else ext)
        t3 = math.atan2(w_r, w_z) - t2 - t3_mid
        t3 = t3 - TAU * round(t3 / TAU) + t3_mid
        t3 = t3_lo if t3 < t3_lo else (t3_hi if t3 > t3_hi else t3)
        d2, d3, dd = t2 - t2_0, t3 - t3_0, ext - ext_0
        cost = w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3 + wd * dd * dd
        if cost < best_cost or (cost == best_cost and front):
            best_cost, b1, b2, b3, b4, found = cost, t1, t2, t3, ext, True
    if not found:
        return None
    rest = b4 - d_min
    (lo4, s4), (lo5, s5), (lo6, s6), (lo7, s7) = tele
    t4 = rest if rest < s4 else s4
    t4 = t4 if t4 > 0.0 else 0.0
    rest -= t4
    t5 = rest if rest < s5 else s5
    t5 = t5 if t5 > 0.0 else 0.0
    rest -= t5
    t6 = rest if rest < s6 else s6
    t6 = t6 if t6 > 0.0 else 0.0
    rest -= t6
    t7 = rest if rest < s7 else s7
    t7 = t7 if t7 > 0.0 else 0.0
    return b1, b2, b3, lo4 + t4, lo5 + t5, lo6 + t6, lo7 + t7


def _slew(t1_lo: float, t1_hi: float, alpha: float, t1_0: float) -> float | None:
    t = alpha + TAU * round((t1_0 - alpha) / TAU)
    if t > t1_hi + EPS_RAD:
        t -= TAU
    elif t < t1_lo - EPS_RAD:
        t += TAU
    if t < t1_lo - EPS_RAD or t > t1_hi + EPS_RAD:
        return None
    return t1_lo if t < t1_lo else (t1_hi if t > t1_hi else t)


def luff_nearest(k: IKConstants, p_r: float, p_z: float, t2_0: float, c0: float, s0: float) -> float | None:
    """Policy "nearest" in the plane: ``t2_0`` if it reaches, else the nearest feasible breakpoint [rad]."""
    (l3, l3sq, two_l3, t2_lo, t2_hi, t2_mid, w2_lo, w2_hi, fw2_lo, fw2_hi, windowed, folds, fold_all,
     breaks, pair_scale, outer, outer_all, outer_breaks, inv_l3) = k.fast_planar
    rho2 = p_r * p_r + p_z * p_z
    base = rho2 + l3sq
    a = p_r * c0 - p_z * s0
    w2 = base - two_l3 * a
    if fw2_lo <= w2 <= fw2_hi:  # the shortcut: the current luff reaches with a margin
        b = p_r * s0 + p_z * c0
        ok = fold_all or not folds
        for cos_a, sin_a, sign, l3c in folds:
            if (sign * ((a * cos_a - b * sin_a) - l3c) >= FAST_MARGIN_M) != fold_all:
                ok = not fold_all
                break
        if ok and outer:
            ok = _outer_ok(p_r, p_z, outer, outer_all, c0, s0, FAST_MARGIN_M)
        if ok:
            return t2_0
    here = _feasible(p_r, p_z, base, two_l3, w2_lo, w2_hi, windowed, t2_lo, t2_hi, folds, fold_all, t2_0, c0, s0)
    if here and outer:
        here = _outer_ok(p_r, p_z, outer, outer_all, c0, s0, -EPS_M)
    cands = [t2_lo, t2_hi]
    rho = math.sqrt(rho2)
    if rho > 0.0:
        gamma = math.atan2(p_z, p_r)
        inv = 1.0 / rho
        for shift, numer in breaks:
            arg = ((rho2 + numer) * pair_scale if numer is not None else shift[1]) * inv
            if -1.0 - ACOS_TOL <= arg <= 1.0 + ACOS_TOL:
                half = math.acos(-1.0 if arg < -1.0 else (1.0 if arg > 1.0 else arg))
                mid0 = -gamma - shift[0]
                for v in (mid0 - half, mid0 + half):
                    v -= t2_mid
                    v -= TAU * round(v / TAU)
                    cands.append(v + t2_mid)
    for phi0, cos_p, sin_p in outer_breaks:  # the outer-boom lines (also for a target at the pivot)
        arg = (p_r * cos_p - p_z * sin_p) * inv_l3
        if -1.0 - ACOS_TOL <= arg <= 1.0 + ACOS_TOL:
            half = math.acos(-1.0 if arg < -1.0 else (1.0 if arg > 1.0 else arg))
            for v in (phi0 - half, phi0 + half):
                v -= t2_mid
                v -= TAU * round(v / TAU)
                cands.append(v + t2_mid)
    best, best_key = None, _INF
    lo_w, hi_w = t2_lo - EPS_RAD, t2_hi + EPS_RAD
    for t2 in cands:
        if windowed and not (lo_w <= t2 <= hi_w):
            continue
        key = abs(t2 - t2_0)
        if not here and key >= best_key:
            continue  # cannot beat the best so far (and ties keep the first, like the vector argmin)
        c, s = math.cos(t2), math.sin(t2)
        a = p_r * c - p_z * s
        w2 = base - two_l3 * a
        if not (w2_lo <= w2 <= w2_hi):
            continue
        b = p_r * s + p_z * c
        ok = fold_all or not folds
        for cos_a, sin_a, sign, l3c in folds:
            if (sign * ((a * cos_a - b * sin_a) - l3c) >= -EPS_M) != fold_all:
                ok = not fold_all
                break
        if ok and outer:
            ok = _outer_ok(p_r, p_z, outer, outer_all, c, s, -EPS_M)
        if ok:
            if here:
                return t2_0
            best, best_key = t2, key
    return best


def _outer_ok(p_r: float, p_z: float, outer: tuple[tuple[float, float, float, float, float], ...],
              outer_all: bool, c: float, s: float, margin: float) -> bool:
    """The outer-boom window test of :func:`robocrane.kinematics.planar.outer_ok` (slack ``margin`` [m])."""
    for cos_p, sin_p, sign, l3c, l3s in outer:
        if (sign * ((p_r * cos_p - p_z * sin_p) - (l3c * c + l3s * s)) >= margin) != outer_all:
            return not outer_all
    return outer_all


def _feasible(p_r: float, p_z: float, base: float, two_l3: float, w2_lo: float, w2_hi: float, windowed: bool,
              t2_lo: float, t2_hi: float, folds: tuple[tuple[float, float, float, float], ...], fold_all: bool,
              t2: float, c: float, s: float) -> bool:
    a = p_r * c - p_z * s
    w2 = base - two_l3 * a
    if not (w2_lo <= w2 <= w2_hi):
        return False
    if windowed and not (t2_lo - EPS_RAD <= t2 <= t2_hi + EPS_RAD):
        return False
    b = p_r * s + p_z * c
    for cos_a, sin_a, sign, l3c in folds:
        if (sign * ((a * cos_a - b * sin_a) - l3c) >= -EPS_M) != fold_all:
            return not fold_all
    return fold_all or not folds
