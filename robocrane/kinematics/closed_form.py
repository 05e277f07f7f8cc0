"""The closed-form IK of the crane of Table 2, written once: compiled kernels over the crane's geometry.

Every function here is plain Python over named values, compiled by numba (``@njit(cache=True)``); under
``NUMBA_DISABLE_JIT=1`` the same code runs uncompiled. ``g`` is the crane's geometry value
(:func:`robocrane.kinematics.geometry.crane_geometry`, ``crane.geometry``); the kernels read its fields
by name. The batched forms are compiled loops over the scalar kernels. The derivation is in docs/ik.md.

In the boom plane (signed radius ``p_r``, height ``p_z`` above the inner-boom pivot) each luff ``t2``
fixes the rest: the outer boom points from the knuckle to the tip. The feasible luffs form a union of
intervals whose ends are among at most 14 breakpoints (the luff window's ends, ``-gamma -+ acos(...)``
for the least and greatest extension, each fold line and each outer-boom line). The policies choose a
luff among them; both sides of the slew axis (front and over the top) are solved, and the one nearer the
start in the joint metric wins (front on ties).

numba passes a tuple by value, field by field, so each call of a compiled function that LLVM does not inline
copies the whole geometry value (about 85 numbers). The per-target chain of the solve is therefore inlined by
numba itself (``inline="always"``: :func:`checked`, :func:`solve`, :func:`recheck`, :func:`choose_luff`,
:func:`nearest_luff`; and in :mod:`robocrane.kinematics.nearest_point` the answer to an unreachable target): the
same functions, compiled into their callers (docs/benchmarks.md, "The geometry value passed by value").
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.extending import overload

from robocrane.kinematics.geometry import CLEAR_MARGIN_M, EPS_M, EPS_RAD, TAU, Geometry

#: Redundancy policies (docs/ik.md).
NEAREST, MIN_EXTENSION, EXTENSION, LUFF = 0, 1, 2, 3
#: Telescoping modes: d4 first, then d5, d6, d7; or every section at the same fraction of its stroke.
SEQUENTIAL, SYNCHRONOUS = 0, 1
#: Knuckle choice of the policy EXTENSION: the one nearest the start luff, the higher, or the lower.
ANY, UP, DOWN = 0, 1, 2
#: acos arguments within this of +-1 are tangencies and are clipped, not dropped.
ACOS_TOL = 1e-12
#: Keys of "min-extension" within this of the least [m^2] are ties, broken by the distance to the start luff.
TIE_M2 = 1e-9
#: Slack of :func:`within_reach` [m], far above rounding: it only skips searches that cannot succeed.
REACH_TOL_M = 1e-9
#: Joint-limit tolerance of the re-check of any answer ([rad] or [m]): overshoots up to this are rounding
#: and clipped onto the limit, larger ones make the answer a failure.
LIMIT_TOL = 1e-9
#: Re-check verdicts of :func:`recheck` (a bit set; 0 means within the limits and the window).
OUT_OF_LIMITS, OUT_OF_WINDOW, NOT_FINITE = 1, 2, 4


@njit(cache=True)
def unpack(g) -> Geometry:
    """The geometry value ``g`` (``crane.geometry``, a structured array) as the named tuple the kernels read."""
    r = g[0]
    return Geometry(
        r["l1"], r["l3"], r["l3sq"],
        (r["lower"][0], r["lower"][1], r["lower"][2], r["lower"][3], r["lower"][4], r["lower"][5], r["lower"][6]),
        (r["upper"][0], r["upper"][1], r["upper"][2], r["upper"][3], r["upper"][4], r["upper"][5], r["upper"][6]),
        r["t2_mid"], r["t3_mid"], r["t2_full"], r["cos_t2_lo"], r["sin_t2_lo"], r["cos_t2_hi"], r["sin_t2_hi"],
        r["d_min"], r["d_max"], r["w2_lo"], r["w2_hi"], r["clear_w2_lo"], r["clear_w2_hi"],
        r["n_fold"], (r["fold_cos"][0], r["fold_cos"][1]), (r["fold_sin"][0], r["fold_sin"][1]),
        (r["fold_sign"][0], r["fold_sign"][1]), r["fold_all"], r["n_fold_breaks"],
        (r["fold_break"][0], r["fold_break"][1]),
        r["n_outer"], (r["outer_phi"][0], r["outer_phi"][1]), (r["outer_cos"][0], r["outer_cos"][1]),
        (r["outer_sin"][0], r["outer_sin"][1]), (r["outer_sign"][0], r["outer_sign"][1]), r["outer_all"],
        r["n_outer_breaks"], r["has_window"], r["outer_lo"], r["outer_hi"],
        (r["weights"][0], r["weights"][1], r["weights"][2], r["weights"][3]),
        (r["tele_lo"][0], r["tele_lo"][1], r["tele_lo"][2], r["tele_lo"][3]),
        (r["tele_span"][0], r["tele_span"][1], r["tele_span"][2], r["tele_span"][3]),
        r["tele_total"],
    )


def as_geometry(g):
    """``g`` as the :class:`~robocrane.kinematics.geometry.Geometry` named tuple: unpacked from ``crane.geometry``,
    or ``g`` itself when it is one already.

    Every kernel starts with it, so each takes either form: the structured array is cheap to pass from Python,
    the named tuple cheap to read (and a no-op to pass on, decided when the caller compiles).
    """
    return g if isinstance(g, tuple) else unpack(g)


@overload(as_geometry)
def as_geometry_compiled(g):
    """:func:`as_geometry` in compiled code: chosen by the argument's type when the caller compiles."""
    if isinstance(g, types.BaseTuple):
        return lambda g: g
    return lambda g: unpack(g)


