"""The default closed-form IK of one target, inlined for speed: ``Crane.ik``'s and the lifting environment's path.

:func:`solve_point` is policy "nearest" with sequential telescoping, the same math as
:func:`robocrane.kinematics.scalar.solve` and the vectorized
:func:`robocrane.kinematics.batch.solve_arrays` (tests compare them), written with local variables,
constants unpacked once per call and few helper calls: a few microseconds per call in CPython.

Exact shortcuts keep the work down (docs/ik.md): the quantities both slew sides share (|p|^2, the
products of the target with cos and sin of the start luff) are computed once; when the start luff
does not reach, the breakpoint search of :mod:`robocrane.kinematics.luff_search` finds the nearest
feasible luff (its walk, else its enumeration, which stops at the first feasible breakpoint or, on
the second side, as soon as the luff distance alone makes that side cost more than the first).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from robocrane.kinematics import luff_search
from robocrane.kinematics.planar import (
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
_NAN = math.nan
_PI = math.pi
#: How far the extension computed by the solver (``hypot``) can fall below the true distance |p - K| [m].
EXT_SLACK = 1e-9
#: Bound on the relative rounding of ``|p - K|^2 = base - 2 l3 A`` computed from ``base = |p|^2 + l3^2``
#: (a few ulps of ``base``, generously): the extension bounds widen by it before taking the root.
W2_ROUNDING = 1e-13
#: A side is skipped when a lower bound of its cost exceeds the best cost times this: the bound and the
#: cost add the same non-negative terms in different orders, which round apart by a few ulps.
_CEILING_SCALE = 1.0 + 1e-12
_PACK = "fast"  # key of this module's constants in IKConstants.extra
_FRONT_FIRST = (True, False)
_BACK_FIRST = (False, True)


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


def pack(k: IKConstants) -> tuple[Any, ...]:
    """This module's constants of one crane as a flat tuple (one unpacking per call), cached in ``k.extra``.

    A fold line ``sign * ((A cos a - B sin a) - l3 cos a) >= -EPS_M`` is kept as the signed
    coefficients ``(sign cos a, sign sin a, sign l3 cos a)``: with ``sign = +-1`` the products and
    differences round identically, so the test is the same as in :mod:`robocrane.kinematics.planar`.
    """
    found: tuple[Any, ...] | None = k.extra.get(_PACK)
    if found is not None:
        return found
    lim = k.lim
    folds = tuple((sign * cos_a, sign * sin_a, sign * (lim.l3 * cos_a)) for _, cos_a, sin_a, sign in lim.fold_lines)
    # The common fold window (180 deg or less: both lines must hold) gets an unrolled test.
    pair = lim.fold_all and len(folds) == 2
    fold_pair = folds[0] + folds[1] if pair else (0.0,) * 6
    outer = tuple(line[1:] for line in lim.outer_lines)
    two_l3 = 2.0 * lim.l3
    search = (lim.l3, two_l3, lim.t2_lo, lim.t2_hi, lim.t2_mid, lim.w2_lo, lim.w2_hi, not lim.t2_full, pair,
              *fold_pair, folds, lim.fold_all, tuple(lim.l3sq - d * d for d in (lim.d_min, lim.d_max)),
              tuple((a, lim.l3 * cos_a) for a, cos_a in lim.fold_breaks), 0.5 / lim.l3, outer, lim.outer_all,
              lim.outer_breaks, 1.0 / lim.l3, luff_search.walk_constants(lim, fold_pair))
    narrow = lim.t2_hi - lim.t2_lo < math.pi
    ends = (narrow, math.cos(lim.t2_lo), math.sin(lim.t2_lo), math.cos(lim.t2_hi), math.sin(lim.t2_hi), two_l3,
            lim.d_min, lim.d_max, k.weights[3])
    # Sequential telescoping, unrolled: strokes, the section values when full, and when empty.
    (lo4, lo5, lo6, lo7), (s4, s5, s6, s7) = k.tele_lo, k.tele_span
    f4, f5, f6 = (v if v > 0.0 else 0.0 for v in (s4, s5, s6))
    tele = (s4, s5, s6, s7, f4, f5, f6, lo4, lo5, lo6, lo7, lo4 + f4, lo5 + f5, lo6 + f6, lo5 + 0.0, lo6 + 0.0,
            lo7 + 0.0)
    # When the shortcut holds, |p| <= l3 + d_max and |w| >= d_min + FAST_MARGIN_M: sqrt(|w|^2) is then within
    # reach_slack of the solver's extension.
    reach_slack = EXT_SLACK + W2_ROUNDING * ((lim.l3 + lim.d_max) ** 2 + lim.l3sq) / math.sqrt(lim.fast_w2_lo)
    found = (lim.l1, lim.l3, lim.l3sq, two_l3, k.t1_lo, k.t1_hi, k.t1_lo - EPS_RAD, k.t1_hi + EPS_RAD, lim.t2_lo,
             lim.t2_hi, lim.t3_lo, lim.t3_hi, lim.t3_mid, lim.d_min, lim.d_max, *k.weights, lim.fast_w2_lo,
             lim.fast_w2_hi, lim.w2_lo, lim.w2_hi, reach_slack, pair, *fold_pair, folds, lim.fold_all, outer,
             lim.outer_all, tele, ends, search, search[-1])
    k.extra[_PACK] = found
    return found


def solve_nearest(k: IKConstants, x: float, y: float, z: float, q0: Sequence[float]) -> Q7 | None:
    """:func:`solve_point` on the crane's constants ``k`` (finite inputs)."""
    (l1, l3, l3sq, two_l3, t1_lo, t1_hi, t1_lo_w, t1_hi_w, t2_lo, t2_hi, t3_lo, t3_hi, t3_mid, d_min, d_max, w1,
     w2, w3, wd, fw2_lo, fw2_hi, w2_lo, w2_hi, reach_slack, pair, f1c, f1s, f1l, f2c, f2s, f2l, folds, fold_all,
     outer, outer_all, tele, ends, search, walk) = k.extra.get(_PACK) or pack(k)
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
    if r != 0.0:  # the slews alpha and alpha + pi nearest t1_0 in the window (scalar.slew, inlined)
        alpha = math.atan2(y, x)
        t = t1_0 - alpha  # round(t / TAU) is 0 when |t| <= pi (a builtin call saved)
        t = alpha + (0.0 if -_PI <= t <= _PI else TAU * round(t / TAU))
        if t > t1_hi_w:
            t -= TAU
        elif t < t1_lo_w:
            t += TAU
        t1_front = None if t < t1_lo_w or t > t1_hi_w else (
            t1_lo if t < t1_lo else (t1_hi if t > t1_hi else t))
        alpha += _PI
        t = t1_0 - alpha
        t = alpha + (0.0 if -_PI <= t <= _PI else TAU * round(t / TAU))
        if t > t1_hi_w:
            t -= TAU
        elif t < t1_lo_w:
            t += TAU
        t1_back = None if t < t1_lo_w or t > t1_hi_w else (
            t1_lo if t < t1_lo else (t1_hi if t > t1_hi else t))
    c0, s0 = math.cos(t2_0), math.sin(t2_0)
    # Shared by both sides (p_r = +-r): |p|^2 and the products giving A = p_r c0 - p_z s0, B = p_r s0 + p_z c0.
    rho2 = r * r + p_z * p_z
    base = rho2 + l3sq
    rc, rs, zc, zs = r * c0, r * s0, p_z * c0, p_z * s0
    # Per side (front: signed radius r, back: -r): A, |w|^2 at t2_0, the slew cost, sqrt(|w|^2) - ext_0, and a
    # guess of its cost (keeping t2_0, the fold aside) that only orders the sides: the likelier winner first,
    # so that the other is often skipped (the order does not change the winner).
    a_f, a_b = rc - zs, -rc - zs
    w2_f, w2_b = base - two_l3 * a_f, base - two_l3 * a_b
    slew_f = slew_b = dd_f = 0.0
    dd_b = _NAN  # computed when needed: the back guess matters only when its slew term is below the front guess
    guess_f = guess_b = _INF
    if t1_front is not None:
        d1, dd_f = t1_front - t1_0, (math.sqrt(w2_f) if w2_f > 0.0 else 0.0) - ext_0
        slew_f = w1 * d1 * d1
        guess_f = slew_f + wd * dd_f * dd_f
    if t1_back is not None:
        d1 = t1_back - t1_0
        slew_b = w1 * d1 * d1
        if slew_b < guess_f:  # else guess_b >= slew_b >= guess_f: the front goes first either way
            dd_b = (math.sqrt(w2_b) if w2_b > 0.0 else 0.0) - ext_0
            guess_b = slew_b + wd * dd_b * dd_b
    best_cost = ceiling = _INF
    b1 = b2 = b3 = b4 = 0.0
    found = False
    for front in (_BACK_FIRST if guess_b < guess_f else _FRONT_FIRST):
        if front:  # (a side whose slew alone costs more than the best side cannot win)
            if t1_front is None or slew_f > ceiling:
                continue
            t1, p_r, a, b, w2_0, floor, dd = t1_front, r, a_f, rs + zc, w2_f, slew_f, dd_f
        else:
            if t1_back is None or slew_b > ceiling:
                continue
            t1, p_r, a, b, w2_0, floor, dd = t1_back, -r, a_b, zc - rs, w2_b, slew_b, dd_b
        ok = False
        if fw2_lo <= w2_0 <= fw2_hi:  # the shortcut: the current luff reaches with a margin
            if pair:
                ok = a * f1c - b * f1s - f1l >= FAST_MARGIN_M and a * f2c - b * f2s - f2l >= FAST_MARGIN_M
            else:
                ok = luff_search.fold_lines_ok(a, b, folds, fold_all, FAST_MARGIN_M)
            if ok and outer:
                ok = luff_search.outer_window_ok(p_r, p_z, outer, outer_all, c0, s0, FAST_MARGIN_M)
        if ok:
            if ceiling < _INF:  # keeping t2_0, its extension is sqrt(|w|^2) to reach_slack, unclipped (the margin)
                if dd != dd:
                    dd = (math.sqrt(w2_0) if w2_0 > 0.0 else 0.0) - ext_0
                gap = (dd if dd > 0.0 else -dd) - reach_slack
                if gap > 0.0 and floor + wd * gap * gap > ceiling:
                    continue
            t2, c, s = t2_0, c0, s0
        else:
            if ceiling < _INF:  # before a search, a bound on the extension term may rule the side out
                floor += _ext_floor(ends, p_r, p_z, rho2, base, ext_0)
                if floor > ceiling:
                    continue
            if walk is None:
                found_t2 = luff_search.find_luff(search, p_r, p_z, rho2, base, a, b, w2_0, t2_0, c0, s0, floor, w2,
                                              ceiling)
            else:  # the usual limits (two fold lines, no outer-boom window): luff_search.find_luff_pair, inlined
                g1, g2 = a * f1c - b * f1s - f1l, a * f2c - b * f2s - f2l
                if w2_lo <= w2_0 <= w2_hi and g1 >= -EPS_M and g2 >= -EPS_M:  # t2_0 is feasible: confirm
                    found_t2 = luff_search.enumerate_luffs(search, p_r, p_z, rho2, base, t2_0, True, floor, w2,
                                                            ceiling)
                else:
                    found_t2 = luff_search.walk_luff(walk, p_r, p_z, rho2, base, w2_0, g1, g2, t2_0, floor, w2, ceiling)
                    if found_t2 != found_t2:  # NaN: undecided
                        found_t2 = luff_search.enumerate_luffs(search, p_r, p_z, rho2, base, t2_0, False, floor,
                                                                w2, ceiling)
            if found_t2 is None:
                continue
            t2 = t2_lo if found_t2 < t2_lo else (t2_hi if found_t2 > t2_hi else found_t2)
            c, s = (c0, s0) if t2 == t2_0 else (math.cos(t2), math.sin(t2))
        w_r = p_r - l3 * c
        w_z = p_z + l3 * s
        ext = math.hypot(w_r, w_z)
        ext = d_min if ext < d_min else (d_max if ext > d_max else ext)
        t3 = math.atan2(w_r, w_z) - t2 - t3_mid
        t3 = (t3 if -_PI <= t3 <= _PI else t3 - TAU * round(t3 / TAU)) + t3_mid
        t3 = t3_lo if t3 < t3_lo else (t3_hi if t3 > t3_hi else t3)
        d1, d2, d3, dd = t1 - t1_0, t2 - t2_0, t3 - t3_0, ext - ext_0
        cost = w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3 + wd * dd * dd
        if cost < best_cost or (cost == best_cost and front):
            best_cost, b1, b2, b3, b4, found = cost, t1, t2, t3, ext, True
            ceiling = cost * _CEILING_SCALE
    if not found:
        return None
    # Sequential telescoping: d4 first, then d5, d6, d7 (scalar.telescope, unrolled: the sections
    # after the one partly out are at their lower limits).
    s4, s5, s6, s7, f4, f5, f6, lo4, lo5, lo6, lo7, full4, full5, full6, zero5, zero6, zero7 = tele
    rest = b4 - d_min
    if rest < s4:
        return b1, b2, b3, lo4 + (rest if rest > 0.0 else 0.0), zero5, zero6, zero7
    rest -= f4
    if rest < s5:
        return b1, b2, b3, full4, lo5 + (rest if rest > 0.0 else 0.0), zero6, zero7
    rest -= f5
    if rest < s6:
        return b1, b2, b3, full4, full5, lo6 + (rest if rest > 0.0 else 0.0), zero7
    rest -= f6
    t7 = rest if rest < s7 else s7
    return b1, b2, b3, full4, full5, full6, lo7 + (t7 if t7 > 0.0 else 0.0)


