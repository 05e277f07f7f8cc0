"""The scalar breakpoint search of policy "nearest" in the boom plane: the walk and the enumeration.

When the start luff does not reach the target, :func:`robocrane.kinematics.fast.solve_nearest` asks for
the feasible luff nearest to it (the first in breakpoint order on ties, as the vectorized argmin of
:mod:`robocrane.kinematics.batch_luff`). :func:`walk_luff` finds it from the constraints the start luff
violates, computing only the breakpoints it jumps to, for the usual limits (two fold lines, no
outer-boom window); what it cannot decide with its margins (:data:`WALK_DELTA`, :data:`WALK_TANGENT`)
goes to :func:`enumerate_luffs`, which tries every breakpoint in order of its distance to the start
luff. Both take the constants :func:`robocrane.kinematics.fast.pack` unpacks once per crane; plain floats,
no numpy (docs/ik.md).
"""

from __future__ import annotations

import math
from operator import itemgetter
from typing import Any

from robocrane.kinematics.planar import ACOS_TOL, EPS_M, EPS_RAD, TAU, PlanarLimits

__all__ = ["KEY_SLACK", "WALK_DELTA", "WALK_RHO", "WALK_TANGENT", "enumerate_luffs", "find_luff", "find_luff_pair",
           "fold_lines_ok", "outer_window_ok", "walk_constants", "walk_luff"]

_INF = math.inf
_PI = math.pi
_KEY = itemgetter(0)
#: How far the clipped luff's distance to the start luff can fall below a breakpoint's key [rad]
#: (the clip moves a luff by at most EPS_RAD, and the two differences round apart by a few ulps).
KEY_SLACK = 1e-12
#: The walk's angular margin [rad]: every constraint it does not stop on is at least this far from its
#: boundary, judged by its value against its Lipschitz constant times this (docs/ik.md).
WALK_DELTA = 1e-6
#: The walk leaves acos arguments within this of +-1 (tangencies, where a breakpoint moves fast) to the enumeration.
WALK_TANGENT = 1e-6
#: Distances from the pivot [m] outside which the walk leaves the target to the enumeration.
WALK_RHO = (0.1, 1e6)
_UNSURE = math.nan  # the walk's "undecided"
_BITS = tuple(tuple(bit for bit in (1, 2, 4, 8) if mask & bit) for mask in range(16))  # the set bits of a mask


def walk_constants(lim: PlanarLimits, fold_pair: tuple[float, ...]) -> tuple[Any, ...] | None:
    """The constants of :func:`walk_luff`, or None for the limits it does not handle: it takes a luff window
    under 360 deg, a fold window of at most 180 deg and no outer-boom window (the COPMA 510's);
    ``fold_pair``: the signed coefficients of the two fold lines, as in :func:`robocrane.kinematics.fast.pack`."""
    if lim.t2_full or not lim.fold_all or len(lim.fold_lines) != 2 or lim.outer_lines or lim.l3 < 0.1 \
            or lim.d_max > 100.0 * lim.l3:
        return None
    (lo_a, lo_cos), (hi_a, hi_cos) = (lim.fold_breaks * 2)[:2]  # a 180-deg window has one line (both rays)
    return (lim.d_min * lim.d_min, lim.d_max * lim.d_max, lim.l3sq - lim.d_min * lim.d_min,
            lim.l3sq - lim.d_max * lim.d_max, 0.5 / lim.l3, lim.t2_mid, lo_a, lim.l3 * lo_cos, hi_a,
            lim.l3 * hi_cos, len(lim.fold_breaks) == 2, 2.0 * lim.l3 * WALK_DELTA, 2.0 * lim.l3, lim.t2_lo,
            lim.t2_hi, lim.w2_lo, lim.w2_hi, *fold_pair)