@njit(cache=True)
def wrap(angle: float) -> float:
    """``angle`` [rad] wrapped to [-pi, pi] (``angle - 2 pi rint(angle / 2 pi)``)."""
    return angle - TAU * np.rint(angle / TAU)


@njit(cache=True)
def lines_ok(g, p_r: float, p_z: float, c: float, s: float, margin: float) -> bool:
    """Whether the fold lines and the outer-boom lines hold for the luff with cos ``c``, sin ``s``.

    Each line's signed distance [m] must be at least ``margin`` (``-EPS_M`` for feasibility).
    """
    k = as_geometry(g)
    if k.n_fold > 0:
        a = p_r * c - p_z * s
        b = p_r * s + p_z * c
        one = k.fold_sign[0] * (a * k.fold_cos[0] - b * k.fold_sin[0] - k.l3 * k.fold_cos[0]) >= margin
        two = k.fold_sign[1] * (a * k.fold_cos[1] - b * k.fold_sin[1] - k.l3 * k.fold_cos[1]) >= margin
        if not ((one and two) if k.fold_all else (one or two)):
            return False
    if k.n_outer > 0:
        one = k.outer_sign[0] * ((p_r * k.outer_cos[0] - p_z * k.outer_sin[0])
                                 - k.l3 * (k.outer_cos[0] * c + k.outer_sin[0] * s)) >= margin
        two = k.outer_sign[1] * ((p_r * k.outer_cos[1] - p_z * k.outer_sin[1])
                                 - k.l3 * (k.outer_cos[1] * c + k.outer_sin[1] * s)) >= margin
        if not ((one and two) if k.outer_all else (one or two)):
            return False
    return True


@njit(cache=True)
def feasible_cs(g, p_r: float, p_z: float, t2: float, c: float, s: float) -> bool:
    """Whether luff ``t2`` [rad] (cos ``c``, sin ``s``) reaches ``(p_r, p_z)`` within every limit (slack EPS_M)."""
    k = as_geometry(g)
    w2 = p_r * p_r + p_z * p_z + k.l3sq - 2.0 * k.l3 * (p_r * c - p_z * s)
    if not (k.w2_lo <= w2 <= k.w2_hi):  # also False for NaN
        return False
    if not k.t2_full and not (k.lower[1] - EPS_RAD <= t2 <= k.upper[1] + EPS_RAD):
        return False
    return lines_ok(k, p_r, p_z, c, s, -EPS_M)


@njit(cache=True)
def feasible(g, p_r: float, p_z: float, t2: float) -> bool:
    """:func:`feasible_cs` computing the cosine and sine of ``t2`` itself."""
    k = as_geometry(g)
    return feasible_cs(k, p_r, p_z, t2, math.cos(t2), math.sin(t2))


