"""The batched closed-form IK of the default policy ("nearest"): lean numpy, few calls per batch.

Policy "nearest" (:mod:`robocrane.kinematics.scalar`, :mod:`robocrane.kinematics.fast`): on each side
of the slew axis (front, signed radius R = r; over the top, R = -r) the current luff when it still
reaches the tip, else the feasible luff breakpoint nearest to it (:mod:`robocrane.kinematics.batch_luff`);
of the two sides the one cheaper in the joint metric, the front on ties; sequential or synchronous
telescoping. The formulas are those of :mod:`robocrane.kinematics.planar` in their order, so the
answers equal the previous vectorized solver bit for bit and the scalar ones to rounding (tests).

The lifting environment steps 64-256 targets at a time, where the cost is mostly per numpy call;
``Crane.ik_batch`` solves up to millions, where it is arithmetic. Three exact orderings of the same
work, chosen by batch size:

* below :data:`STACKED_MAX` rows: both sides of every row as one set of ``2N`` columns (fewest calls);
* below :data:`LARGE` rows: the *near* side first (the side whose slew is nearer the current one),
  completed at the current luff, which is kept where extension and fold are inside their ranges by
  a margin (then every limit holds there with a slack far above rounding, and the breakpoint search
  would keep it too); the far side only for the rows whose near side needs the search and for those
  whose far slew term does not rule it out (below); one breakpoint search for every column left;
* from :data:`LARGE` rows on: the same near-side-first order, with the shortcut tested before
  completing (``planar.clear``), so that each column is completed once.

The far side's cost is at least its slew term ``w1 d1^2``, computed by the same floating-point
operations as the first term of its cost (the later terms are non-negative and rounding is
monotone), so a far side whose slew term is not below the near side's cost cannot be picked.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from robocrane._checks import FloatArray
from robocrane.kinematics.batch_luff import nearest_luff
from robocrane.kinematics.fast import solve_nearest
from robocrane.kinematics.planar import EPS_RAD, FAST_MARGIN_M, TAU, IKConstants

#: Angular margin of the shortcut on the fold and the outer boom's direction [rad].
FAST_MARGIN_RAD = 1e-7
#: The shortcut needs at least this total extension [m] (so the fold margin is a distance margin too).
FAST_EXT_FLOOR_M = 1e-3
#: From this many rows on, a batch tests the shortcut before completing (NearestBatch._side), below it
#: after (NearestBatch._small).
LARGE = 1024
#: Below this many rows, both sides of every row are solved as one set of columns (NearestBatch._stacked).
STACKED_MAX = 128
#: NearestBatch.solve_mixed solves up to this many rows off the shortcut one by one (plain floats); more get one batched
#: search first (about 16 scalar solves cost what one batched search costs here).
SCALAR_MAX = 16

BoolArray = npt.NDArray[np.bool_]

__all__ = ["NearestBatch", "nearest_solver"]

_CACHE = "batch_nearest"  # key of the solver in IKConstants.extra


def nearest_solver(k: IKConstants) -> NearestBatch:
    """The :class:`NearestBatch` of the crane's constants ``k`` (built on first use, cached in ``k.extra``)."""
    found = k.extra.get(_CACHE)
    if not isinstance(found, NearestBatch):
        found = NearestBatch(k)
        k.extra[_CACHE] = found
    return found


