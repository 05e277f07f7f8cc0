"""The crane as the environment needs it: boom-tip IK per step (scalar and batched) and the knuckle.

The environment moves the boom tip; every move goes through the crane's own closed-form IK from the
current configuration with the joint limits (policy "nearest"): the scalar
:func:`robocrane.kinematics.backends.closed_form.solve_point` for one environment and its batched twin
:class:`robocrane.kinematics.batch_nearest.NearestBatch` for many. A move the IK cannot make is a
working-space exit (DR6). The booms are the segments pivot -> knuckle (inner boom) and knuckle -> tip (outer boom).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from robocrane.env.geometry import BoolArray, FloatArray
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics import planar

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
        #: the crane's closed-form IK constants (cached on the crane; the load-aware stage uses them too)
        self.constants = planar.constants(crane)

    # -- one configuration ----------------------------------------------------------------------
    def solve(self, x: float, y: float, z: float, q0: tuple[float, ...]) -> tuple[float, ...] | None:
        """Joint values putting the boom tip at (x, y, z) [m] (crane frame) from ``q0``, or None."""
        q, ok = self.solve_batch(np.array([[x, y, z]]), np.array([q0], dtype=np.float64))
        return tuple(q[0].tolist()) if ok[0] else None

    def knuckle(self, q: tuple[float, ...]) -> tuple[float, float, float]:
        """The knuckle (inner-boom end) of configuration ``q`` in the crane frame [m]."""
        radial = self.l3 * math.cos(q[1])
        return radial * math.cos(q[0]), radial * math.sin(q[0]), self.l1 - self.l3 * math.sin(q[1])

    # -- many configurations -------------------------------------------------------------------
    def solve_batch(self, points: FloatArray, q0: FloatArray) -> tuple[FloatArray, BoolArray]:
        """Batched :meth:`solve`: ``(N, 3)`` tips and ``(N, 7)`` starts -> ``(N, 7)`` q and ``(N,)`` success.

        Rows that fail keep their ``q0``.
        """
        n = points.shape[0]
        q = np.empty((n, 7))
        solved = np.empty(n, dtype=np.bool_)
        verdict = np.empty(n, dtype=np.int64)
        error = np.empty(n)
        cf.solve_many(self.crane.geometry, np.ascontiguousarray(points), np.ascontiguousarray(q0), cf.NEAREST, 0.0,
                      cf.ANY, cf.SEQUENTIAL, q, solved, verdict, error)
        return q, solved
