"""The crane as the environment needs it: boom-tip IK per step (scalar and batched) and the boom segments.

The environment moves the boom tip; every move goes through the crane's own closed-form IK from the
current configuration with the joint limits (:mod:`robocrane.kinematics.backends.closed_form`). A move
the IK cannot make is a working-space exit (DR6). The booms are the segments pivot -> knuckle (inner
boom) and knuckle -> tip (outer boom), both in the crane's base frame.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane.env.fast_ik import NearestIK
from robocrane.env.geometry import BoolArray, FloatArray

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["CraneKinematics"]


class CraneKinematics:
    """Scalar and batched boom-tip IK of one crane, plus the knuckle position of a configuration.

    Args:
        crane: The crane.
    """

    def __init__(self, crane: Crane) -> None:
        self.crane = crane
        self.l1 = float(crane.l1)
        self.l3 = float(crane.l3)
        self._solve_point: Any = None
        self._solve_arrays: Any = None
        self._constants: Any = None
        try:
            from robocrane.kinematics.backends import closed_form

            self._solve_point = closed_form.solve_point
        except (ImportError, AttributeError):  # pragma: no cover - until the closed-form backend lands
            self._solve_point = None
        try:  # the vectorized twin of solve_point, without the per-call checks of crane.ik_batch
            from robocrane.kinematics import batch, planar

            self._constants = planar.constants(crane)
            self._solve_arrays = batch.solve_arrays
        except (ImportError, AttributeError):  # pragma: no cover - until the batched closed form lands
            self._solve_arrays = None
        self._nearest: NearestIK | None = None
        if self._solve_arrays is not None:
            self._nearest = NearestIK(self._constants, self._solve_arrays)

    # -- one configuration ----------------------------------------------------------------------
    def solve(self, x: float, y: float, z: float, q0: tuple[float, ...]) -> tuple[float, ...] | None:
        """Joint values putting the boom tip at (x, y, z) [m] (crane frame) from ``q0``, or None."""
        if self._solve_point is not None:
            result: tuple[float, ...] | None = self._solve_point(self.crane, x, y, z, q0)
            return result
        q, ok = self.solve_batch(np.array([[x, y, z]]), np.array([q0], dtype=np.float64))
        return tuple(q[0].tolist()) if bool(ok[0]) else None

    def knuckle(self, q: tuple[float, ...]) -> tuple[float, float, float]:
        """The knuckle (inner-boom end) of configuration ``q`` in the crane frame [m]."""
        radial = self.l3 * math.cos(q[1])
        return radial * math.cos(q[0]), radial * math.sin(q[0]), self.l1 - self.l3 * math.sin(q[1])

    # -- many configurations -------------------------------------------------------------------
    def solve_batch(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Batched :meth:`solve`: ``(N, 3)`` tips and ``(N, 7)`` starts -> ``(N, 7)`` q and ``(N,)`` success.

        Rows that fail keep their ``q0``.
        """
        if self._nearest is None:  # pragma: no cover - until the batched closed form lands
            return self._fallback_batch(points, q0)
        q, ok = self._nearest.solve(points, q0)
        return q, ok

    def knuckle_batch(self, q: FloatArray) -> FloatArray:
        """Batched :meth:`knuckle`: ``(N, 7) -> (N, 3)`` [m]."""
        radial = self.l3 * np.cos(q[:, 1])
        out = np.empty((q.shape[0], 3))
        out[:, 0] = radial * np.cos(q[:, 0])
        out[:, 1] = radial * np.sin(q[:, 0])
        out[:, 2] = self.l1 - self.l3 * np.sin(q[:, 1])
        return out

    def _fallback_batch(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """A stand-in planar solver (luff kept from q0, else the nearest feasible luff on a 0.5 deg grid)."""
        lo, hi = self.crane.limits.lower, self.crane.limits.upper
        x, y, z = points[:, 0], points[:, 1], points[:, 2]
        r = np.hypot(x, y)
        slew = np.arctan2(y, x)
        turns = np.round((q0[:, 0] - slew) / (2 * math.pi))
        slew = np.where(r > 1e-12, slew + 2 * math.pi * turns, q0[:, 0])
        slew = np.where(slew > hi[0], slew - 2 * math.pi, slew)
        slew = np.where(slew < lo[0], slew + 2 * math.pi, slew)
        grid = np.arange(lo[1], hi[1] + 1e-12, math.radians(0.5))
        cand = np.concatenate([q0[:, 1:2], np.broadcast_to(grid, (len(q0), len(grid)))], axis=1)
        kr = self.l3 * np.cos(cand)
        kz = self.l1 - self.l3 * np.sin(cand)
        vr = r[:, None] - kr
        vz = z[:, None] - kz
        ext = np.hypot(vr, vz)
        fold = np.arctan2(vr, vz) - cand
        ext_lo, ext_hi = float(lo[3:].sum()), float(hi[3:].sum())
        feasible = (ext >= ext_lo) & (ext <= ext_hi) & (fold >= lo[2]) & (fold <= hi[2])
        cost = np.where(feasible, np.abs(cand - q0[:, 1:2]), np.inf)
        cost[:, 0] = np.where(feasible[:, 0], -1.0, np.inf)
        pick = np.argmin(cost, axis=1)
        rows = np.arange(len(q0))
        ok = feasible[rows, pick] & (slew >= lo[0]) & (slew <= hi[0])
        q = q0.copy()
        q[:, 0] = slew
        q[:, 1] = cand[rows, pick]
        q[:, 2] = fold[rows, pick]
        remaining = ext[rows, pick]
        for j in range(3, 7):
            take = np.clip(remaining - lo[j + 1:].sum(), lo[j], hi[j])
            q[:, j] = take
            remaining = remaining - take
        q = np.where(ok[:, None], q, q0)
        return q, ok