class NearestBatch:
    """Batched "nearest" IK on the constants of one crane.

    Args:
        k: The crane's :class:`robocrane.kinematics.planar.IKConstants`.
    """

    def __init__(self, k: IKConstants) -> None:
        lim = k.lim
        self.k, self.lim = k, lim
        self.t1_lo, self.t1_hi = k.t1_lo, k.t1_hi
        self.t1_lo_eps, self.t1_hi_eps = k.t1_lo - EPS_RAD, k.t1_hi + EPS_RAD
        self.weights = np.array(k.weights)[:, None]
        self.luff = nearest_luff(lim)
        # The shortcut, tested on the near side completed at the current luff: total extension and fold
        # (and the outer boom's direction) inside their ranges by a margin. Then every planar limit holds
        # at the current luff with a slack far above the rounding (for the fold, at least
        # FAST_EXT_FLOOR_M * FAST_MARGIN_RAD), so the breakpoint search would return it as well.
        self.ext_fast = (max(lim.d_min + FAST_MARGIN_M, FAST_EXT_FLOOR_M), lim.d_max - FAST_MARGIN_M)
        self.t3_fast = (lim.t3_lo + FAST_MARGIN_RAD, lim.t3_hi - FAST_MARGIN_RAD) if lim.fold_lines else None
        self.phi_fast: tuple[float, float] | None = None
        if lim.phi_lo is not None and lim.phi_hi is not None:
            self.phi_fast = (0.5 * (lim.phi_lo + lim.phi_hi), 0.5 * (lim.phi_hi - lim.phi_lo) - FAST_MARGIN_RAD)
        self.tele_lo, self.tele_span = np.array(k.tele_lo)[:, None], np.array(k.tele_span)[:, None]
        self.tele_head = self.tele_span[:-1].copy()

    # -- public -----------------------------------------------------------------------------------
    def solve(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """``(N, 3)`` tips [m] (crane frame) from ``(N, 7)`` starts -> ``(N, 7)`` q and ``(N,)`` success.

        Sequential telescoping (d4 first). Rows that fail keep their ``q0``.
        """
        out, ok = self.solve4(points, q0)
        return np.ascontiguousarray(self._joints(out, ok, q0).T), ok

    def solve_mixed(self, points: FloatArray, q0: FloatArray,
                    scalar_max: int = SCALAR_MAX) -> tuple[FloatArray, BoolArray]:
        """:meth:`solve` for the lifting environment's step: the common case vectorized, the rare rows one by one.

        The rows whose near side reaches at the current luff with margins (the shortcut) and whose far
        side's slew term rules it out are answered as :meth:`solve` answers them (bit for bit). The
        others, 17-19 % of the environment's rows under random actions, need the breakpoint search, whose
        batched form costs about a hundred numpy calls whatever its size. Up to ``scalar_max`` of them are
        solved one by one by the scalar solver (:func:`robocrane.kinematics.fast.solve_nearest`, the single
        environment's). More get one batched search of their near side (bit for bit as :meth:`solve`),
        and only the rows left where the far side could still be cheaper, or the near side fails, go to
        the scalar solver (or, more than ``scalar_max`` of them, to :meth:`solve`). Answers of the scalar
        solver equal :meth:`solve`'s to rounding, not bit for bit (tests/kinematics/test_batch_nearest.py).

        Returns:
            ``(N, 7)`` q (rows that fail keep ``q0``) and ``(N,)`` success.
        """
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # at the pivot (see search); beyond 1e154 m
            near, ok, far, t1_far, bound, back = self._prelude(points, q0)
            out, cost = self._finish(near, near[4])
            good = self._fast(out, ok)
            # off the shortcut, or the far side's slew term alone does not exceed the near side's cost
            hard = ~good
            hard |= far & (bound <= cost)
            rows = np.flatnonzero(hard)
            if rows.size > scalar_max:
                search = np.flatnonzero(ok > good)
                if search.size:
                    cols = near.take(search, axis=1)
                    luff, found = self.luff.search(cols[0], cols[1], cols[4])
                    out[:, search], cost[search] = self._finish(cols, luff)
                    good[search] = found
                    cost[~good] = np.inf
                    np.logical_not(good, out=hard)
                    hard |= far & (bound <= cost)
                    rows = np.flatnonzero(hard)
        good &= ~hard
        q_t = self._joints(out, good, q0)
        if rows.size == 0:
            return np.ascontiguousarray(q_t.T), good
        if rows.size > scalar_max:
            q_rows, ok_rows = self.solve(points[rows], q0[rows])
            q_t[:, rows] = q_rows.T
            good[rows] = ok_rows
            return np.ascontiguousarray(q_t.T), good
        q = np.ascontiguousarray(q_t.T)
        k = self.k
        for i, (x, y, z), start in zip(rows.tolist(), points[rows].tolist(), q0[rows].tolist(), strict=True):
            if not math.isfinite(x + y + z):
                continue  # a target that is not finite fails, as in solve()
            answer = solve_nearest(k, x, y, z, start)
            if answer is not None:
                q[i] = answer
                good[i] = True
        return q, good

    def _joints(self, out: FloatArray, ok: BoolArray, q0: FloatArray) -> FloatArray:
        """``(7, N)`` joints from :meth:`solve4`'s rows (sequential telescoping); columns not ``ok`` are ``q0``'s."""
        q_t = np.empty((7, out.shape[1]))  # joint-major
        q_t[:3] = out[:3]
        rest = q_t[3:]
        np.subtract(out[3], self.lim.d_min, out=rest[0])
        rest[1:] = self.tele_head
        # rest before each telescope; a partial or empty take leaves nothing for the next ones, which the
        # running difference then makes negative (take 0): the takes of batch.telescope, sequential mode
        np.subtract.accumulate(rest, axis=0, out=rest)
        np.maximum(rest, 0.0, out=rest)
        np.minimum(rest, self.tele_span, out=rest)
        rest += self.tele_lo
        np.copyto(q_t, q0.T, where=~ok)
        return q_t

    def solve4(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """``(N, 3)`` tips [m] from ``(N, 7)`` starts -> ``(4, N)`` rows (t1, t2, t3 [rad], D [m]) and ``(N,)`` ok.

        Columns of failed rows are undefined.
        """
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # at the pivot (see search); beyond 1e154 m
            return self._solve4(points, q0)

    def _solve4(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        near, ok, far, t1_far, bound, back = self._prelude(points, q0)
        n = near.shape[1]
        if n < STACKED_MAX:
            return self._stacked(near, ok, far, t1_far, back)
        if n < LARGE:
            return self._small(near, ok, far, t1_far, bound, back)
        t2_0 = near[4]
        c0, s0 = np.cos(t2_0), np.sin(t2_0)  # both sides start from the same luff
        out, cost, ok = self._side(near, ok, c0, s0)
        far &= bound <= cost  # (where the near side fails too: its cost is inf)
        if far.any():
            rows = np.flatnonzero(far)
            far_out, far_cost, far_ok = self._side(self._far_cols(near, rows, t1_far), np.ones(rows.size, dtype=bool),
                                                   c0[rows], s0[rows])
            self._take_far(out, ok, cost, rows, far_out, far_cost, far_ok, back)
        return out, ok

    def _prelude(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray, BoolArray, FloatArray,
                                                                   FloatArray, BoolArray]:
        """The near side's columns of every row (see :meth:`_finish`), whether it and the far side exist, the far
        slew, the far side's cost bound and whether the near side is over the top."""
        n = points.shape[0]
        # the near side of every row: p_r, p_z [m], slew, start slew, start luff, start fold [rad], start D [m]
        near = np.empty((7, n))
        t1_0 = np.maximum(q0[:, 0], self.t1_lo, out=near[3])
        np.minimum(t1_0, self.t1_hi, out=t1_0)
        t2_0 = np.maximum(q0[:, 1], self.lim.t2_lo, out=near[4])
        np.minimum(t2_0, self.lim.t2_hi, out=t2_0)
        x, y = points[:, 0], points[:, 1]
        r = np.hypot(x, y)
        t1, side_ok = self._slew(np.arctan2(y, x), t1_0)
        if not r.all():  # on the slew axis any slew reaches: keep the current one
            axis = r == 0.0
            t1[:, axis] = t1_0[axis]
            side_ok[:, axis] = True
        dist = np.abs(t1 - t1_0)
        back = side_ok[1] & (dist[1] < dist[0])  # the near side is over the top
        back |= ~side_ok[0]
        near[0] = np.where(back, -r, r)
        np.subtract(points[:, 2], self.lim.l1, out=near[1])
        near[2] = np.where(back, t1[1], t1[0])
        near[5] = q0[:, 2]
        np.add(q0[:, 3], q0[:, 4], out=near[6])
        near[6] += q0[:, 5]
        near[6] += q0[:, 6]
        ok = np.where(back, side_ok[1], side_ok[0])
        far = np.where(back, side_ok[0], side_ok[1])
        t1_far = np.where(back, t1[0], t1[1])
        d1 = t1_far - t1_0
        bound = self.weights[0, 0] * d1 * d1  # the far side's cost is at least this (its first term in _finish)
        return near, ok, far, t1_far, bound, back

    def _stacked(self, near: FloatArray, ok: BoolArray, far_ok: BoolArray, t1_far: FloatArray,
                 back: BoolArray) -> tuple[FloatArray, BoolArray]:
        """Both sides of every row of a small batch as one ``(7, 2N)`` set of columns (fewest numpy calls)."""
        n = near.shape[1]
        cols = np.concatenate((near, near), axis=1)
        cols[0, n:] *= -1.0
        cols[2, n:] = t1_far
        c0, s0 = np.cos(near[4]), np.sin(near[4])
        out, cost, good = self._side(cols, np.concatenate((ok, far_ok)), np.tile(c0, 2), np.tile(s0, 2))
        take = cost[n:] < cost[:n]
        take |= (cost[n:] == cost[:n]) & back  # ties go to the front
        take &= good[n:]
        return np.where(take, out[:, n:], out[:, :n]), good[:n] | good[n:]

    def _small(self, near: FloatArray, ok: BoolArray, far: BoolArray, t1_far: FloatArray, bound: FloatArray,
               back: BoolArray) -> tuple[FloatArray, BoolArray]:
        """Both sides of a small batch with one breakpoint search (few numpy calls).

        The near side is completed at the start luff and the shortcut tested on the result; the far
        side is solved for the rows whose near side needs the search, and for the shortcut rows whose
        far slew term does not rule it out; one search serves every column off the shortcut.
        """
        out, cost = self._finish(near, near[4])
        good = self._fast(out, ok)
        search = np.flatnonzero(ok > good)
        far &= (bound <= cost) | (ok > good)
        rows = np.flatnonzero(far)
        if search.size == 0 and rows.size == 0:
            return out, good
        far_cols = self._far_cols(near, rows, t1_far)
        far_out, far_cost = self._finish(far_cols, far_cols[4])
        far_good = self._fast(far_out, np.ones(rows.size, dtype=bool))
        far_search = np.flatnonzero(~far_good)
        cols = np.concatenate((near.take(search, axis=1), far_cols.take(far_search, axis=1)), axis=1)
        if cols.shape[1]:
            luff, found_ok = self.luff.search(cols[0], cols[1], cols[4])
            found, found_cost = self._finish(cols, luff)
            k = search.size
            out[:, search], cost[search], good[search] = found[:, :k], found_cost[:k], found_ok[:k]
            far_out[:, far_search], far_cost[far_search] = found[:, k:], found_cost[k:]
            far_good[far_search] = found_ok[k:]
        cost[~good] = np.inf
        far_cost[~far_good] = np.inf
        self._take_far(out, good, cost, rows, far_out, far_cost, far_good, back)
        return out, good

    @staticmethod
    def _far_cols(near: FloatArray, rows: np.ndarray, t1_far: FloatArray) -> FloatArray:
        """The far side's columns of ``rows``: the signed radius negated, the far slew."""
        cols = near.take(rows, axis=1)
        cols[0] *= -1.0  # (not np.negative in place: wrong on some strided views in numpy 2.3.5)
        cols[2] = t1_far[rows]
        return cols

    @staticmethod
    def _take_far(out: FloatArray, ok: BoolArray, cost: FloatArray, rows: np.ndarray, far_out: FloatArray,
                  far_cost: FloatArray, far_ok: BoolArray, back: BoolArray) -> None:
        """Put the far side of ``rows`` into ``out`` where it is cheaper, or as cheap and the front."""
        near_cost = cost[rows]
        take = far_cost < near_cost
        take |= (far_cost == near_cost) & back[rows]  # ties go to the front
        take &= far_ok
        rows = rows[take]
        out[:, rows] = far_out[:, take]
        ok[rows] = True

    def _side(self, cols: FloatArray, ok: BoolArray, c0: FloatArray, s0: FloatArray) -> tuple[FloatArray, FloatArray,
                                                                                             BoolArray]:
        """One side per column: the start luff where ``planar.clear`` holds, else the breakpoint search.

        Args:
            cols: ``(7, M)`` columns as :meth:`_finish` takes them.
            ok: ``(M,)`` whether the column's slew exists.
            c0, s0: ``(M,)`` cosine and sine of the start luffs.

        Returns:
            ``(4, M)`` slew, luff, fold [rad] and total extension [m]; the costs ``(M,)`` (inf where the
            side does not reach); and whether it reaches ``(M,)``.
        """
        p_r, p_z, t2_0 = cols[0], cols[1], cols[4]
        base = p_r * p_r
        base += p_z * p_z
        base += self.lim.l3sq
        good = self.luff.clear(p_r, p_z, base, c0, s0)
        good &= ok
        rows = np.flatnonzero(ok > good)
        luff = t2_0.copy()
        if rows.size:
            luff[rows], good[rows] = self.luff.search(p_r[rows], p_z[rows], t2_0[rows])
        out, cost = self._finish(cols, luff)
        cost[~good] = np.inf
        return out, cost, good

    # -- steps ------------------------------------------------------------------------------------
    def _slew(self, alpha: FloatArray, t1_0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """``batch.slew`` of both sides: ``(2, N)`` slews [rad] (front, over the top) and whether they exist."""
        t = np.empty((2, alpha.shape[0]))
        t[0] = alpha
        np.add(alpha, math.pi, out=t[1])
        turns = t1_0 - t
        turns /= TAU
        np.rint(turns, out=turns)
        turns *= TAU
        t += turns
        np.subtract(t, TAU, out=t, where=t > self.t1_hi_eps)
        np.add(t, TAU, out=t, where=t < self.t1_lo_eps)
        ok = t >= self.t1_lo_eps
        ok &= t <= self.t1_hi_eps
        np.maximum(t, self.t1_lo, out=t)
        np.minimum(t, self.t1_hi, out=t)
        return t, ok

    def _fast(self, out: FloatArray, ok: BoolArray) -> BoolArray:
        """The shortcut: rows whose side reaches at the current luff with margins (see ``__init__``)."""
        ext = out[3]
        fast = ext >= self.ext_fast[0]
        fast &= ext <= self.ext_fast[1]
        fast &= ok
        if self.t3_fast is not None:
            fast &= out[2] >= self.t3_fast[0]
            fast &= out[2] <= self.t3_fast[1]
        if self.phi_fast is not None:
            phi = out[1] + out[2]
            phi -= self.phi_fast[0]
            phi -= TAU * np.rint(phi / TAU)
            fast &= np.abs(phi) <= self.phi_fast[1]
        return fast

    def _finish(self, cols: FloatArray, luff: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Fold and extension of each column's luff (``planar.complete``) and its cost in the joint metric.

        Args:
            cols: ``(7, M)`` rows p_r, p_z [m], slew, start slew, start luff, start fold [rad], start total
                extension [m].
            luff: ``(M,)`` luffs [rad].

        Returns:
            ``(4, M)`` rows slew, luff, fold [rad], total extension [m]; and ``(M,)`` costs.
        """
        lim = self.lim
        out = np.empty((4, cols.shape[1]))
        out[0] = cols[2]
        t2 = np.maximum(luff, lim.t2_lo, out=out[1])
        np.minimum(t2, lim.t2_hi, out=t2)
        w_r = cols[0] - lim.l3 * np.cos(t2)
        w_z = cols[1] + lim.l3 * np.sin(t2)
        ext = np.hypot(w_r, w_z, out=out[3])
        np.maximum(ext, lim.d_min, out=ext)
        np.minimum(ext, lim.d_max, out=ext)
        t3 = np.arctan2(w_r, w_z, out=out[2])
        t3 -= t2
        t3 -= lim.t3_mid
        t3 -= TAU * np.rint(t3 / TAU)
        t3 += lim.t3_mid
        np.maximum(t3, lim.t3_lo, out=t3)
        np.minimum(t3, lim.t3_hi, out=t3)
        d = out - cols[3:]
        terms = self.weights * d
        terms *= d
        cost = terms[0] + terms[1]  # w1 d1^2 + w2 d2^2 + w3 d3^2 + wd dD^2, summed in this order
        cost += terms[2]
        cost += terms[3]
        return out, cost
