"""STAND-IN for ``robocrane.kinematics.geometry`` / ``robocrane.kinematics.closed_form`` (issue 13, lead's half).

The env's kernels are written against the kinematics kernel API of /work/helpers/KERNEL_API.md: an immutable
geometry record ``g`` and the numba kernels ``solve``, ``complete``, ``feasible``, ``slew``, ``telescope``.
Until those land on main, this module provides them with the same names and signatures (policy "nearest"
only, sequential telescoping only: what the env calls), ported from :mod:`robocrane.kinematics.scalar`.
It is deleted when the kinematics kernels land; nothing but :mod:`robocrane.env._kinematics_api` imports it.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit

from robocrane.kinematics.planar import ACOS_TOL, EPS_M, EPS_RAD, TAU, constants

NEAREST, MIN_EXTENSION, EXTENSION, LUFF = 0, 1, 2, 3
ANY, UP, DOWN = 0, 1, 2
SEQUENTIAL, SYNCHRONOUS = 0, 1

GEOMETRY = np.dtype([
    ("l1", np.float64), ("l3", np.float64), ("l3sq", np.float64), ("lower", np.float64, 7),
    ("upper", np.float64, 7), ("d_min", np.float64), ("d_max", np.float64), ("t2_mid", np.float64),
    ("t3_mid", np.float64), ("t2_full", np.bool_), ("w2_lo", np.float64), ("w2_hi", np.float64),
    ("tele_lo", np.float64, 4), ("tele_span", np.float64, 4), ("weights", np.float64, 4),
    ("n_fold", np.int64), ("fold_all", np.bool_), ("fold_cos", np.float64, 2), ("fold_sin", np.float64, 2),
    ("fold_sign", np.float64, 2), ("n_fold_breaks", np.int64), ("fold_break_a", np.float64, 2),
    ("n_outer", np.int64), ("outer_all", np.bool_), ("outer_phi", np.float64, 2), ("outer_cos", np.float64, 2),
    ("outer_sin", np.float64, 2), ("outer_sign", np.float64, 2), ("n_outer_breaks", np.int64),
], align=True)


def geometry(crane: object) -> np.ndarray:
    """The geometry record of ``crane`` (shape (1,), read-only)."""
    k = constants(crane)  # type: ignore[arg-type]
    lim = k.lim
    g = np.zeros(1, GEOMETRY)[0]
    g["l1"], g["l3"], g["l3sq"] = lim.l1, lim.l3, lim.l3sq
    g["lower"], g["upper"] = k.lower, k.upper
    g["d_min"], g["d_max"], g["t2_mid"], g["t3_mid"] = lim.d_min, lim.d_max, lim.t2_mid, lim.t3_mid
    g["t2_full"], g["w2_lo"], g["w2_hi"] = lim.t2_full, lim.w2_lo, lim.w2_hi
    g["tele_lo"], g["tele_span"], g["weights"] = k.tele_lo, k.tele_span, k.weights
    g["n_fold"], g["fold_all"] = len(lim.fold_lines), lim.fold_all
    for i, (_, c, s, sign) in enumerate(lim.fold_lines):
        g["fold_cos"][i], g["fold_sin"][i], g["fold_sign"][i] = c, s, sign
    g["n_fold_breaks"] = len(lim.fold_breaks)
    for i, (a, _) in enumerate(lim.fold_breaks):
        g["fold_break_a"][i] = a
    g["n_outer"], g["outer_all"] = len(lim.outer_lines), lim.outer_all
    for i, (phi, c, s, sign, _, _) in enumerate(lim.outer_lines):
        g["outer_phi"][i], g["outer_cos"][i], g["outer_sin"][i], g["outer_sign"][i] = phi, c, s, sign
    g["n_outer_breaks"] = len(lim.outer_breaks)
    out = np.array([g], dtype=GEOMETRY)
    if numba.config.DISABLE_JIT:
        out = out.view(np.recarray)
    out.flags.writeable = False
    return out


@njit(cache=True)
def feasible(g, p_r, p_z, t2):  # type: ignore[no-untyped-def]
    """Whether luff ``t2`` reaches ``(p_r, p_z)`` within every limit."""
    c = g[0]
    cos_t, sin_t = math.cos(t2), math.sin(t2)
    a = p_r * cos_t - p_z * sin_t
    w2 = p_r * p_r + p_z * p_z + c.l3sq - 2.0 * c.l3 * a
    if not (w2 <= c.w2_hi and w2 >= c.w2_lo):
        return False
    if not c.t2_full and not (c.lower[1] - EPS_RAD <= t2 <= c.upper[1] + EPS_RAD):
        return False
    if c.n_fold > 0:
        b = p_r * sin_t + p_z * cos_t
        ok = c.fold_all
        for i in range(c.n_fold):
            this = c.fold_sign[i] * (a * c.fold_cos[i] - b * c.fold_sin[i] - c.l3 * c.fold_cos[i]) >= -EPS_M
            if this != c.fold_all:
                ok = this
                break
        if not ok:
            return False
    if c.n_outer > 0:
        ok = c.outer_all
        for i in range(c.n_outer):
            this = c.outer_sign[i] * ((p_r * c.outer_cos[i] - p_z * c.outer_sin[i])
                                      - (c.l3 * c.outer_cos[i] * cos_t + c.l3 * c.outer_sin[i] * sin_t)) >= -EPS_M
            if this != c.outer_all:
                ok = this
                break
        return ok
    return True


@njit(cache=True)
def complete(g, p_r, p_z, t2):  # type: ignore[no-untyped-def]
    """``(t2, t3, ext)`` for luff ``t2``, clipped into the limits."""
    c = g[0]
    t2 = min(max(t2, c.lower[1]), c.upper[1])
    w_r = p_r - c.l3 * math.cos(t2)
    w_z = p_z + c.l3 * math.sin(t2)
    ext = min(max(math.hypot(w_r, w_z), c.d_min), c.d_max)
    t3 = math.atan2(w_r, w_z) - t2 - c.t3_mid
    t3 = t3 - TAU * np.rint(t3 / TAU) + c.t3_mid
    return t2, min(max(t3, c.lower[2]), c.upper[2]), ext


@njit(cache=True)
def slew(g, alpha, t1_0):  # type: ignore[no-untyped-def]
    """``alpha + 2 pi n`` inside the slew window nearest ``t1_0``, NaN when none."""
    lo, hi = g[0].lower[0], g[0].upper[0]
    t = alpha + TAU * np.rint((t1_0 - alpha) / TAU)
    if t > hi + EPS_RAD:
        t -= TAU
    elif t < lo - EPS_RAD:
        t += TAU
    if t < lo - EPS_RAD or t > hi + EPS_RAD:
        return math.nan
    return min(max(t, lo), hi)


@njit(cache=True)
def telescope(g, ext, telescoping, out):  # type: ignore[no-untyped-def]
    """Split the total extension over ``out[3:7]`` (sequential)."""
    c = g[0]
    rest = ext - c.d_min
    for i in range(4):
        take = min(max(rest, 0.0), c.tele_span[i])
        out[3 + i] = c.tele_lo[i] + take
        rest -= take


@njit(cache=True)
def _nearest_luff(g, p_r, p_z, t2_0):  # type: ignore[no-untyped-def]
    if feasible(g, p_r, p_z, t2_0):
        return t2_0
    c = g[0]
    bps = np.empty(14)
    n = 2
    bps[0], bps[1] = c.lower[1], c.upper[1]
    rho2 = p_r * p_r + p_z * p_z
    rho = math.sqrt(rho2)
    if rho > 0.0:
        gamma = math.atan2(p_z, p_r)
        for j in range(2 + c.n_fold_breaks):
            if j < 2:
                d = c.d_min if j == 0 else c.d_max
                base, arg = -gamma, (rho2 + (c.l3sq - d * d)) * (0.5 / c.l3) / rho
            else:
                a = c.fold_break_a[j - 2]
                base, arg = -gamma - a, c.l3 * math.cos(a) / rho
            if abs(arg) <= 1.0 + ACOS_TOL:
                half = math.acos(min(max(arg, -1.0), 1.0))
                bps[n], bps[n + 1] = base - half, base + half
                n += 2
    for j in range(c.n_outer_breaks):
        arg = (p_r * c.outer_cos[j] - p_z * c.outer_sin[j]) / c.l3
        if abs(arg) <= 1.0 + ACOS_TOL:
            half = math.acos(min(max(arg, -1.0), 1.0))
            bps[n], bps[n + 1] = c.outer_phi[j] - half, c.outer_phi[j] + half
            n += 2
    best, best_gap = math.nan, math.inf
    for i in range(n):
        t2 = bps[i]
        if i >= 2:
            v = t2 - c.t2_mid
            t2 = v - TAU * np.rint(v / TAU) + c.t2_mid
        if feasible(g, p_r, p_z, t2) and abs(t2 - t2_0) < best_gap:
            best, best_gap = t2, abs(t2 - t2_0)
    return best


@njit(cache=True)
def solve(g, x, y, z, q0, policy, value, knuckle, telescoping, out):  # type: ignore[no-untyped-def]
    """Closed-form IK of one boom-tip target (policy "nearest"); False when unreachable."""
    c = g[0]
    t1_0 = min(max(q0[0], c.lower[0]), c.upper[0])
    t2_0 = min(max(q0[1], c.lower[1]), c.upper[1])
    t3_0 = q0[2]
    ext_0 = q0[3] + q0[4] + q0[5] + q0[6]
    r = math.hypot(x, y)
    p_z = z - c.l1
    t1_front = t1_back = t1_0
    if r != 0.0:
        alpha = math.atan2(y, x)
        t1_front = slew(g, alpha, t1_0)
        t1_back = slew(g, alpha + math.pi, t1_0)
    w1, w2, w3, wd = c.weights[0], c.weights[1], c.weights[2], c.weights[3]
    best_cost = math.inf
    found = False
    b1 = b2 = b3 = b4 = 0.0
    for side in range(2):
        t1 = t1_front if side == 0 else t1_back
        p_r = r if side == 0 else -r
        if t1 != t1 or w1 * (t1 - t1_0) ** 2 >= best_cost:  # its slew alone costs more: it cannot win
            continue
        t2 = _nearest_luff(g, p_r, p_z, t2_0)
        if t2 != t2:
            continue
        t2, t3, ext = complete(g, p_r, p_z, t2)
        d1, d2, d3, dd = t1 - t1_0, t2 - t2_0, t3 - t3_0, ext - ext_0
        cost = w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3 + wd * dd * dd
        if cost < best_cost:
            best_cost, b1, b2, b3, b4, found = cost, t1, t2, t3, ext, True
    if not found:
        return False
    out[0], out[1], out[2] = b1, b2, b3
    telescope(g, b4, telescoping, out)
    return True