def _ext_floor(ends: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, ext_0: float) -> float:
    """A lower bound of ``wd * (D - ext_0)^2`` over every luff of the window, D the clipped extension [m].

    ``D = |p - K(t2)|`` with ``|p - K|^2 = base - 2 l3 A(t2)``, ``A = pR cos t2 - pZ sin t2``: over a
    luff window narrower than 180 deg, A peaks inside it when ``B = pR sin t2 + pZ cos t2`` (= -A')
    goes from <= 0 to >= 0 across it, dips inside it in the opposite case, and otherwise has its
    extremes at the window ends. Wider windows use ``|A| <= |p|``. ``EXT_SLACK`` covers the rounding.
    """
    narrow, cos_lo, sin_lo, cos_hi, sin_hi, two_l3, d_min, d_max, wd = ends
    rho = math.sqrt(rho2)
    a_lo, a_hi = p_r * cos_lo - p_z * sin_lo, p_r * cos_hi - p_z * sin_hi
    b_lo, b_hi = p_r * sin_lo + p_z * cos_lo, p_r * sin_hi + p_z * cos_hi
    a_max = rho if not narrow or b_lo <= 0.0 <= b_hi else (a_lo if a_lo > a_hi else a_hi)
    slack = W2_ROUNDING * base
    near = base - two_l3 * a_max - slack
    near = math.sqrt(near) if near > 0.0 else 0.0
    near = d_min if near < d_min else (d_max if near > d_max else near)
    gap = near - ext_0
    if gap < 0.0:  # the start is longer than the nearest point: the farthest one may bound it
        a_min = -rho if not narrow or b_hi <= 0.0 <= b_lo else (a_lo if a_lo < a_hi else a_hi)
        far = base - two_l3 * a_min + slack
        far = math.sqrt(far) if far > 0.0 else 0.0
        far = d_min if far < d_min else (d_max if far > d_max else far)
        gap = ext_0 - far
    gap -= EXT_SLACK
    return wd * gap * gap if gap > 0.0 else 0.0