def find_luff(search: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, a: float, b: float,
              w2_0: float, t2_0: float, c0: float, s0: float, floor: float, w2: float, ceiling: float) -> float | None:
    """The breakpoint search of :func:`robocrane.kinematics.fast.luff_nearest` and ``solve_nearest``.

    ``a``, ``b``, ``w2_0``: A, B and |w|^2 at ``t2_0``.

    ``t2_0`` when it is feasible and some breakpoint is (so the solver and the reachability test
    agree); else the feasible breakpoint nearest to ``t2_0``, the first in breakpoint order on ties,
    like the vector argmin; None when none is, or once ``floor + w2 * (key - KEY_SLACK)^2 > ceiling``
    for the answer's distance ``key`` to ``t2_0``: that luff then costs the caller more than its best
    side so far (``ceiling = inf``: never). :func:`walk_luff` finds that breakpoint without listing the
    others when it can decide with margins; else :func:`enumerate_luffs` tries every breakpoint.
    """
    (l3, two_l3, t2_lo, t2_hi, t2_mid, w2_lo, w2_hi, windowed, pair, f1c, f1s, f1l, f2c, f2s, f2l, folds, fold_all,
     circles, fold_breaks, pair_scale, outer, outer_all, outer_breaks, inv_l3, walk) = search
    if walk is not None and t2_lo <= t2_0 <= t2_hi:
        return find_luff_pair(search, walk, p_r, p_z, rho2, base, w2_0, a * f1c - b * f1s - f1l,
                            a * f2c - b * f2s - f2l, t2_0, floor, w2, ceiling)
    here = w2_lo <= w2_0 <= w2_hi and (not windowed or t2_lo - EPS_RAD <= t2_0 <= t2_hi + EPS_RAD)
    if here:
        here = fold_lines_ok(a, b, folds, fold_all, -EPS_M)
    if here and outer:
        here = outer_window_ok(p_r, p_z, outer, outer_all, c0, s0, -EPS_M)
    return enumerate_luffs(search, p_r, p_z, rho2, base, t2_0, here, floor, w2, ceiling)


def enumerate_luffs(search: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, t2_0: float, here: bool,
                    floor: float, w2: float, ceiling: float) -> float | None:
    """:func:`find_luff` by listing every breakpoint (``here``: whether ``t2_0`` is feasible).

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
            ok = fold_lines_ok(a, b, folds, fold_all, -EPS_M)
        if ok and outer:
            ok = outer_window_ok(p_r, p_z, outer, outer_all, c, s, -EPS_M)
        if ok:
            return t2_0 if here else t2
    return None


def find_luff_pair(search: tuple[Any, ...], walk: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float,
                   w2_0: float, g1: float, g2: float, t2_0: float, floor: float, w2: float,
                   ceiling: float) -> float | None:
    """:func:`find_luff` for the usual limits (``walk`` is not None), ``t2_0`` within the luff window.

    ``w2_0``, ``g1``, ``g2``: |w|^2 and the two fold-line values at ``t2_0``. :func:`walk_luff` finds
    the answer when ``t2_0`` is infeasible and the walk decides, else :func:`enumerate_luffs`.
    """
    if walk[15] <= w2_0 <= walk[16] and g1 >= -EPS_M and g2 >= -EPS_M:  # t2_0 is feasible (w2_lo, w2_hi)
        return enumerate_luffs(search, p_r, p_z, rho2, base, t2_0, True, floor, w2, ceiling)
    found = walk_luff(walk, p_r, p_z, rho2, base, w2_0, g1, g2, t2_0, floor, w2, ceiling)
    if found != found:  # NaN: undecided
        return enumerate_luffs(search, p_r, p_z, rho2, base, t2_0, False, floor, w2, ceiling)
    return found


def walk_luff(walk: tuple[Any, ...], p_r: float, p_z: float, rho2: float, base: float, w2_0: float, g1: float,
              g2: float, t2_0: float, floor: float, w2: float, ceiling: float) -> float | None:
    """:func:`enumerate_luffs`'s answer for an infeasible ``t2_0``, found without listing the breakpoints (docs/ik.md).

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


def fold_lines_ok(a: float, b: float, folds: tuple[tuple[float, float, float], ...], fold_all: bool,
                  margin: float) -> bool:
    """The fold-line test of :func:`robocrane.kinematics.planar.feasible` (slack ``margin`` [m]); True without lines.

    ``folds`` holds each line's signed coefficients (:func:`robocrane.kinematics.fast.pack`): the line holds
    when ``A sc - B ss - sl >= margin``; every line must hold (``fold_all``) or one suffices.
    """
    for sc, ss, sl in folds:
        if (a * sc - b * ss - sl >= margin) != fold_all:
            return not fold_all
    return fold_all or not folds


def outer_window_ok(p_r: float, p_z: float, outer: tuple[tuple[float, float, float, float, float], ...],
                    outer_all: bool, c: float, s: float, margin: float) -> bool:
    """The outer-boom window test of :func:`robocrane.kinematics.planar.outer_ok` (slack ``margin`` [m])."""
    for cos_p, sin_p, sign, l3c, l3s in outer:
        if (sign * ((p_r * cos_p - p_z * sin_p) - (l3c * c + l3s * s)) >= margin) != outer_all:
            return not outer_all
    return outer_all
