"""The vectorized closed-form IK: many targets at once, in cache-sized numpy blocks (issue 3).

It mirrors :func:`robocrane.kinematics.scalar.solve` step for step (same formulas, candidate order
and tie rules); the planar math is :mod:`robocrane.kinematics.planar`. Both sides of the slew axis
(front and over the top) are solved in one pass by stacking them.
"""

from __future__ import annotations

import math

import numpy as np

from robocrane._checks import FloatArray
from robocrane.kinematics import planar
from robocrane.kinematics.batch_luff import nearest_luff
from robocrane.kinematics.batch_nearest import nearest_solver
from robocrane.kinematics.planar import EPS_RAD, TAU, IKConstants, PlanarLimits

#: Targets per block (measured best of 1024..8192 on the 2-core machine).
BLOCK = 8192


def solve_arrays(k: IKConstants, points: FloatArray, q0: FloatArray, policy: str = "nearest", value: float = 0.0,
                 knuckle: str | None = None, telescoping: str = "sequential") -> tuple[FloatArray, np.ndarray]:
    """Closed-form IK of ``points`` ``(N, 3)`` [m] from ``q0`` ``(7,)`` or ``(N, 7)``.

    Policy "nearest" (the default) is :class:`robocrane.kinematics.batch_nearest.NearestBatch`.

    Returns:
        ``q`` ``(N, 7)`` within the limits (rows that fail hold ``q0``) and ``ok`` ``(N,)``: True where
        ``policy`` found a configuration.
    """
    n = points.shape[0]
    starts = np.broadcast_to(q0, (n, 7))
    nearest = nearest_solver(k) if policy == "nearest" else None
    # NearestBatch.solve fills whole rows (failed rows with their q0): no copy of the starts is needed then
    q = np.empty((n, 7)) if nearest is not None and telescoping == "sequential" else np.array(starts, dtype=np.float64)
    ok = np.zeros(n, dtype=bool)
    for lo in range(0, n, BLOCK):
        hi = min(lo + BLOCK, n)
        if nearest is not None and telescoping == "sequential":
            q[lo:hi], ok[lo:hi] = nearest.solve(points[lo:hi], starts[lo:hi])
            continue
        if nearest is not None:
            out, good = nearest.solve4(points[lo:hi], starts[lo:hi])
            q4 = out.T
        else:
            q4, good = _solve_block(k, points[lo:hi], starts[lo:hi], policy, value, knuckle)
        ok[lo:hi] = good
        block = q[lo:hi]
        block[good, :3] = q4[good, :3]
        block[good, 3:] = telescope(k, q4[good, 3], telescoping)
    return q, ok


def _solve_block(k: IKConstants, pts: FloatArray, q0: FloatArray, policy: str, value: float,
                 knuckle: str | None) -> tuple[FloatArray, np.ndarray]:
    lim = k.lim
    n = pts.shape[0]
    x, y = pts[:, 0], pts[:, 1]
    t1_0 = np.clip(q0[:, 0], k.t1_lo, k.t1_hi)
    t2_0 = np.clip(q0[:, 1], lim.t2_lo, lim.t2_hi)
    r = np.hypot(x, y)
    alpha = np.arctan2(y, x)
    t1_front, ok_front = slew(k, alpha, t1_0)
    t1_back, ok_back = slew(k, alpha + math.pi, t1_0)
    axis = r == 0.0
    if axis.any():  # on the slew axis any slew reaches: keep the current one
        for t1, good in ((t1_front, ok_front), (t1_back, ok_back)):
            t1[axis] = t1_0[axis]
            good[axis] = True
    # Both sides stacked: rows [0, n) are the front (R = r), rows [n, 2n) over the top (R = -r).
    p_r = np.concatenate((r, -r))
    p_z = np.tile(pts[:, 2] - lim.l1, 2)
    t2_start = np.tile(t2_0, 2)
    t2, good = choose_luff(lim, p_r, p_z, t2_start, policy, value, knuckle)
    good &= np.concatenate((ok_front, ok_back))
    t2, t3, ext = planar.complete(lim, p_r, p_z, t2)
    t1 = np.concatenate((t1_front, t1_back))
    w1, w2, w3, wd = k.weights
    d1 = t1 - np.tile(t1_0, 2)
    d2 = t2 - t2_start
    d3 = t3 - np.tile(q0[:, 2], 2)
    dd = ext - np.tile(q0[:, 3] + q0[:, 4] + q0[:, 5] + q0[:, 6], 2)
    cost = w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3 + wd * dd * dd
    cost[~good] = np.inf
    back = cost[n:] < cost[:n]
    pick = np.arange(n) + n * back
    out = np.stack((t1[pick], t2[pick], t3[pick], ext[pick]), axis=1)
    return out, good[:n] | good[n:]


