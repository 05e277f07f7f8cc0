"""The default closed-form IK of one target, inlined for speed: ``Crane.ik``'s and the lifting environment's path.

:func:`solve_point` is policy "nearest" with sequential telescoping, the same math as
:func:`robocrane.kinematics.scalar.solve` and the vectorized
:func:`robocrane.kinematics.batch.solve_arrays` (tests compare them), written with local variables,
constants unpacked once per call and few helper calls: a few microseconds per call in CPython.

Exact shortcuts keep the work down (docs/ik.md): the quantities both slew sides share (|p|^2, the
products of the target with cos and sin of the start luff) are computed once; when the start luff
does not reach, the walk (:func:`_walk`) finds the nearest feasible breakpoint from the constraints
the start luff violates, computing only the breakpoints it jumps to, and leaves what it cannot
decide with its margins to the enumeration (:func:`_enumerate`), which tries the breakpoints in
order of their distance to the start luff and stops at the first feasible one, or, on the second
side, as soon as the luff distance alone makes that side cost more than the first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from operator import itemgetter
from typing import TYPE_CHECKING, Any

from robocrane.kinematics.planar import (
    ACOS_TOL,
    CACHE_ATTR,
    EPS_M,
    EPS_RAD,
    FAST_MARGIN_M,
    TAU,
    IKConstants,
    PlanarLimits,
    constants,
)

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

Q7 = tuple[float, float, float, float, float, float, float]
_INF = math.inf
_NAN = math.nan
_PI = math.pi
_KEY = itemgetter(0)
#: How far the clipped luff's distance to the start luff can fall below a breakpoint's key [rad]
#: (the clip moves a luff by at most EPS_RAD, and the two differences round apart by a few ulps).
KEY_SLACK = 1e-12
#: How far the extension computed by the solver (``hypot``) can fall below the true distance |p - K| [m].
EXT_SLACK = 1e-9
#: Bound on the relative rounding of ``|p - K|^2 = base - 2 l3 A`` computed from ``base = |p|^2 + l3^2``
#: (a few ulps of ``base``, generously): the extension bounds widen by it before taking the root.
W2_ROUNDING = 1e-13
#: A side is skipped when a lower bound of its cost exceeds the best cost times this: the bound and the
#: cost add the same non-negative terms in different orders, which round apart by a few ulps.
_CEILING_SCALE = 1.0 + 1e-12
#: The walk's angular margin [rad]: every constraint it does not stop on is at least this far from its
#: boundary, judged by its value against its Lipschitz constant times this (docs/ik.md).
WALK_DELTA = 1e-6
#: The walk leaves acos arguments within this of +-1 (tangencies, where a breakpoint moves fast) to the enumeration.
WALK_TANGENT = 1e-6
#: Distances from the pivot [m] outside which the walk leaves the target to the enumeration.
WALK_RHO = (0.1, 1e6)
_UNSURE = math.nan  # the walk's "undecided"
_BITS = tuple(tuple(bit for bit in (1, 2, 4, 8) if mask & bit) for mask in range(16))  # the set bits of a mask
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
              lim.outer_breaks, 1.0 / lim.l3, _walk_pack(lim, fold_pair))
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


def _walk_pack(lim: PlanarLimits, fold_pair: tuple[float, ...]) -> tuple[Any, ...] | None:
    """The constants of :func:`_walk`, or None for the limits it does not handle: it takes a luff window
    under 360 deg, a fold window of at most 180 deg and no outer-boom window (the COPMA 510's);
    ``fold_pair``: the signed coefficients of the two fold lines, as in :func:`pack`."""
    if lim.t2_full or not lim.fold_all or len(lim.fold_lines) != 2 or lim.outer_lines or lim.l3 < 0.1 \
            or lim.d_max > 100.0 * lim.l3:
        return None
    (lo_a, lo_cos), (hi_a, hi_cos) = (lim.fold_breaks * 2)[:2]  # a 180-deg window has one line (both rays)
    return (lim.d_min * lim.d_min, lim.d_max * lim.d_max, lim.l3sq - lim.d_min * lim.d_min,
            lim.l3sq - lim.d_max * lim.d_max, 0.5 / lim.l3, lim.t2_mid, lo_a, lim.l3 * lo_cos, hi_a,
            lim.l3 * hi_cos, len(lim.fold_breaks) == 2, 2.0 * lim.l3 * WALK_DELTA, 2.0 * lim.l3, lim.t2_lo,
            lim.t2_hi, lim.w2_lo, lim.w2_hi, *fold_pair)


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
                ok = fold_all or not folds
                for sc, ss, sl in folds:
                    if (a * sc - b * ss - sl >= FAST_MARGIN_M) != fold_all:
                        ok = not fold_all
                        break
            if ok and outer:
                ok = _outer_ok(p_r, p_z, outer, outer_all, c0, s0, FAST_MARGIN_M)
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
                found_t2 = _search(search, p_r, p_z, rho2, base, a, b, w2_0, t2_0, c0, s0, floor, w2, ceiling)
            else:  # the usual limits (two fold lines, no outer-boom window): _search_pair, inlined
                g1, g2 = a * f1c - b * f1s - f1l, a * f2c - b * f2s - f2l
                if w2_lo <= w2_0 <= w2_hi and g1 >= -EPS_M and g2 >= -EPS_M:  # t2_0 is feasible: confirm
                    found_t2 = _enumerate(search, p_r, p_z, rho2, base, t2_0, True, floor, w2, ceiling)
                else:
                    found_t2 = _walk(walk, p_r, p_z, rho2, base, w2_0, g1, g2, t2_0, floor, w2, ceiling)
                    if found_t2 != found_t2:  # NaN: undecided
                        found_t2 = _enumerate(search, p_r, p_z, rho2, base, t2_0, False, floor, w2, ceiling)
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
        ok = fold_all or not folds
        for sc, ss, sl in folds:
            if (a * sc - b * ss - sl >= FAST_MARGIN_M) != fold_all:
                ok = not fold_all
                break
        if ok and outer:
            ok = _outer_ok(p_r, p_z, outer, outer_all, c0, s0, FAST_MARGIN_M)
        if ok:
            return t2_0
    return _search(search, p_r, p_z, rho2, base, a, b, w2_0, t2_0, c0, s0, 0.0, 0.0, _INF)


def _search(search: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, a: float, b: float,
            w2_0: float, t2_0: float, c0: float, s0: float, floor: float, w2: float, ceiling: float) -> float | None:
    """The breakpoint search of :func:`luff_nearest` (``a``, ``b``, ``w2_0``: A, B and |w|^2 at ``t2_0``).

    ``t2_0`` when it is feasible and some breakpoint is (so the solver and the reachability test
    agree); else the feasible breakpoint nearest to ``t2_0``, the first in breakpoint order on ties,
    like the vector argmin; None when none is, or once ``floor + w2 * (key - KEY_SLACK)^2 > ceiling``
    for the answer's distance ``key`` to ``t2_0``: that luff then costs the caller more than its best
    side so far (``ceiling = inf``: never). :func:`_walk` finds that breakpoint without listing the
    others when it can decide with margins; else :func:`_enumerate` tries every breakpoint.
    """
    (l3, two_l3, t2_lo, t2_hi, t2_mid, w2_lo, w2_hi, windowed, pair, f1c, f1s, f1l, f2c, f2s, f2l, folds, fold_all,
     circles, fold_breaks, pair_scale, outer, outer_all, outer_breaks, inv_l3, walk) = search
    if walk is not None and t2_lo <= t2_0 <= t2_hi:
        return _search_pair(search, walk, p_r, p_z, rho2, base, w2_0, a * f1c - b * f1s - f1l,
                            a * f2c - b * f2s - f2l, t2_0, floor, w2, ceiling)
    here = w2_lo <= w2_0 <= w2_hi and (not windowed or t2_lo - EPS_RAD <= t2_0 <= t2_hi + EPS_RAD)
    if here and folds:
        here = fold_all
        for sc, ss, sl in folds:
            if (a * sc - b * ss - sl >= -EPS_M) != fold_all:
                here = not fold_all
                break
    if here and outer:
        here = _outer_ok(p_r, p_z, outer, outer_all, c0, s0, -EPS_M)
    return _enumerate(search, p_r, p_z, rho2, base, t2_0, here, floor, w2, ceiling)


def _enumerate(search: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, t2_0: float, here: bool,
               floor: float, w2: float, ceiling: float) -> float | None:
    """:func:`_search` by listing every breakpoint (``here``: whether ``t2_0`` is feasible).

    The breakpoints are tried in order of their distance to ``t2_0`` (the key), and the search gives
    up (None) once ``floor + w2 * (key - KEY_SLACK)^2 > ceiling``: every later luff then costs the
    caller more than its best side so far (``ceiling = inf``: never).
    """
    (l3, two_l3, t2_lo, t2_hi, t2_mid, w2_lo, w2_hi, windowed, pair, f1c, f1s, f1l, f2c, f2s, f2l, folds, fold_all,
     circles, fold_breaks, pair_scale, outer, outer_all, outer_breaks, inv_l3, _) = search
    # The breakpoints of planar.breakpoints, in its order, those outside the luff window dropped.
    cands = [(abs(t2_lo - t2_0), t2_lo), (abs(t2_hi - t2_0), t2_hi)]
    lo_w, hi_w = t2_lo - EPS_RAD, t2_hi + EPS_RAD
    rho = math.sqrt(rho2)
    pairs: list[tuple[float, float]] = []
    if rho > 0.0:
        gamma = math.atan2(p_z, p_r)
        inv = 1.0 / rho
        for numer in circles:
            pairs.append((-gamma, (rho2 + numer) * pair_scale * inv))
        for fold, l3c in fold_breaks:
            pairs.append((-gamma - fold, l3c * inv))
    for phi0, cos_p, sin_p in outer_breaks:
        pairs.append((phi0, (p_r * cos_p - p_z * sin_p) * inv_l3))
    for mid0, arg in pairs:
        if -1.0 - ACOS_TOL <= arg <= 1.0 + ACOS_TOL:
            half = math.acos(-1.0 if arg < -1.0 else (1.0 if arg > 1.0 else arg))
            # wrapped about the window centre: v - 2 pi round(v / 2 pi), where round(...) is 0 for |v| <= pi
            v = mid0 - half - t2_mid
            v = (v if -_PI <= v <= _PI else v - TAU * round(v / TAU)) + t2_mid
            if not windowed or lo_w <= v <= hi_w:
                cands.append((abs(v - t2_0), v))
            v = mid0 + half - t2_mid
            v = (v if -_PI <= v <= _PI else v - TAU * round(v / TAU)) + t2_mid
            if not windowed or lo_w <= v <= hi_w:
                cands.append((abs(v - t2_0), v))
    if not here:
        cands.sort(key=_KEY)  # stable: equal keys keep the breakpoint order
    bounded = ceiling < _INF and not here
    for key, t2 in cands:
        if bounded:
            slack = key - KEY_SLACK
            if slack > 0.0 and floor + w2 * slack * slack > ceiling:
                return None  # this breakpoint and every later one cost more than the caller's best
        c, s = math.cos(t2), math.sin(t2)
        a = p_r * c - p_z * s
        w2_t = base - two_l3 * a
        if not (w2_lo <= w2_t <= w2_hi):
            continue
        b = p_r * s + p_z * c
        if pair:
            ok = a * f1c - b * f1s - f1l >= -EPS_M and a * f2c - b * f2s - f2l >= -EPS_M
        else:
            ok = fold_all or not folds
            for sc, ss, sl in folds:
                if (a * sc - b * ss - sl >= -EPS_M) != fold_all:
                    ok = not fold_all
                    break
        if ok and outer:
            ok = _outer_ok(p_r, p_z, outer, outer_all, c, s, -EPS_M)
        if ok:
            return t2_0 if here else t2
    return None


def _search_pair(search: tuple[Any, ...], walk: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float,
                 w2_0: float, g1: float, g2: float, t2_0: float, floor: float, w2: float,
                 ceiling: float) -> float | None:
    """:func:`_search` for the usual limits (``walk`` is not None), ``t2_0`` within the luff window.

    ``w2_0``, ``g1``, ``g2``: |w|^2 and the two fold-line values at ``t2_0``. :func:`_walk` finds
    the answer when ``t2_0`` is infeasible and the walk decides, else :func:`_enumerate`.
    """
    if walk[15] <= w2_0 <= walk[16] and g1 >= -EPS_M and g2 >= -EPS_M:  # t2_0 is feasible (w2_lo, w2_hi)
        return _enumerate(search, p_r, p_z, rho2, base, t2_0, True, floor, w2, ceiling)
    found = _walk(walk, p_r, p_z, rho2, base, w2_0, g1, g2, t2_0, floor, w2, ceiling)
    if found != found:  # NaN: undecided
        return _enumerate(search, p_r, p_z, rho2, base, t2_0, False, floor, w2, ceiling)
    return found


def _walk(walk: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, w2_0: float, g1: float,
          g2: float, t2_0: float, floor: float, w2: float, ceiling: float) -> float | None:
    """:func:`_enumerate`'s answer for an infeasible ``t2_0``, found without listing the breakpoints (docs/ik.md).

    Each constraint holds on one arc of luffs or off one, so upwards and downwards from ``t2_0`` the
    feasible set begins no nearer than the farthest next boundary of the constraints ``t2_0``
    violates. The walk takes the nearer of those two breakpoints (by the enumeration's formulas);
    when the enumeration's test passes there and every other constraint holds with a margin, it is
    the answer. The margins, each a constraint's Lipschitz constant times ``WALK_DELTA`` [rad] on
    its value, keep every other breakpoint more than ``WALK_DELTA`` from the luffs judged.
    ``w2_0``, ``g1``, ``g2``: |w|^2 and the two fold-line values at ``t2_0``; ``floor``, ``w2``,
    ``ceiling``: the enumeration's bound.

    Returns None when no luff qualifies, NaN (undecided: enumerate) when a margin fails, at a
    tangency, when a second jump would be needed, or when the other way may be as near.
    """
    (dmin2, dmax2, numer_min, numer_max, pair_scale, t2_mid, lo_a, lo_l3c, hi_a, hi_l3c, narrow, two_l3_delta,
     two_l3, t2_lo, t2_hi, w2_lo, w2_hi, f1c, f1s, f1l, f2c, f2s, f2l) = walk
    rho = math.sqrt(rho2)
    if not WALK_RHO[0] <= rho <= WALK_RHO[1]:
        return _UNSURE
    m_w, m_f = two_l3_delta * rho, WALK_DELTA * rho  # the margins of |w|^2 [m^2] and of the fold lines [m]
    # The violated constraints (bits: 1 |w| >= Dmin, 2 |w| <= Dmax, 4 and 8 the fold lines), each by its margin.
    if w2_0 < dmin2 - m_w:
        mask = 1
    elif w2_0 > dmax2 + m_w:
        mask = 2
    elif w2_lo <= w2_0 <= w2_hi:
        mask = 0
    else:
        return _UNSURE
    if g1 < -m_f:
        mask |= 4
    elif g1 < -EPS_M:
        return _UNSURE
    if narrow:
        if g2 < -m_f:
            mask |= 8
        elif g2 < -EPS_M:
            return _UNSURE
    elif g2 < -EPS_M and not mask & 4:
        return _UNSURE  # the line of g1 (a 180-deg fold window), rounded apart
    if not mask:
        return _UNSURE
    gamma, inv = math.atan2(p_z, p_r), 1.0 / rho
    # The first jump each way, to the farthest next boundary of the violated constraints: its distance from t2_0
    # [rad], the breakpoint (centre mid0 and offset -+acos, by the enumeration's formulas) and its constraint.
    up = dn = -1.0
    up_mid = up_off = dn_mid = dn_off = 0.0
    up_gen = dn_gen = 0
    for bit in _BITS[mask]:
        if bit == 1:
            mid0, arg, inside = -gamma, (rho2 + numer_min) * pair_scale * inv, False
        elif bit == 2:
            mid0, arg, inside = -gamma, (rho2 + numer_max) * pair_scale * inv, True
        elif bit == 4:
            mid0, arg, inside = -gamma - lo_a, lo_l3c * inv, True
        else:
            mid0, arg, inside = -gamma - hi_a, hi_l3c * inv, False
        if not -1.0 + WALK_TANGENT <= arg <= 1.0 - WALK_TANGENT:
            if abs(arg) < 1.0 + WALK_TANGENT:
                return _UNSURE  # a tangency
            # inside its arc needs cos >= arg > 1, outside it cos <= arg < -1: it holds nowhere (else
            # everywhere, which a violated constraint cannot)
            return None if (arg > 0.0) == inside else _UNSURE
        half = math.acos(arg)
        d = t2_0 - mid0
        if not -_PI <= d <= _PI:
            d -= TAU * round(d / TAU)
        if inside:  # violated off the arc |d| <= half: entered at mid0 - half going up, at mid0 + half going down
            to_up = -half - d if d < 0.0 else TAU - half - d
            to_dn = TAU - half - half - to_up
            off = -half
        else:  # violated on the arc |d| < half: left at mid0 + half going up, at mid0 - half going down
            to_up = half - d
            to_dn = half + half - to_up
            off = half
        if to_up > up:
            up, up_mid, up_off, up_gen = to_up, mid0, off, bit
        if to_dn > dn:
            dn, dn_mid, dn_off, dn_gen = to_dn, mid0, -off, bit
    # The nearer way; if it has no breakpoint in the luff window, the other, with no competitor.
    if up <= dn:
        key, other, mid0, off, gen, far_mid, far_off, far_gen = up, dn, up_mid, up_off, up_gen, dn_mid, dn_off, dn_gen
    else:
        key, other, mid0, off, gen, far_mid, far_off, far_gen = dn, up, dn_mid, dn_off, dn_gen, up_mid, up_off, up_gen
    v = mid0 + off - t2_mid
    x = (v if -_PI <= v <= _PI else v - TAU * round(v / TAU)) + t2_mid
    if not t2_lo + WALK_DELTA < x < t2_hi - WALK_DELTA:
        if t2_lo - WALK_DELTA <= x <= t2_hi + WALK_DELTA:
            return _UNSURE  # at a window end
        v = far_mid + far_off - t2_mid
        x = (v if -_PI <= v <= _PI else v - TAU * round(v / TAU)) + t2_mid
        key, other, gen = other, _INF, far_gen
        if not t2_lo + WALK_DELTA < x < t2_hi - WALK_DELTA:
            return None if x < t2_lo - WALK_DELTA or x > t2_hi + WALK_DELTA else _UNSURE
    if abs(abs(x - t2_0) - key) > WALK_DELTA:
        return _UNSURE  # not the breakpoint at that distance (a luff window of nearly 360 deg)
    c, s = math.cos(x), math.sin(x)
    a = p_r * c - p_z * s
    b = p_r * s + p_z * c
    w2_x = base - two_l3 * a
    g1 = a * f1c - b * f1s - f1l
    g2 = a * f2c - b * f2s - f2l
    if not (w2_lo <= w2_x <= w2_hi and g1 >= -EPS_M and g2 >= -EPS_M):
        return _UNSURE  # the enumeration's test fails here (another jump, or its own boundary rounds out)
    if other - key <= WALK_DELTA or (gen != 1 and w2_x <= dmin2 + m_w) or (gen != 2 and w2_x >= dmax2 - m_w) \
            or (gen != 4 and g1 <= m_f) or (narrow and gen != 8 and g2 <= m_f):
        return _UNSURE  # the other way may be as near, or another boundary is within WALK_DELTA
    if ceiling < _INF:  # the enumeration's bound at the answer's key (every earlier key is smaller)
        key = abs(x - t2_0) - KEY_SLACK
        if key > 0.0 and floor + w2 * key * key > ceiling:
            return None
    return x


def _outer_ok(p_r: float, p_z: float, outer: tuple[tuple[float, float, float, float, float], ...],
              outer_all: bool, c: float, s: float, margin: float) -> bool:
    """The outer-boom window test of :func:`robocrane.kinematics.planar.outer_ok` (slack ``margin`` [m])."""
    for cos_p, sin_p, sign, l3c, l3s in outer:
        if (sign * ((p_r * cos_p - p_z * sin_p) - (l3c * c + l3s * s)) >= margin) != outer_all:
            return not outer_all
    return outer_all
