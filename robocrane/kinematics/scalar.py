"""The scalar closed-form IK in plain Python math: one target per call, no numpy (issue 3).

This is the path of ``Crane.ik`` (:mod:`robocrane.kinematics.fast` inlines its default policy for
the lifting environment). It mirrors the
vectorized solver of :mod:`robocrane.kinematics.backends.closed_form` step for step: the same
formulas in the same order, the same candidate order and the same tie rules, so both return the same
configuration (tests compare them). The derivation is in :mod:`robocrane.kinematics.planar` and
docs/ik.md.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from robocrane.kinematics.fast import luff_nearest, solve_nearest
from robocrane.kinematics.planar import ACOS_TOL, EPS_M, EPS_RAD, TAU, IKConstants, PlanarLimits

POLICIES = ("nearest", "min-extension", "extension", "luff")
TELESCOPING = ("sequential", "synchronous")


def wrap(angle: float) -> float:
    """``angle`` [rad] wrapped to [-pi, pi], by the formula of :func:`robocrane.kinematics.planar.wrap`."""
    return angle - TAU * round(angle / TAU)


def breakpoints(lim: PlanarLimits, p_r: float, p_z: float) -> list[float]:
    """The existing breakpoints of :func:`robocrane.kinematics.planar.breakpoints`, in its order [rad]."""
    out = [lim.t2_lo, lim.t2_hi]
    rho2 = p_r * p_r + p_z * p_z
    rho = math.sqrt(rho2)
    if rho > 0.0:
        gamma = math.atan2(p_z, p_r)
        inv = 1.0 / rho
        for d in (lim.d_min, lim.d_max):
            _pair(out, -gamma, (rho2 + (lim.l3sq - d * d)) * (0.5 / lim.l3) * inv)
        for a, cos_a in lim.fold_breaks:
            _pair(out, -gamma - a, (lim.l3 * cos_a) * inv)
    inv_l3 = 1.0 / lim.l3
    for phi0, cos_p, sin_p in lim.outer_breaks:
        _pair(out, phi0, (p_r * cos_p - p_z * sin_p) * inv_l3)
    mid = lim.t2_mid
    for i in range(2, len(out)):
        v = out[i] - mid
        v -= TAU * round(v / TAU)
        out[i] = v + mid
    return out


def _pair(out: list[float], base: float, cos_arg: float) -> None:
    if abs(cos_arg) <= 1.0 + ACOS_TOL:
        half = math.acos(min(max(cos_arg, -1.0), 1.0))
        out.append(base - half)
        out.append(base + half)


def feasible(lim: PlanarLimits, p_r: float, p_z: float, t2: float, c: float, s: float) -> bool:
    """Scalar :func:`robocrane.kinematics.planar.feasible`; ``c, s`` = cos, sin of ``t2``."""
    a = p_r * c - p_z * s
    w2 = p_r * p_r + p_z * p_z + lim.l3sq - 2.0 * lim.l3 * a
    if not (lim.w2_lo <= w2 <= lim.w2_hi):
        return False
    if not lim.t2_full and not (lim.t2_lo - EPS_RAD <= t2 <= lim.t2_hi + EPS_RAD):
        return False
    if lim.fold_lines:
        b = p_r * s + p_z * c
        oks = [sign * (a * cos_a - b * sin_a - lim.l3 * cos_a) >= -EPS_M for _, cos_a, sin_a, sign in lim.fold_lines]
        if not (all(oks) if lim.fold_all else any(oks)):
            return False
    if not lim.outer_lines:
        return True
    outs = [sign * ((p_r * cos_p - p_z * sin_p) - (l3c * c + l3s * s)) >= -EPS_M
            for _, cos_p, sin_p, sign, l3c, l3s in lim.outer_lines]
    return all(outs) if lim.outer_all else any(outs)


def feasible_at(lim: PlanarLimits, p_r: float, p_z: float, t2: float) -> bool:
    """:func:`feasible` computing cos and sin itself."""
    return feasible(lim, p_r, p_z, t2, math.cos(t2), math.sin(t2))


def complete(lim: PlanarLimits, p_r: float, p_z: float, t2: float) -> tuple[float, float, float]:
    """Scalar :func:`robocrane.kinematics.planar.complete`: ``(t2, t3 [rad], D [m])`` within the limits."""
    t2 = min(max(t2, lim.t2_lo), lim.t2_hi)
    w_r = p_r - lim.l3 * math.cos(t2)
    w_z = p_z + lim.l3 * math.sin(t2)
    ext = min(max(math.hypot(w_r, w_z), lim.d_min), lim.d_max)
    t3 = wrap(math.atan2(w_r, w_z) - t2 - lim.t3_mid) + lim.t3_mid
    return t2, min(max(t3, lim.t3_lo), lim.t3_hi), ext


def reachable_side(lim: PlanarLimits, p_r: float, p_z: float) -> bool:
    """Whether some luff reaches ``p`` (one breakpoint is feasible): the exact planar workspace test."""
    return any(feasible_at(lim, p_r, p_z, t2) for t2 in breakpoints(lim, p_r, p_z))


def choose_luff(lim: PlanarLimits, p_r: float, p_z: float, t2_0: float, policy: str = "nearest",
                value: float = 0.0, knuckle: str | None = None) -> float | None:
    """The luff [rad] that ``policy`` picks for the planar target ``p``, or None when it has none.

    Args:
        lim: Planar limits.
        p_r, p_z: Target relative to the pivot [m] (signed radius, height above the pivot).
        t2_0: Current luff [rad], within its window.
        policy: "nearest", "min-extension", "extension" (``value`` = D [m]) or "luff" (``value`` = t2).
        value: The fixed extension or luff of the last two policies.
        knuckle: For "extension": "up", "down" or None (the one nearest ``t2_0``).
    """
    if policy == "luff":
        return value if feasible_at(lim, p_r, p_z, value) else None
    if policy == "extension":
        best = None
        for t2 in extension_luffs(lim, p_r, p_z, value, knuckle):
            if feasible_at(lim, p_r, p_z, t2) and (best is None or abs(t2 - t2_0) < abs(best - t2_0)):
                best = t2
        return best
    bps = breakpoints(lim, p_r, p_z)
    ok = [t2 for t2 in bps if feasible_at(lim, p_r, p_z, t2)]
    if not ok:
        return None
    if policy == "nearest":
        if feasible_at(lim, p_r, p_z, t2_0):
            return t2_0
        return min(ok, key=lambda t2: abs(t2 - t2_0))  # min keeps the first of equal keys, like argmin
    star = lim.t2_mid + wrap(-math.atan2(p_z, p_r) - lim.t2_mid)  # the luff of the least extension
    if feasible_at(lim, p_r, p_z, star):
        ok = [star] + ok
    rho2 = p_r * p_r + p_z * p_z
    keys = [rho2 + lim.l3sq - 2.0 * lim.l3 * (p_r * math.cos(t2) - p_z * math.sin(t2)) for t2 in ok]
    least = min(keys)
    tied = [t2 for t2, k in zip(ok, keys, strict=True) if k <= least + 1e-9]
    return min(tied, key=lambda t2: abs(t2 - t2_0))


def extension_luffs(lim: PlanarLimits, p_r: float, p_z: float, ext: float, knuckle: str | None) -> list[float]:
    """The luffs [rad] with total extension ``ext`` [m] (law of cosines), mapped into the luff window.

    Order: ``-gamma - acos, -gamma + acos``, or only the "up" (higher knuckle) or "down" one.
    """
    rho2 = p_r * p_r + p_z * p_z
    rho = math.sqrt(rho2)
    out: list[float] = []
    if rho > 0.0:
        _pair(out, -math.atan2(p_z, p_r), (rho2 + (lim.l3sq - ext * ext)) * (0.5 / lim.l3) * (1.0 / rho))
    out = [lim.t2_mid + wrap(t2 - lim.t2_mid) for t2 in out]
    if knuckle is None or len(out) < 2:
        return out
    up = out[0] if math.sin(out[0]) <= math.sin(out[1]) else out[1]  # higher knuckle: l1 - l3 sin t2
    return [up] if knuckle == "up" else [out[1] if up == out[0] else out[0]]


def slew(k: IKConstants, alpha: float, t1_0: float) -> float | None:
    """The slew angle ``alpha + 2 pi n`` inside the slew window nearest to ``t1_0`` [rad], or None."""
    t = alpha + TAU * round((t1_0 - alpha) / TAU)
    if t > k.t1_hi + EPS_RAD:
        t -= TAU
    elif t < k.t1_lo - EPS_RAD:
        t += TAU
    if t < k.t1_lo - EPS_RAD or t > k.t1_hi + EPS_RAD:
        return None
    return min(max(t, k.t1_lo), k.t1_hi)


def telescope(k: IKConstants, ext: float, mode: str = "sequential") -> tuple[float, float, float, float]:
    """Split the total extension ``ext`` [m] over d4..d7: "sequential" (d4 first) or "synchronous"."""
    if mode == "synchronous":
        f = (ext - k.lim.d_min) / k.tele_total if k.tele_total > 0.0 else 0.0
        f = min(max(f, 0.0), 1.0)
        a, b, c, d = (lo + f * span for lo, span in zip(k.tele_lo, k.tele_span, strict=True))
        return a, b, c, d
    rest = ext - k.lim.d_min
    out = []
    for lo, span in zip(k.tele_lo, k.tele_span, strict=True):
        take = min(max(rest, 0.0), span)
        out.append(lo + take)
        rest -= take
    return out[0], out[1], out[2], out[3]


def solve(k: IKConstants, x: float, y: float, z: float, q0: Sequence[float], policy: str = "nearest",
          value: float = 0.0, knuckle: str | None = None,
          telescoping: str = "sequential") -> tuple[float, float, float, float, float, float, float] | None:
    """Closed-form IK of one target by ``policy``; None when no configuration within the limits has it.

    The slew candidates are ``atan2(y, x)`` (front) and ``atan2(y, x) + pi`` (over the top: negative
    signed radius), each the representative nearest to ``q0``'s slew inside the window; the winner
    has the least joint-metric distance to ``q0`` (:class:`IKConstants` ``weights``), front on ties.
    """
    if policy == "nearest" and telescoping == "sequential":
        return solve_nearest(k, x, y, z, q0)
    lim = k.lim
    t1_0 = min(max(q0[0], k.t1_lo), k.t1_hi)
    t2_0 = min(max(q0[1], lim.t2_lo), lim.t2_hi)
    t3_0 = q0[2]
    ext_0 = q0[3] + q0[4] + q0[5] + q0[6]
    r = math.hypot(x, y)
    p_z = z - lim.l1
    t1_front: float | None = t1_0
    t1_back: float | None = t1_0
    if r != 0.0:
        alpha = math.atan2(y, x)
        t1_front = slew(k, alpha, t1_0)
        t1_back = slew(k, alpha + math.pi, t1_0)
    w1, w2, w3, wd = k.weights
    sides = [(t1_front, r, True), (t1_back, -r, False)]
    if t1_front is None or (t1_back is not None and abs(t1_back - t1_0) < abs(t1_front - t1_0)):
        sides.reverse()  # evaluate the nearer slew first so the other can often be skipped
    best: tuple[float, float, float, float] | None = None
    best_cost = math.inf
    for t1, p_r, front in sides:
        if t1 is None:
            continue
        d1 = t1 - t1_0
        if w1 * d1 * d1 > best_cost:
            continue  # its slew alone costs more than the best side: it cannot win
        if policy == "nearest":
            t2 = luff_nearest(k, p_r, p_z, t2_0, math.cos(t2_0), math.sin(t2_0))
        else:
            t2 = choose_luff(lim, p_r, p_z, t2_0, policy, value, knuckle)
        if t2 is None:
            continue
        t2, t3, ext = complete(lim, p_r, p_z, t2)
        d2, d3, dd = t2 - t2_0, t3 - t3_0, ext - ext_0
        cost = w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3 + wd * dd * dd
        if cost < best_cost or (cost == best_cost and front):
            best, best_cost = (t1, t2, t3, ext), cost
    if best is None:
        return None
    d4, d5, d6, d7 = telescope(k, best[3], telescoping)
    return best[0], best[1], best[2], d4, d5, d6, d7