def slew(k: IKConstants, alpha: FloatArray, t1_0: FloatArray) -> tuple[FloatArray, np.ndarray]:
    """Vector :func:`robocrane.kinematics.scalar.slew`: the in-window ``alpha + 2 pi n`` nearest ``t1_0``."""
    t = alpha + TAU * np.rint((t1_0 - alpha) / TAU)
    t -= TAU * (t > k.t1_hi + EPS_RAD)
    t += TAU * (t < k.t1_lo - EPS_RAD)
    good = (t >= k.t1_lo - EPS_RAD) & (t <= k.t1_hi + EPS_RAD)
    return np.clip(t, k.t1_lo, k.t1_hi), good


def choose_luff(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray, t2_0: FloatArray, policy: str = "nearest",
                value: float = 0.0, knuckle: str | None = None) -> tuple[FloatArray, np.ndarray]:
    """Vector :func:`robocrane.kinematics.scalar.choose_luff`: the luff per row and whether it exists."""
    rows = np.arange(p_r.shape[0])
    pr, pz = p_r[:, None], p_z[:, None]
    if policy == "luff":
        t2 = np.full(p_r.shape, value)
        return t2, planar.feasible(lim, p_r, p_z, t2)
    if policy == "extension":
        cands = extension_luffs(lim, p_r, p_z, value, knuckle)
        feas = planar.feasible(lim, pr, pz, cands)
        key = np.where(feas, np.abs(cands - t2_0[:, None]), np.inf)
        return cands[rows, np.argmin(key, axis=1)], np.asarray(feas.any(axis=1))
    if policy == "nearest":
        return nearest_luff(lim).luffs(p_r, p_z, t2_0)
    bps = planar.breakpoints(lim, p_r, p_z)
    feas = planar.feasible(lim, pr, pz, bps)
    reach = feas.any(axis=1)
    star = lim.t2_mid + planar.wrap(-np.arctan2(p_z, p_r) - lim.t2_mid)
    cands = np.concatenate((star[:, None], bps), axis=1)
    feas = np.concatenate((planar.feasible(lim, p_r, p_z, star)[:, None], feas), axis=1)
    w2 = pr * pr + pz * pz + lim.l3sq - 2.0 * lim.l3 * (pr * np.cos(cands) - pz * np.sin(cands))
    w2[~feas] = np.inf
    tied = w2 <= w2.min(axis=1, keepdims=True) + 1e-9
    key = np.where(tied, np.abs(cands - t2_0[:, None]), np.inf)
    return cands[rows, np.argmin(key, axis=1)], np.asarray(reach)


def extension_luffs(lim: PlanarLimits, p_r: FloatArray, p_z: FloatArray, ext: float,
                    knuckle: str | None) -> FloatArray:
    """Vector :func:`robocrane.kinematics.scalar.extension_luffs`: ``(N, 2)``, or ``(N, 1)`` for one knuckle."""
    rho2 = p_r * p_r + p_z * p_z
    out = np.empty((p_r.shape[0], 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        arg = (rho2 + (lim.l3sq - ext * ext)) * (0.5 / lim.l3) * (1.0 / np.sqrt(rho2))
        planar._pair(out, 0, -np.arctan2(p_z, p_r), arg)
    out = lim.t2_mid + planar.wrap(out - lim.t2_mid)
    if knuckle is None:
        return out
    first_up = np.sin(out[:, 0]) <= np.sin(out[:, 1])
    take_first = first_up if knuckle == "up" else ~first_up
    return np.where(take_first, out[:, 0], out[:, 1])[:, None]


def telescope(k: IKConstants, ext: FloatArray, mode: str = "sequential") -> FloatArray:
    """Vector :func:`robocrane.kinematics.scalar.telescope`: ``(N,)`` totals -> ``(N, 4)`` d4..d7 [m]."""
    out = np.empty(ext.shape + (4,))
    if mode == "synchronous":
        f = (ext - k.lim.d_min) / k.tele_total if k.tele_total > 0.0 else np.zeros_like(ext)
        f = np.clip(f, 0.0, 1.0)
        for i, (lo, span) in enumerate(zip(k.tele_lo, k.tele_span, strict=True)):
            out[:, i] = lo + f * span
        return out
    rest = ext - k.lim.d_min
    for i, (lo, span) in enumerate(zip(k.tele_lo, k.tele_span, strict=True)):
        take = np.clip(rest, 0.0, span)
        out[:, i] = lo + take
        rest = rest - take
    return out