@njit(cache=True)
def clear(g, p_r: float, p_z: float, c: float, s: float) -> bool:
    """Whether the luff with cos ``c``, sin ``s`` reaches with every length slack at least CLEAR_MARGIN_M.

    The luff window is not tested (the caller's luff lies in it).
    """
    k = as_geometry(g)
    w2 = p_r * p_r + p_z * p_z + k.l3sq - 2.0 * k.l3 * (p_r * c - p_z * s)
    if not (k.clear_w2_lo <= w2 <= k.clear_w2_hi):
        return False
    return lines_ok(k, p_r, p_z, c, s, CLEAR_MARGIN_M)


@njit(cache=True)
def within_reach(g, rho: float) -> bool:
    """Whether a planar target ``rho`` [m] from the pivot passes the triangle inequality of the booms.

    The knuckle is l3 from the pivot and the tip D in [d_min, d_max] from the knuckle, so no luff reaches a
    target outside ``[max(d_min - l3, l3 - d_max, 0), l3 + d_max]`` (with REACH_TOL_M of slack): a cheap
    exact refusal before the breakpoint search.
    """
    k = as_geometry(g)
    return max(k.d_min - k.l3, k.l3 - k.d_max) - REACH_TOL_M <= rho <= k.l3 + k.d_max + REACH_TOL_M


@njit(cache=True)
def n_breakpoint_pairs(k) -> int:
    """How many pairs :func:`breakpoint_pair` has: window ends, the two extension circles, fold and outer lines."""
    return 3 + k.n_fold_breaks + k.n_outer_breaks


@njit(cache=True)
def breakpoint_pair(g, p_r: float, p_z: float, rho: float, gamma: float, j: int):
    """Pair ``j`` of breakpoints: ``(exists, t2_a, cos_a, sin_a, t2_b, cos_b, sin_b)``.

    ``rho``, ``gamma`` are the length and angle of ``p = (p_r, p_z)``. Pair 0 is the luff window's ends; the
    others are ``base -+ acos(arg)`` (``a`` the minus one), mapped into the luff window by whole turns: the least
    and the greatest extension (``base = -gamma``), each fold line ``a`` (``base = -gamma - a``) and each
    outer-boom line ``phi0`` (``base = phi0``). The cosines and sines come from the angle-sum formulas, with
    ``cos(acos(arg)) = arg``: no further transcendental call. A pair that does not exist (no such angle, or a
    target at the pivot) has ``exists`` False.
    """
    k = as_geometry(g)
    if j == 0:
        return True, k.lower[1], k.cos_t2_lo, k.sin_t2_lo, k.upper[1], k.cos_t2_hi, k.sin_t2_hi
    nothing = (False, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0)
    m = j - 3
    if m < k.n_fold_breaks:  # extension circles (j = 1, 2) and fold lines: base -gamma - a, needs rho > 0
        if not rho > 0.0:
            return nothing
        cos_g, sin_g = p_r / rho, p_z / rho
        if j < 3:
            d = k.d_min if j == 1 else k.d_max
            arg = (rho * rho + (k.l3sq - d * d)) * (0.5 / k.l3) / rho
            base, cb, sb = -gamma, cos_g, -sin_g
        else:
            ca, sa = k.fold_cos[m], k.fold_sin[m]  # the fold line a = lower, upper fold limit
            arg = k.l3 * ca / rho
            base, cb, sb = -gamma - k.fold_break[m], cos_g * ca - sin_g * sa, -(sin_g * ca + cos_g * sa)
    else:
        m -= k.n_fold_breaks
        arg = (p_r * k.outer_cos[m] - p_z * k.outer_sin[m]) / k.l3
        base, cb, sb = k.outer_phi[m], k.outer_cos[m], k.outer_sin[m]
    if not abs(arg) <= 1.0 + ACOS_TOL:
        return nothing
    arg = min(max(arg, -1.0), 1.0)
    half = math.acos(arg)
    sh = math.sqrt(1.0 - arg * arg)
    mid = k.t2_mid
    t_a = mid + wrap(base - half - mid)
    t_b = mid + wrap(base + half - mid)
    return True, t_a, cb * arg + sb * sh, sb * arg - cb * sh, t_b, cb * arg - sb * sh, sb * arg + cb * sh


