"""The closed-form IK of the vector environment's step: policy "nearest", lean numpy, same answers.

:func:`robocrane.kinematics.batch.solve_arrays` is general (every policy, any batch size) and pays a
fixed cost of about a hundred numpy calls per batch, most of the vector environment's step for 64 or
256 environments. This module computes the same thing for the default policy ("nearest", sequential
telescoping) with the same formulas in the same order (:mod:`robocrane.kinematics.planar`): the
current luff when it still reaches the tip, else the feasible luff breakpoint nearest to it, on the
front or the over-the-top side of the slew axis, whichever is nearer in the joint metric. Rows on the
slew axis (r = 0) are handed to ``solve_arrays``. tests/env/test_fast_ik.py compares both on random
targets and starts.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robocrane.env.geometry import BoolArray, FloatArray

__all__ = ["NearestIK"]

_TAU = 2.0 * math.pi


class NearestIK:
    """Batched "nearest" IK on the constants of one crane.

    Args:
        constants: The crane's :class:`robocrane.kinematics.planar.IKConstants`.
        solve_arrays: :func:`robocrane.kinematics.batch.solve_arrays`, for rows on the slew axis.
    """

    def __init__(self, constants: Any, solve_arrays: Any) -> None:
        from robocrane.kinematics import planar

        self.k = constants
        self.solve_arrays = solve_arrays
        lim = constants.lim
        self.lim = lim
        self.eps_m, self.eps_rad, self.acos_tol = planar.EPS_M, planar.EPS_RAD, planar.ACOS_TOL
        self.fast_margin = planar.FAST_MARGIN_M
        self.folds = tuple((cos_a, sin_a, sign, lim.l3 * cos_a) for _, cos_a, sin_a, sign in lim.fold_lines)
        self.dists = tuple(lim.l3sq - d * d for d in (lim.d_min, lim.d_max))
        self.fold_breaks = tuple((a, lim.l3 * cos_a) for a, cos_a in lim.fold_breaks)
        self.outer = tuple(line[1:] for line in lim.outer_lines)  # (cos, sin, sign, l3 cos, l3 sin) per window end
        self.outer_breaks = lim.outer_breaks

    def solve(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """``(N, 3)`` tips [m] (crane frame) from ``(N, 7)`` starts -> ``(N, 7)`` q and ``(N,)`` success.

        Rows that fail keep their ``q0``.
        """
        k, lim = self.k, self.lim
        x, y, z = points[:, 0], points[:, 1], points[:, 2]
        t1_0 = np.minimum(np.maximum(q0[:, 0], k.t1_lo), k.t1_hi)
        t2_0 = np.minimum(np.maximum(q0[:, 1], lim.t2_lo), lim.t2_hi)
        r = np.hypot(x, y)
        alpha = np.arctan2(y, x)
        p_z = z - lim.l1
        # both sides at once: row 0 the front (R = r), row 1 over the top (R = -r)
        t1, ok_side = self._slew(np.stack((alpha, alpha + math.pi)), t1_0)
        p_r = np.stack((r, -r))
        cos_0, sin_0 = np.cos(t2_0), np.sin(t2_0)
        t2 = np.broadcast_to(t2_0, p_r.shape).copy()
        good = self._reach(p_r, p_z, cos_0, sin_0, self.fast_margin, fast=True)
        rest = np.nonzero(~good)
        if len(rest[0]):
            pr, pz, start = p_r[rest], p_z[rest[1]], t2_0[rest[1]]
            # column 0 is the current luff, then the breakpoints: one feasibility pass for all of them
            cand = self._breakpoints(pr, pz, start)
            feas = self._feasible(pr[:, None], pz[:, None], cand, np.cos(cand), np.sin(cand))
            key = np.where(feas[:, 1:], np.abs(cand[:, 1:] - start[:, None]), np.inf)
            pick = cand[np.arange(len(pr)), 1 + np.argmin(key, axis=1)]
            t2[rest] = np.where(feas[:, 0], start, pick)
            good[rest] = feas[:, 1:].any(axis=1)
        good &= ok_side
        t2 = np.minimum(np.maximum(t2, lim.t2_lo), lim.t2_hi)
        w_r = p_r - lim.l3 * np.cos(t2)
        w_z = p_z + lim.l3 * np.sin(t2)
        ext = np.minimum(np.maximum(np.hypot(w_r, w_z), lim.d_min), lim.d_max)
        t3 = np.arctan2(w_r, w_z) - t2 - lim.t3_mid
        t3 -= _TAU * np.rint(t3 / _TAU)
        t3 = np.minimum(np.maximum(t3 + lim.t3_mid, lim.t3_lo), lim.t3_hi)
        w1, w2, w3, wd = k.weights
        d1 = t1 - t1_0
        d2 = t2 - t2_0
        d3 = t3 - q0[:, 2]
        dd = ext - (q0[:, 3] + q0[:, 4] + q0[:, 5] + q0[:, 6])
        cost = w1 * d1 * d1 + w2 * d2 * d2 + w3 * d3 * d3 + wd * dd * dd
        cost[~good] = np.inf
        side = (cost[1] < cost[0]).astype(np.intp)
        cols = np.arange(len(r))
        ok = good[0] | good[1]
        q = q0.copy()
        q[ok, 0] = t1[side, cols][ok]
        q[ok, 1] = t2[side, cols][ok]
        q[ok, 2] = t3[side, cols][ok]
        rest_m = ext[side, cols][ok] - lim.d_min
        for j, (lo, span) in enumerate(zip(k.tele_lo, k.tele_span, strict=True)):
            take = np.minimum(np.maximum(rest_m, 0.0), span)
            q[ok, 3 + j] = lo + take
            rest_m = rest_m - take
        axis = np.flatnonzero(r == 0.0)
        if len(axis):  # on the slew axis any slew reaches: the general solver's rule
            q[axis], ok[axis] = self.solve_arrays(k, points[axis], q0[axis])
        return q, ok

    def _slew(self, alpha: FloatArray, t1_0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """``batch.slew``: the in-window ``alpha + 2 pi n`` nearest ``t1_0`` and whether it exists."""
        k, eps = self.k, self.eps_rad
        t = alpha + _TAU * np.rint((t1_0 - alpha) / _TAU)
        t -= _TAU * (t > k.t1_hi + eps)
        t += _TAU * (t < k.t1_lo - eps)
        ok = (t >= k.t1_lo - eps) & (t <= k.t1_hi + eps)
        return np.minimum(np.maximum(t, k.t1_lo), k.t1_hi), ok

    def _reach(self, p_r: FloatArray, p_z: FloatArray, cos_t2: FloatArray, sin_t2: FloatArray, margin: float,
               fast: bool) -> BoolArray:
        """``planar.clear`` (fast) or the length and fold part of ``planar.feasible``."""
        lim = self.lim
        a = p_r * cos_t2 - p_z * sin_t2
        w2 = p_r * p_r + p_z * p_z + lim.l3sq - 2.0 * lim.l3 * a
        if fast:
            ok = (w2 <= lim.fast_w2_hi) & (w2 >= lim.fast_w2_lo)
        else:
            ok = (w2 <= lim.w2_hi) & (w2 >= lim.w2_lo)
        if self.folds:
            b = p_r * sin_t2 + p_z * cos_t2
            fold: BoolArray | None = None
            for cos_a, sin_a, sign, l3_cos_a in self.folds:
                this = sign * (a * cos_a - b * sin_a - l3_cos_a) >= margin
                if fold is None:
                    fold = this
                else:
                    fold = fold & this if lim.fold_all else fold | this
            ok &= fold
        if self.outer:  # the outer-boom window (planar.outer_ok)
            found: BoolArray | None = None
            for cos_p, sin_p, sign, l3c, l3s in self.outer:
                this = sign * ((p_r * cos_p - p_z * sin_p) - (l3c * cos_t2 + l3s * sin_t2)) >= margin
                if found is None:
                    found = this
                else:
                    found = found & this if lim.outer_all else found | this
            ok &= found
        return np.asarray(ok)

    def _feasible(self, p_r: FloatArray, p_z: FloatArray, t2: FloatArray, cos_t2: FloatArray,
                  sin_t2: FloatArray) -> BoolArray:
        lim = self.lim
        ok = self._reach(p_r, p_z, cos_t2, sin_t2, -self.eps_m, fast=False)
        if not lim.t2_full:
            ok &= (t2 >= lim.t2_lo - self.eps_rad) & (t2 <= lim.t2_hi + self.eps_rad)
        return ok

    def _breakpoints(self, p_r: FloatArray, p_z: FloatArray, start: FloatArray) -> FloatArray:
        """``start`` then ``planar.breakpoints`` in its order, ``(R, 1 + n_breaks)`` [rad]."""
        lim = self.lim
        full = np.empty((len(p_r), 1 + lim.n_breaks))
        full[:, 0] = start
        out = full[:, 1:]
        out[:, 0] = lim.t2_lo
        out[:, 1] = lim.t2_hi
        rho2 = p_r * p_r + p_z * p_z
        rho = np.sqrt(rho2)
        gamma = np.arctan2(p_z, p_r)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / rho
            col = 2
            for l3sq_d2 in self.dists:
                self._pair(out, col, -gamma, (rho2 + l3sq_d2) * (0.5 / lim.l3) * inv)
                col += 2
            for a, l3_cos_a in self.fold_breaks:
                self._pair(out, col, -gamma - a, l3_cos_a * inv)
                col += 2
        inv_l3 = 1.0 / lim.l3
        for phi0, cos_p, sin_p in self.outer_breaks:
            self._pair(out, col, phi0, (p_r * cos_p - p_z * sin_p) * inv_l3)
            col += 2
        mapped = out[:, 2:]
        mapped -= lim.t2_mid
        mapped -= _TAU * np.rint(mapped / _TAU)
        mapped += lim.t2_mid
        return full

    def _pair(self, out: FloatArray, col: int, base: FloatArray | float, cos_arg: FloatArray) -> None:
        bad = ~(np.abs(cos_arg) <= 1.0 + self.acos_tol)
        half = np.arccos(np.minimum(np.maximum(cos_arg, -1.0), 1.0))
        half[bad] = np.nan
        np.subtract(base, half, out=out[:, col])
        np.add(base, half, out=out[:, col + 1])
