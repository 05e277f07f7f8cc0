"""Policy "nearest" of the closed-form IK in the plane of the boom, for many targets at once.

For each target ``(p_r, p_z)`` (relative to the inner-boom pivot) and current luff, the current luff
when it is feasible, else the feasible breakpoint of :mod:`robocrane.kinematics.planar` nearest to it
(the first in breakpoint order on ties), with the planar formulas in their order. Used by
:class:`robocrane.kinematics.batch_nearest.NearestBatch` and by ``batch.choose_luff``.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from robocrane._checks import FloatArray
from robocrane.kinematics.planar import ACOS_TOL, EPS_M, EPS_RAD, FAST_MARGIN_M, TAU, PlanarLimits

BoolArray = npt.NDArray[np.bool_]

__all__ = ["NearestLuff", "nearest_luff"]

_CACHE = "batch_luff"  # key of the solver in PlanarLimits.__dict__


def nearest_luff(lim: PlanarLimits) -> NearestLuff:
    """The :class:`NearestLuff` of the planar limits ``lim`` (built on first use, cached on ``lim``)."""
    found = lim.__dict__.get(_CACHE)
    if not isinstance(found, NearestLuff):
        found = NearestLuff(lim)
        lim.__dict__[_CACHE] = found
    return found


class NearestLuff:
    """Policy "nearest" in the plane of the boom for many targets (``batch.choose_luff``, policy "nearest").

    Args:
        lim: The crane's :class:`robocrane.kinematics.planar.PlanarLimits`.
    """

    def __init__(self, lim: PlanarLimits) -> None:
        self.lim = lim
        self.two_l3 = 2.0 * lim.l3
        # limit lines as (cos, sin, l3 cos, lower side?): the constraint sign * g >= -EPS_M is g >= -EPS_M
        # for sign +1 and g <= EPS_M for sign -1 (negation is exact)
        self.folds = tuple((cos_a, sin_a, lim.l3 * cos_a, sign > 0) for _, cos_a, sin_a, sign in lim.fold_lines)
        self.outer = tuple((cos_p, sin_p, l3c, l3s, sign > 0) for _, cos_p, sin_p, sign, l3c, l3s in lim.outer_lines)
        # breakpoint pairs base -+ acos(arg) with arg = (rho2 * A + B) * K / rho and base = -gamma - shift:
        # the two extension circles ((rho2 + l3^2 - d^2) / (2 l3 rho)), then the fold lines (l3 cos a / rho)
        pairs = [(1.0, lim.l3sq - d * d, 0.5 / lim.l3, 0.0) for d in (lim.d_min, lim.d_max)]
        pairs += [(0.0, lim.l3 * cos_a, 1.0, a) for a, cos_a in lim.fold_breaks]
        self.pair_a, self.pair_b, self.pair_k, self.pair_shift = (np.array(col) for col in zip(*pairs, strict=True))
        self.n_pairs = len(pairs)
        self.window = np.array([lim.t2_lo, lim.t2_hi])

    def luffs(self, p_r: FloatArray, p_z: FloatArray, t2_0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """The "nearest" luff [rad] of each target ``(N,)`` from luffs ``t2_0`` in the window, and whether it exists."""
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.search(p_r, p_z, np.asarray(t2_0, dtype=np.float64))

    def search(self, p_r: FloatArray, p_z: FloatArray, start: FloatArray) -> tuple[FloatArray, BoolArray]:
        """``start`` if feasible, else the feasible breakpoint nearest to it (the first on ties).

        Args:
            p_r, p_z: Targets relative to the pivot ``(R,)`` [m] (signed radius, height).
            start: Current luffs ``(R,)`` [rad], within the window.

        Returns:
            The luffs ``(R,)`` [rad] and whether the side reaches the target (some breakpoint is feasible).
        """
        lim = self.lim
        n_rows = p_r.shape[0]
        full = np.empty((n_rows, 1 + lim.n_breaks))  # column 0: start; then planar.breakpoints in its order
        full[:, 0] = start
        full[:, 1:3] = self.window
        rho2 = p_r * p_r
        rho2 += p_z * p_z
        end = 3 + 2 * self.n_pairs
        inv = 1.0 / np.sqrt(rho2)  # inf at the pivot: the circle and fold pairs are NaN (the callers silence it)
        arg = rho2[:, None] * self.pair_a
        arg += self.pair_b
        arg *= self.pair_k
        arg *= inv[:, None]
        base = -np.arctan2(p_z, p_r)[:, None] - self.pair_shift
        self._pairs(full[:, 3:end].reshape(n_rows, self.n_pairs, 2), base, arg)
        col = end
        for phi0, cos_p, sin_p in lim.outer_breaks:
            arg_o = (p_r * cos_p - p_z * sin_p) * (1.0 / lim.l3)
            self._pairs(full[:, col:col + 2].reshape(n_rows, 1, 2), phi0, arg_o[:, None])
            col += 2
        mapped = full[:, 3:]
        mapped -= lim.t2_mid
        mapped -= TAU * np.rint(mapped / TAU)
        mapped += lim.t2_mid
        feas = self.feasible(p_r[:, None], p_z[:, None], (rho2 + lim.l3sq)[:, None], full)
        # the nearest feasible column; column 0 (the start, key 0) wins when feasible
        key = np.abs(full - start[:, None])
        key[~feas] = np.inf
        pick = full[np.arange(n_rows), key.argmin(axis=1)]
        return pick, np.asarray(feas[:, 1:].any(axis=1))

    @staticmethod
    def _pairs(out: FloatArray, base: FloatArray | float, arg: FloatArray) -> None:
        """``out[..., 0] = base - acos(arg)``, ``out[..., 1] = base + acos(arg)``; NaN where |arg| > 1."""
        half = np.arccos(np.minimum(np.maximum(arg, -1.0), 1.0))  # NaN stays NaN (a target at the pivot)
        half[np.abs(arg) > 1.0 + ACOS_TOL] = np.nan
        np.subtract(base, half, out=out[..., 0])
        np.add(base, half, out=out[..., 1])

    def feasible(self, p_r: FloatArray, p_z: FloatArray, base: FloatArray, t2: FloatArray) -> BoolArray:
        """``planar.feasible`` with ``base = |p|^2 + l3^2`` given; arguments broadcast."""
        lim = self.lim
        c, s = np.cos(t2), np.sin(t2)
        ok = self._lengths_and_lines(p_r, p_z, base, c, s, lim.w2_lo, lim.w2_hi, -EPS_M)
        if not lim.t2_full:
            ok &= t2 >= lim.t2_lo - EPS_RAD
            ok &= t2 <= lim.t2_hi + EPS_RAD
        return ok

    def clear(self, p_r: FloatArray, p_z: FloatArray, base: FloatArray, c: FloatArray, s: FloatArray) -> BoolArray:
        """``planar.clear``: the luff of cosine ``c`` and sine ``s`` reaches with every slack >= FAST_MARGIN_M."""
        lim = self.lim
        return self._lengths_and_lines(p_r, p_z, base, c, s, lim.fast_w2_lo, lim.fast_w2_hi, FAST_MARGIN_M)

    def _lengths_and_lines(self, p_r: FloatArray, p_z: FloatArray, base: FloatArray, c: FloatArray, s: FloatArray,
                           w2_lo: float, w2_hi: float, margin: float) -> BoolArray:
        """|w|^2 within ``[w2_lo, w2_hi]``, the fold lines and the outer-boom lines with slack ``margin`` [m]."""
        lim = self.lim
        a = p_r * c
        a -= p_z * s
        w2 = base - self.two_l3 * a
        ok = w2 <= w2_hi
        ok &= w2 >= w2_lo
        if self.folds:
            b = p_r * s
            b += p_z * c
            ok &= self._combine([(a * cos_a - b * sin_a) - l3c for cos_a, sin_a, l3c, _ in self.folds],
                                [lower for *_, lower in self.folds], lim.fold_all, margin)
        if self.outer:
            values = [(p_r * cos_p - p_z * sin_p) - (l3c * c + l3s * s) for cos_p, sin_p, l3c, l3s, _ in self.outer]
            ok &= self._combine(values, [lower for *_, lower in self.outer], lim.outer_all, margin)
        return ok

    @staticmethod
    def _combine(values: list[FloatArray], lower: list[bool], every: bool, margin: float) -> BoolArray:
        """Whether every (``every``) or some line holds: ``g >= margin`` (lower side) or ``g <= -margin``."""
        found = values[0] >= margin if lower[0] else values[0] <= -margin
        for g, low in zip(values[1:], lower[1:], strict=True):
            this = g >= margin if low else g <= -margin
            if every:
                found &= this
            else:
                found |= this
        return np.asarray(found)