@njit(cache=True)
def reachable_planar(g, p_r: float, p_z: float) -> bool:
    """The exact planar workspace test: some breakpoint is feasible."""
    k = as_geometry(g)
    rho = math.sqrt(p_r * p_r + p_z * p_z)  # (inf past 1e154 m: out of reach, as it is)
    if not within_reach(k, rho):
        return False
    gamma = math.atan2(p_z, p_r)
    for j in range(n_breakpoint_pairs(k)):
        exists, t_a, c_a, s_a, t_b, c_b, s_b = breakpoint_pair(k, p_r, p_z, rho, gamma, j)
        if exists and (feasible_cs(k, p_r, p_z, t_a, c_a, s_a) or feasible_cs(k, p_r, p_z, t_b, c_b, s_b)):
            return True
    return False


@njit(cache=True, inline="always")
def nearest_luff(g, p_r: float, p_z: float, t2_0: float, c0: float, s0: float):
    """Policy "nearest": ``(found, t2, cos, sin)``, the start luff if it reaches, else the nearest feasible breakpoint.

    The start luff is taken at once when it reaches with every slack above CLEAR_MARGIN_M; otherwise it
    is taken when it is feasible and some breakpoint is (so the verdict is the workspace test's), else the
    feasible breakpoint nearest to it (the first in breakpoint order on ties).
    """
    k = as_geometry(g)
    if clear(k, p_r, p_z, c0, s0):
        return True, t2_0, c0, s0
    rho = math.sqrt(p_r * p_r + p_z * p_z)  # (inf past 1e154 m: out of reach, as it is)
    if not within_reach(k, rho):
        return False, 0.0, 1.0, 0.0
    gamma = math.atan2(p_z, p_r)
    best, best_t, best_c, best_s = math.inf, 0.0, 1.0, 0.0
    for j in range(n_breakpoint_pairs(k)):
        exists, t_a, c_a, s_a, t_b, c_b, s_b = breakpoint_pair(k, p_r, p_z, rho, gamma, j)
        if not exists:
            continue
        if abs(t_a - t2_0) < best and feasible_cs(k, p_r, p_z, t_a, c_a, s_a):
            best, best_t, best_c, best_s = abs(t_a - t2_0), t_a, c_a, s_a
        if abs(t_b - t2_0) < best and feasible_cs(k, p_r, p_z, t_b, c_b, s_b):
            best, best_t, best_c, best_s = abs(t_b - t2_0), t_b, c_b, s_b
    if best == math.inf:
        return False, 0.0, 1.0, 0.0
    if feasible_cs(k, p_r, p_z, t2_0, c0, s0):
        return True, t2_0, c0, s0
    return True, best_t, best_c, best_s


@njit(cache=True)
def min_extension_luff(g, p_r: float, p_z: float, t2_0: float):
    """Policy "min-extension": ``(found, t2, cos, sin)``, the feasible luff of the least total extension.

    Candidates: the luff aiming the knuckle at the target (``-gamma``, the unconstrained minimum of
    ``|w|^2``) when feasible, and every feasible breakpoint; keys within TIE_M2 of the least are ties,
    broken by the distance to ``t2_0`` (then by candidate order).
    """
    k = as_geometry(g)
    rho = math.sqrt(p_r * p_r + p_z * p_z)  # (inf past 1e154 m: out of reach, as it is)
    if not within_reach(k, rho):
        return False, 0.0, 1.0, 0.0
    base = p_r * p_r + p_z * p_z + k.l3sq
    least = math.inf
    gamma = math.atan2(p_z, p_r)
    star = k.t2_mid + wrap(-gamma - k.t2_mid)
    c_star, s_star = math.cos(star), math.sin(star)
    star_ok = feasible_cs(k, p_r, p_z, star, c_star, s_star)
    if star_ok:
        least = base - 2.0 * k.l3 * (p_r * c_star - p_z * s_star)
    for j in range(n_breakpoint_pairs(k)):  # pass 1: the least key
        exists, t_a, c_a, s_a, t_b, c_b, s_b = breakpoint_pair(k, p_r, p_z, rho, gamma, j)
        if exists:
            if feasible_cs(k, p_r, p_z, t_a, c_a, s_a):
                least = min(least, base - 2.0 * k.l3 * (p_r * c_a - p_z * s_a))
            if feasible_cs(k, p_r, p_z, t_b, c_b, s_b):
                least = min(least, base - 2.0 * k.l3 * (p_r * c_b - p_z * s_b))
    if least == math.inf:
        return False, 0.0, 1.0, 0.0
    limit = least + TIE_M2
    best, best_t, best_c, best_s = math.inf, 0.0, 1.0, 0.0
    if star_ok and base - 2.0 * k.l3 * (p_r * c_star - p_z * s_star) <= limit:
        best, best_t, best_c, best_s = abs(star - t2_0), star, c_star, s_star
    for j in range(n_breakpoint_pairs(k)):  # pass 2: the tied candidate nearest t2_0
        exists, t_a, c_a, s_a, t_b, c_b, s_b = breakpoint_pair(k, p_r, p_z, rho, gamma, j)
        if not exists:
            continue
        if (abs(t_a - t2_0) < best and feasible_cs(k, p_r, p_z, t_a, c_a, s_a)
                and base - 2.0 * k.l3 * (p_r * c_a - p_z * s_a) <= limit):
            best, best_t, best_c, best_s = abs(t_a - t2_0), t_a, c_a, s_a
        if (abs(t_b - t2_0) < best and feasible_cs(k, p_r, p_z, t_b, c_b, s_b)
                and base - 2.0 * k.l3 * (p_r * c_b - p_z * s_b) <= limit):
            best, best_t, best_c, best_s = abs(t_b - t2_0), t_b, c_b, s_b
    return True, best_t, best_c, best_s