def luff_nearest(k: IKConstants, p_r: float, p_z: float, t2_0: float, c0: float, s0: float) -> float | None:
    """Policy "nearest" in the plane: ``t2_0`` if it reaches, else the nearest feasible breakpoint [rad].

    Args:
        k: The crane's constants.
        p_r, p_z: Target relative to the pivot [m] (signed radius, height above the pivot).
        t2_0: Current luff [rad], within its window; ``c0``, ``s0``: its cosine and sine.
    """
    lim = k.lim
    search = pack(k)[-2]  # (..., search, walk)
    _, two_l3, _, _, _, _, _, _, _, _, _, _, _, _, _, folds, fold_all, _, _, _, outer, outer_all, _, _, _ = search
    rho2 = p_r * p_r + p_z * p_z
    base = rho2 + lim.l3sq
    a = p_r * c0 - p_z * s0
    b = p_r * s0 + p_z * c0
    w2_0 = base - two_l3 * a
    if lim.fast_w2_lo <= w2_0 <= lim.fast_w2_hi:  # the shortcut of solve_nearest
        ok = luff_search.fold_lines_ok(a, b, folds, fold_all, FAST_MARGIN_M)
        if ok and outer:
            ok = luff_search.outer_window_ok(p_r, p_z, outer, outer_all, c0, s0, FAST_MARGIN_M)
        if ok:
            return t2_0
    return luff_search.find_luff(search, p_r, p_z, rho2, base, a, b, w2_0, t2_0, c0, s0, 0.0, 0.0, _INF)

