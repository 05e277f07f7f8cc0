"""The environment's IK with the load: the crane's "nearest" closed form, or the nearest luff that clears the load.

The crane's closed-form IK (policy "nearest") keeps the current luff whenever it still reaches the boom
tip. Lifting the hook straight up then steepens the outer boom until it passes through the container
hanging ``rope_length`` under the tip. A crane operator would lower or raise the inner boom instead:
the planar problem is redundant (three joints, two coordinates), and the other configurations of the
same tip can keep both booms clear of the load.

So each move is solved in two stages:

1. the crane's "nearest" closed form from the current configuration (one environment:
   :func:`robocrane.kinematics.fast.solve_point`; many: ``CraneKinematics.solve_batch``);
2. only when that configuration's booms meet the carried container (their exact distance to it,
   :meth:`~robocrane.env.world.LiftWorld.boom_distance`, is 0): the luff angles of a fixed grid
   (:data:`LUFF_GRID_STEP_DEG` over the luff range, both ends included) in order of their distance to
   the current luff (ties: the lower angle first), each completed in closed form on the same side of
   the slew axis (fold and total extension from the planar geometry, sequential telescoping); the first
   that is within every limit and keeps the booms clear (distance > 0) is taken. When none does, the
   stage-1 answer stands and the step is a collision (DR5).

Both return the booms' distance to the load for the configuration they chose: the environment's lidar
and collision test use it, so the booms are measured once per step.

The slew angle is that of stage 1, so the slew side is kept. The scalar and the batched functions do
the same operations in the same order (tests compare them).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from robocrane.env.geometry import BoolArray, FloatArray
from robocrane.kinematics import batch, planar, scalar

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.env.world import LiftWorld

__all__ = ["LUFF_GRID_STEP_DEG", "luff_grid", "move", "move_batch"]

#: Spacing of the candidate luff angles of stage 2 [deg].
LUFF_GRID_STEP_DEG = 5.0


def luff_grid(lower: float, upper: float, step_deg: float = LUFF_GRID_STEP_DEG) -> tuple[float, ...]:
    """Candidate luff angles [rad] from ``lower`` to ``upper`` (both included), about ``step_deg`` apart."""
    if upper <= lower:
        return (lower,)
    count = math.ceil((upper - lower) / math.radians(step_deg))
    return tuple(lower + (upper - lower) * i / count for i in range(count + 1))


def move(world: LiftWorld, k: int, hook: tuple[float, float, float],
         q0: tuple[float, ...]) -> tuple[tuple[float, ...] | None, float]:
    """Configuration for the hook at ``hook`` [m, site] from ``q0`` at setup row ``k``.

    Returns:
        ``(q, boom_distance)``: ``q`` None when the crane cannot reach the tip within its limits (the
        distance is then inf); the distance [m] from the counted booms of ``q`` to the container, 0
        when they meet it (no clear configuration found).
    """
    hx, hy, hz = hook
    x, y, z = world.tip_in_crane(k, hx, hy, hz)
    q = world.kin.solve(x, y, z, q0)
    if q is None:
        return None, math.inf
    dist = world.boom_distance(k, q, hx, hy, hz)
    if dist > 0.0 or not world.clear_booms:
        return q, dist
    k_ik = world.kin.constants
    lim = k_ik.lim
    t1 = q[0]
    p_r = x * math.cos(t1) + y * math.sin(t1)  # signed: negative on the over-the-top side
    p_z = z - lim.l1
    t2_0 = min(max(q0[1], lim.t2_lo), lim.t2_hi)
    t1_0 = min(max(q0[0], k_ik.t1_lo), k_ik.t1_hi)
    luffs = sorted(world.luff_grid, key=lambda g: abs(g - t2_0))
    for slew, radius in ((t1, p_r), (scalar.slew(k_ik, t1 + math.pi, t1_0), -p_r)):
        if slew is None:
            continue
        for t2 in luffs:
            if not scalar.feasible_at(lim, radius, p_z, t2):
                continue
            t2c, t3, ext = scalar.complete(lim, radius, p_z, t2)
            cand = (slew, t2c, t3) + scalar.telescope(k_ik, ext)
            dist = world.boom_distance(k, cand, hx, hy, hz)
            if dist > 0.0:
                return cand, dist
    return q, 0.0


def move_batch(world: LiftWorld, k: np.ndarray, hook: FloatArray, tips: FloatArray, q0: FloatArray,
               base: FloatArray | None = None) -> tuple[FloatArray, BoolArray, FloatArray]:
    """Batched :func:`move`: setup rows ``(N,)``, hooks and their tips ``(N, 3)``, starts ``(N, 7)``.

    ``base`` is ``world.base_xy[k]`` when the caller has it at hand.

    Returns:
        ``q (N, 7)`` (rows that fail hold ``q0``), ``ok (N,)`` (reachable) and the booms' distance to
        the container ``(N,)`` [m] (0 where they meet it; inf where not ok).
    """
    q, ok = world.kin.solve_batch(tips, q0)
    dist = world.boom_distance_batch(k, q, hook, base)
    dist[~ok] = np.inf
    rows = np.flatnonzero(dist <= 0.0)
    if len(rows) == 0 or not world.clear_booms:
        return q, ok, dist
    k_ik = world.kin.constants
    lim = k_ik.lim
    grid = np.asarray(world.luff_grid)
    t1 = q[rows, 0]
    p_r = tips[rows, 0] * np.cos(t1) + tips[rows, 1] * np.sin(t1)
    p_z = tips[rows, 2] - lim.l1
    t2_0 = np.minimum(np.maximum(q0[rows, 1], lim.t2_lo), lim.t2_hi)
    t1_0 = np.minimum(np.maximum(q0[rows, 0], k_ik.t1_lo), k_ik.t1_hi)
    t1_other, other_ok = batch.slew(k_ik, t1 + math.pi, t1_0)
    order = np.argsort(np.abs(grid[None, :] - t2_0[:, None]), axis=1, kind="stable")
    luffs = np.tile(grid[order], 2)  # (m, 2G): the same side's luffs nearest first, then the other side's
    width = luffs.shape[1]
    side = np.arange(width) >= len(grid)
    radius = np.where(side, -p_r[:, None], p_r[:, None])
    feas = planar.feasible(lim, radius, p_z[:, None], luffs)
    feas[:, side] &= other_ok[:, None]
    row_of, col_of = np.nonzero(feas)  # row-major: within a row, the candidates in their order
    if len(row_of) == 0:
        return q, ok, dist
    t2c, t3, ext = planar.complete(lim, radius[row_of, col_of], p_z[row_of], luffs[row_of, col_of])
    qc = np.empty((len(row_of), 7))
    qc[:, 0] = np.where(side[col_of], t1_other[row_of], t1[row_of])
    qc[:, 1] = t2c
    qc[:, 2] = t3
    qc[:, 3:] = batch.telescope(k_ik, ext)
    dist_c = world.boom_distance_batch(k[rows[row_of]], qc, hook[rows[row_of]])
    best = np.full(len(rows), width)
    np.minimum.at(best, row_of, np.where(dist_c > 0.0, col_of, width))  # each row's first clear candidate
    pick = np.flatnonzero(best < width)
    if len(pick) == 0:
        return q, ok, dist
    index = np.full((len(rows), width), -1)
    index[row_of, col_of] = np.arange(len(row_of))
    chosen = index[pick, best[pick]]
    q[rows[pick]] = qc[chosen]
    dist[rows[pick]] = dist_c[chosen]
    return q, ok, dist