@njit(cache=True)
def extension_luffs(g, p_r: float, p_z: float, ext: float):
    """The two luffs with total extension ``ext`` [m] (law of cosines): ``(exists, up, down)`` [rad].

    ``up`` is the higher knuckle (the larger ``-sin t2``); both mapped into the luff window by whole turns.
    """
    k = as_geometry(g)
    rho = math.sqrt(p_r * p_r + p_z * p_z)  # (inf past 1e154 m: out of reach, as it is)
    if not rho > 0.0:
        return False, 0.0, 0.0
    arg = (rho * rho + (k.l3sq - ext * ext)) * (0.5 / k.l3) / rho
    if not abs(arg) <= 1.0 + ACOS_TOL:
        return False, 0.0, 0.0
    half = math.acos(min(max(arg, -1.0), 1.0))
    gamma = math.atan2(p_z, p_r)
    t_a = k.t2_mid + wrap(-gamma - half - k.t2_mid)
    t_b = k.t2_mid + wrap(-gamma + half - k.t2_mid)
    if math.sin(t_a) <= math.sin(t_b):  # the knuckle's height is l1 - l3 sin t2
        return True, t_a, t_b
    return True, t_b, t_a


@njit(cache=True)
def extension_luff(g, p_r: float, p_z: float, t2_0: float, ext: float, knuckle: int):
    """Policy "extension": ``(found, t2)``, the chosen knuckle's luff if feasible.

    With ``knuckle`` ANY: the feasible one of the two nearest ``t2_0`` (the up knuckle on ties).
    """
    k = as_geometry(g)
    exists, up, down = extension_luffs(k, p_r, p_z, ext)
    if not exists:
        return False, 0.0
    up_ok = knuckle != DOWN and feasible(k, p_r, p_z, up)
    down_ok = knuckle != UP and feasible(k, p_r, p_z, down)
    if up_ok and down_ok:
        return True, (down if abs(down - t2_0) < abs(up - t2_0) else up)
    if up_ok:
        return True, up
    if down_ok:
        return True, down
    return False, 0.0


@njit(cache=True, inline="always")
def choose_luff(g, p_r: float, p_z: float, t2_0: float, c0: float, s0: float, policy: int, value: float,
                knuckle: int):
    """The luff ``policy`` picks for the planar target: ``(found, t2, cos, sin)``."""
    k = as_geometry(g)
    if policy == NEAREST:
        return nearest_luff(k, p_r, p_z, t2_0, c0, s0)
    if policy == MIN_EXTENSION:
        return min_extension_luff(k, p_r, p_z, t2_0)
    if policy == EXTENSION:
        found, t2 = extension_luff(k, p_r, p_z, t2_0, value, knuckle)
    else:
        found, t2 = feasible(k, p_r, p_z, value), value
    return found, t2, math.cos(t2), math.sin(t2)


@njit(cache=True)
def aim(g, p_r: float, p_z: float, t2: float, c: float, s: float):
    """The fold angle and total extension that aim the outer boom at ``(p_r, p_z)`` from luff ``t2``, unclipped.

    The outer boom points from the knuckle to the tip: ``w = p - l3 (cos t2, -sin t2)``, ``D = |w|``,
    ``t2 + t3 = atan2(w_r, w_z)``; ``t3`` is taken within half a turn of the fold window's centre.
    Returns ``(t3 [rad], D [m])``.
    """
    k = as_geometry(g)
    w_r = p_r - k.l3 * c
    w_z = p_z + k.l3 * s
    return wrap(math.atan2(w_r, w_z) - t2 - k.t3_mid) + k.t3_mid, math.sqrt(w_r * w_r + w_z * w_z)


@njit(cache=True)
def complete_cs(g, p_r: float, p_z: float, t2: float, c: float, s: float):
    """:func:`aim` for luff ``t2`` (cos ``c``, sin ``s``), clipped into the limits: ``(t2, t3 [rad], D [m])``.

    Clipping only removes rounding for a feasible luff.
    """
    k = as_geometry(g)
    if t2 < k.lower[1] or t2 > k.upper[1]:
        t2 = min(max(t2, k.lower[1]), k.upper[1])
        c, s = math.cos(t2), math.sin(t2)
    t3, ext = aim(k, p_r, p_z, t2, c, s)
    return t2, min(max(t3, k.lower[2]), k.upper[2]), min(max(ext, k.d_min), k.d_max)


@njit(cache=True)
def complete(g, p_r: float, p_z: float, t2: float):
    """:func:`complete_cs` computing the cosine and sine of ``t2`` itself."""
    k = as_geometry(g)
    return complete_cs(k, p_r, p_z, t2, math.cos(t2), math.sin(t2))


@njit(cache=True)
def slew(g, alpha: float, t1_0: float) -> float:
    """The slew ``alpha + 2 pi n`` inside the slew window nearest ``t1_0`` [rad]; NaN when none is inside."""
    k = as_geometry(g)
    lo, hi = k.lower[0], k.upper[0]
    t = alpha + TAU * np.rint((t1_0 - alpha) / TAU)
    if t > hi + EPS_RAD:
        t -= TAU
    elif t < lo - EPS_RAD:
        t += TAU
    if t < lo - EPS_RAD or t > hi + EPS_RAD:
        return math.nan
    return min(max(t, lo), hi)


@njit(cache=True)
def telescope(g, ext: float, telescoping: int, out) -> None:
    """Split the total extension ``ext`` [m] over ``out[3:7]`` (d4..d7), sequentially or synchronously."""
    k = as_geometry(g)
    if telescoping == SYNCHRONOUS:
        f = (ext - k.d_min) / k.tele_total if k.tele_total > 0.0 else 0.0
        f = min(max(f, 0.0), 1.0)
        for i in range(4):
            out[3 + i] = k.tele_lo[i] + f * k.tele_span[i]
        return
    rest = ext - k.d_min
    for i in range(4):
        take = min(max(rest, 0.0), k.tele_span[i])
        out[3 + i] = k.tele_lo[i] + take
        rest -= take


@njit(cache=True, inline="always")
def solve(g, x: float, y: float, z: float, q0, policy: int, value: float, knuckle: int,
          telescoping: int, out) -> bool:
    """Closed-form IK of one boom-tip target (x, y, z) [m] from ``q0`` (7,): the answer into ``out`` (7,).

    Returns False when no configuration within the limits reaches the target (``out`` is then left as it
    was). The slew candidates are ``atan2(y, x)`` (front, signed radius ``+r``) and ``atan2(y, x) + pi``
    (over the top, ``-r``), each the representative nearest the start slew inside the window (on the slew
    axis: the start slew); each side's luff comes from ``policy``; the side with the least joint-metric
    distance to ``q0`` wins, the front on ties. ``q0``'s slew and luff are clipped into their windows.
    """
    k = as_geometry(g)
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return False
    radius = math.sqrt(x * x + y * y)
    p_z = z - k.l1
    if not within_reach(k, math.sqrt(radius * radius + p_z * p_z)):  # either side, any luff: refused at once
        return False
    t1_0 = min(max(q0[0], k.lower[0]), k.upper[0])
    t2_0 = min(max(q0[1], k.lower[1]), k.upper[1])
    t3_0 = q0[2]
    ext_0 = q0[3] + q0[4] + q0[5] + q0[6]
    c0, s0 = math.cos(t2_0), math.sin(t2_0)
    if radius != 0.0:
        alpha = math.atan2(y, x)
        t1_front, t1_back = slew(k, alpha, t1_0), slew(k, alpha + math.pi, t1_0)
    else:
        t1_front = t1_back = t1_0
    best_cost = math.inf
    b1 = b2 = b3 = b_ext = 0.0
    w = k.weights
    # The side whose slew is nearer goes first, so that the other is often skipped: a side whose slew term
    # alone costs more than the best side cannot win. The order does not change the winner (front on ties).
    back_first = not math.isnan(t1_back) and (math.isnan(t1_front) or abs(t1_back - t1_0) < abs(t1_front - t1_0))
    for turn in range(2):
        front = (turn == 0) != back_first
        t1, p_r = (t1_front, radius) if front else (t1_back, -radius)
        if math.isnan(t1):  # no slew of this side inside the window
            continue
        d1 = t1 - t1_0
        if w[0] * d1 * d1 > best_cost:
            continue
        found, t2, c, s = choose_luff(k, p_r, p_z, t2_0, c0, s0, policy, value, knuckle)
        if not found:
            continue
        t2, t3, ext = complete_cs(k, p_r, p_z, t2, c, s)
        d2, d3, dd = t2 - t2_0, t3 - t3_0, ext - ext_0
        cost = w[0] * d1 * d1 + w[1] * d2 * d2 + w[2] * d3 * d3 + w[3] * dd * dd
        if cost < best_cost or (cost == best_cost and front):
            best_cost, b1, b2, b3, b_ext = cost, t1, t2, t3, ext
    if best_cost == math.inf:
        return False
    out[0], out[1], out[2] = b1, b2, b3
    telescope(k, b_ext, telescoping, out)
    return True


@njit(cache=True)
def slew_sides(g, x: float, y: float):
    """Whether the front and the over-the-top side of a point have a slew inside the window: ``(front, back)``."""
    k = as_geometry(g)
    if x == 0.0 and y == 0.0:  # on the slew axis every slew reaches it
        return True, True
    mid = 0.5 * (k.lower[0] + k.upper[0])
    alpha = math.atan2(y, x)
    return not math.isnan(slew(k, alpha, mid)), not math.isnan(slew(k, alpha + math.pi, mid))


@njit(cache=True)
def reachable(g, x: float, y: float, z: float) -> bool:
    """The exact workspace test of a boom-tip point [m]: a side of the slew axis inside the slew window and
    a feasible breakpoint of its planar problem (what :func:`solve` succeeds on, for any start)."""
    k = as_geometry(g)
    if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
        return False
    radius = math.sqrt(x * x + y * y)
    p_z = z - k.l1
    front, back = slew_sides(k, x, y)
    return (front and reachable_planar(k, radius, p_z)) or (back and reachable_planar(k, -radius, p_z))


@njit(cache=True)
def tip(g, q):
    """The boom-tip position (x, y, z) [m] of configuration ``q`` (7,), by equations 4-6."""
    k = as_geometry(g)
    t23 = q[1] + q[2]
    ext = q[3] + q[4] + q[5] + q[6]
    radial = ext * math.sin(t23) + k.l3 * math.cos(q[1])
    return math.cos(q[0]) * radial, math.sin(q[0]) * radial, ext * math.cos(t23) + k.l1 - k.l3 * math.sin(q[1])


@njit(cache=True, inline="always")
def recheck(g, x: float, y: float, z: float, q, out):
    """Re-check an answer ``q`` (7,) for the target (x, y, z) [m], whatever produced it: ``(verdict, error)``.

    ``out`` receives ``q`` with overshoots of at most LIMIT_TOL (rounding) clipped onto the limits; the
    verdict is 0 or a sum of OUT_OF_LIMITS (a joint beyond a limit by more, clipped all the same),
    OUT_OF_WINDOW (the outer boom outside the crane's window by more) and NOT_FINITE (a NaN or infinity:
    ``out`` is then ``q`` unchanged); ``error`` is the distance [m] from the closed-form FK of ``out`` to
    the target.
    """
    k = as_geometry(g)
    verdict = 0
    for i in range(7):
        v = q[i]
        if not math.isfinite(v):
            verdict |= NOT_FINITE
        elif v < k.lower[i]:
            if v < k.lower[i] - LIMIT_TOL:
                verdict |= OUT_OF_LIMITS
            v = k.lower[i]
        elif v > k.upper[i]:
            if v > k.upper[i] + LIMIT_TOL:
                verdict |= OUT_OF_LIMITS
            v = k.upper[i]
        out[i] = v
    if verdict & NOT_FINITE:
        return verdict, math.inf
    if k.has_window:
        phi = out[1] + out[2]
        if not (k.outer_lo - LIMIT_TOL <= phi <= k.outer_hi + LIMIT_TOL):
            verdict |= OUT_OF_WINDOW
    px, py, pz = tip(k, out)
    dx, dy, dz = px - x, py - y, pz - z
    scale = max(abs(dx), abs(dy), abs(dz))
    if scale == 0.0 or scale == math.inf:
        return verdict, scale
    dx, dy, dz = dx / scale, dy / scale, dz / scale  # the norm without overflow of the squares
    return verdict, scale * math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True, inline="always")
def checked(g, x: float, y: float, z: float, q0, policy: int, value: float, knuckle: int, telescoping: int, out):
    """:func:`solve` and :func:`recheck` in one: ``(solved, verdict, error)``.

    ``solved`` is False when the target is unreachable by the policy (``out`` then holds ``q0``); otherwise
    ``out`` holds the re-checked answer, a success when ``verdict == 0`` and ``error`` is within the tolerance.
    """
    k = as_geometry(g)
    if not solve(k, x, y, z, q0, policy, value, knuckle, telescoping, out):
        for i in range(7):
            out[i] = q0[i]
        return False, 0, math.inf
    verdict, error = recheck(k, x, y, z, out, out)
    return True, verdict, error


@njit(cache=True)
def solve_checked(g, x: float, y: float, z: float, policy: int, value: float, knuckle: int, telescoping: int, q):
    """:func:`checked` of one target, from Python: ``q`` (7,) holds the start and receives the answer.

    Returns ``(solved, verdict, error)``. One array argument fewer than :func:`checked` (the start is read
    before the answer is written): each array costs the call from Python about 0.4 us (issue 13).
    """
    return checked(g, x, y, z, q, policy, value, knuckle, telescoping, q)


@njit(cache=True)
def solve_many(g, points, q0, policy: int, value: float, knuckle: int, telescoping: int, q_out, solved, verdict,
               error) -> None:
    """:func:`checked` of each row of ``points`` (N, 3) from ``q0`` (N, 7) into the (N, ...) outputs."""
    k = as_geometry(g)
    for i in range(points.shape[0]):
        ok, v, e = checked(k, points[i, 0], points[i, 1], points[i, 2], q0[i], policy, value, knuckle, telescoping,
                           q_out[i])
        solved[i], verdict[i], error[i] = ok, v, e


@njit(cache=True)
def recheck_many(g, points, q, q_out, verdict, error) -> None:
    """:func:`recheck` of each row: answers ``q`` (N, 7) for ``points`` (N, 3)."""
    k = as_geometry(g)
    for i in range(points.shape[0]):
        v, e = recheck(k, points[i, 0], points[i, 1], points[i, 2], q[i], q_out[i])
        verdict[i], error[i] = v, e


@njit(cache=True)
def reachable_many(g, points, out) -> None:
    """:func:`reachable` of each row of ``points`` (N, 3) into ``out`` (N,)."""
    k = as_geometry(g)
    for i in range(points.shape[0]):
        out[i] = reachable(k, points[i, 0], points[i, 1], points[i, 2])


@njit(cache=True)
def reachable_planar_many(g, p_r, z, out) -> None:
    """:func:`reachable_planar` of signed radii ``p_r`` and heights ``z`` [m] (N,) into ``out`` (N,)."""
    k = as_geometry(g)
    for i in range(p_r.shape[0]):
        out[i] = reachable_planar(k, p_r[i], z[i] - k.l1)


@njit(cache=True)
def slew_sides_many(g, points, front, back) -> None:
    """:func:`slew_sides` of each row of ``points`` (N, 3) into ``front``, ``back`` (N,)."""
    k = as_geometry(g)
    for i in range(points.shape[0]):
        front[i], back[i] = slew_sides(k, points[i, 0], points[i, 1])
