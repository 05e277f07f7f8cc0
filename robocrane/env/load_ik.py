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

The slew angle is that of stage 1, so the slew side is kept. How stage 2 is computed
(:mod:`robocrane.env.boom_plane`): the order of the grid luffs is tabulated per cell of the current luff
(the tie rule above, exact up to a current luff within a few ulps of a midpoint of two grid luffs); every
candidate's feasibility and contact with the load come from the booms' vertical plane (a boom meets the
container exactly when it meets the container's cross-section with that plane), tested against the box
grown and shrunk by 1e-6 m, the few candidates between the two by the exact distance; the exact distance
is then computed for the chosen candidate only. So the choice is the same as testing every candidate's
exact distance. :func:`move_batch` runs stage 2 on all its rows at once, or, for up to :data:`FEW_ROWS`
rows, row by row with :func:`move`'s search. The scalar and the batched search do the same operations in
the same order (tests compare them, and both with the exhaustive rule).
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from robocrane.env.boom_plane import BoomPlane, boom_plane
from robocrane.env.geometry import BoolArray, FloatArray
from robocrane.kinematics import closed_form
from robocrane.kinematics.planar import EPS_M, EPS_RAD, TAU, IKConstants

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.env.world import LiftWorld

__all__ = ["FEW_ROWS", "LUFF_GRID_STEP_DEG", "luff_grid", "move", "move_batch"]

#: Spacing of the candidate luff angles of stage 2 [deg].
LUFF_GRID_STEP_DEG = 5.0

#: Up to this many rows in stage 2, :func:`move_batch` runs it row by row with :func:`move`'s search (plain
#: floats): for so few rows that costs less than numpy's fixed cost per call (measured on rows of the
#: environment: ~12 us a row against ~100 us plus ~3 us a row batched).
FEW_ROWS = 12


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
    found = _search(world, k, q[0], x * math.cos(q[0]) + y * math.sin(q[0]), z, q0[0], q0[1], hook)
    return (q, 0.0) if found is None else found


def _search(world: LiftWorld, k: int, t1: float, p_r: float, z: float, q0_slew: float, q0_luff: float,
            hook: Sequence[float]) -> tuple[tuple[float, ...], float] | None:
    """Stage 2 of one row: the first clear candidate and its boom distance, or None.

    The tests of :meth:`BoomPlane.classify` for one row, inline in plain floats on the plane's per-cell
    column constants (the same operations), in the order of the commonest rejection: a candidate meeting
    both boxes is skipped before its feasibility is looked at (either skips it). Tests compare it with an
    exhaustive reference (every candidate's exact boom distance) and with :func:`move_batch`.

    Args:
        world: The world.
        k: Setup row.
        t1: Stage-1 slew [rad].
        p_r: The tip's signed radius along the stage-1 slew [m] (negative on the over-the-top side).
        z: The tip's height [m, crane frame].
        q0_slew: The current slew [rad].
        q0_luff: The current luff [rad].
        hook: The hook [m, site].
    """
    plane = boom_plane(world)
    l1, t2_lo, t2_hi = plane.scalar_luff
    w2_lo, w2_hi, fold_all, check_window, outer_lines, outer, inner, top0, mid0, top1, mid1 = plane.scalar_tests
    p_z = z - l1
    h0, h1 = plane.half_widths_scalar(k, t1)
    slew = t1
    for over, cols in enumerate(plane.scalar_walk[bisect.bisect_left(plane.breaks, min(max(q0_luff, t2_lo), t2_hi))]):
        if over:  # the over-the-top columns come last
            k_ik = world.kin.constants
            found = closed_form.slew(world.kin.crane.geometry, t1 + math.pi,
                                     min(max(q0_slew, k_ik.t1_lo), k_ik.t1_hi))
            if math.isnan(found):
                break
            slew = found
        for kr, drop, folds, window_ok, mid_r, half_r, mid_z, n_r, n_z, abs_nr, nzh0, nzh1, rz0, rz1, column in cols:
            dr = kr - p_r
            dz = drop + p_z
            maybe = outer and dz >= top0 and abs(dr) * top0 <= h0 * dz  # meets the grown box
            if inner and not maybe:
                centre_z = p_z - mid0
                maybe = (abs(p_r - mid_r) <= h0 + half_r and abs(centre_z - mid_z) <= rz0
                         and abs(n_r * p_r + n_z * centre_z) <= abs_nr * h0 + nzh0)
            if maybe:
                sure = outer and dz >= top1 and abs(dr) * top1 <= h1 * dz  # meets the shrunk box
                if inner and not sure:
                    centre_z = p_z - mid1
                    sure = (abs(p_r - mid_r) <= h1 + half_r and abs(centre_z - mid_z) <= rz1
                            and abs(n_r * p_r + n_z * centre_z) <= abs_nr * h1 + nzh1)
                if sure:
                    continue
            w2 = dr * dr + dz * dz
            if not (w2 <= w2_hi and w2 >= w2_lo) or (check_window and not window_ok):
                continue
            if folds:
                ok = fold_all  # all lines (fold_all) or any line
                for f_r, f_z in folds:
                    if (dr * f_r + dz * f_z >= -EPS_M) != fold_all:
                        ok = not fold_all
                        break
                if not ok:
                    continue
            if outer_lines and not plane._outer_ok_scalar(column[4], p_r, p_z):
                continue
            cand = _config(plane, slew, p_r, p_z, column)
            dist = world.boom_distance(k, cand, hook[0], hook[1], hook[2])
            if not maybe or dist > 0.0:  # the exact distance decides the band between the two boxes
                return cand, dist
    return None


def _config(plane: BoomPlane, slew: float, p_r: float, p_z: float, column: Sequence[float]) -> tuple[float, ...]:
    """:func:`robocrane.kinematics.scalar.complete` and ``telescope`` of one column, the same operations.

    ``column`` holds the column's side, luff [rad], ``l3`` times the luff's cos and sin [m] and its index.
    """
    d_min, d_max, t3_mid, t3_lo, t3_hi, lo0, span0, lo1, span1, lo2, span2, lo3, span3 = plane.scalar_config
    sign, t2, l3_cos, l3_sin, _ = column
    w_r = p_r * sign - l3_cos
    w_z = p_z + l3_sin
    ext = min(max(math.hypot(w_r, w_z), d_min), d_max)
    t3 = math.atan2(w_r, w_z) - t2 - t3_mid
    t3 = t3 - TAU * round(t3 / TAU) + t3_mid  # scalar.wrap
    rest = ext - d_min  # scalar.telescope, sequential
    take0 = min(max(rest, 0.0), span0)
    rest -= take0
    take1 = min(max(rest, 0.0), span1)
    rest -= take1
    take2 = min(max(rest, 0.0), span2)
    rest -= take2
    take3 = min(max(rest, 0.0), span3)
    return slew, t2, min(max(t3, t3_lo), t3_hi), lo0 + take0, lo1 + take1, lo2 + take2, lo3 + take3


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
    if len(rows) > FEW_ROWS:
        _second_stage(world, k, hook, tips, q0, rows, q, dist)
        return q, ok, dist
    # a few rows: the scalar search costs less than numpy's fixed cost per call for so few
    for row, k_row, t1, tip, start, at in zip(rows.tolist(), k[rows].tolist(), q[rows, 0].tolist(),
                                              tips[rows].tolist(), q0[rows, :2].tolist(), hook[rows].tolist(),
                                              strict=True):
        found = _search(world, k_row, t1, tip[0] * math.cos(t1) + tip[1] * math.sin(t1), tip[2], start[0],
                        start[1], at)
        if found is not None:
            q[row], dist[row] = found
    return q, ok, dist


def _second_stage(world: LiftWorld, k: np.ndarray, hook: FloatArray, tips: FloatArray, q0: FloatArray,
                  rows: np.ndarray, q: FloatArray, dist: FloatArray) -> None:
    """Stage 2 of :func:`move_batch` for the stage-1 rows ``rows`` that meet the load: writes ``q``, ``dist``."""
    plane = boom_plane(world)
    k_ik = world.kin.constants
    lim = k_ik.lim
    t1 = q[rows, 0]
    tip = tips[rows]
    p_r = tip[:, 0] * np.cos(t1) + tip[:, 1] * np.sin(t1)
    p_z = tip[:, 2] - lim.l1
    start = q0[rows, :2]
    t2_0 = np.minimum(np.maximum(start[:, 1], lim.t2_lo), lim.t2_hi)
    # a slew window of a full turn or more holds every over-the-top slew (batch.slew's test is then all True)
    other_ok = None
    if not plane.slew_full:
        other = _slew(k_ik, t1 + math.pi, _clip_slew(k_ik, start[:, 0]))
        other_ok = (other >= k_ik.t1_lo - EPS_RAD) & (other <= k_ik.t1_hi + EPS_RAD)
    k_rows = k[rows]
    feas, hit = plane.classify(k_rows, t1, p_r, p_z, other_ok)
    good = feas > hit[0]  # feasible and missing the grown box: clear
    if (hit[0] != hit[1]).any():  # meets the grown box, misses the shrunk one: the exact distance decides
        r_b, c_b = np.nonzero(hit[0] & ~hit[1] & feas)
        q_b = _configs(plane, k_ik, t1, start, p_r, p_z, r_b, c_b)
        good[r_b, c_b] = world.boom_distance_batch(k_rows[r_b], q_b, hook[rows[r_b]]) > 0.0
    cell = np.searchsorted(plane.breaks_arr, t2_0, side="left")
    position = np.where(good, plane.rank[cell], plane.width)
    first = position.min(axis=1)  # each row's first clear candidate in the order
    pick = np.flatnonzero(first < plane.width)
    if len(pick) == 0:
        return
    col = plane.col_order_arr[cell[pick], first[pick]]
    target = rows[pick]
    q_c = _configs(plane, k_ik, t1, start, p_r, p_z, pick, col)
    q[target] = q_c
    dist[target] = world.boom_distance_batch(k_rows[pick], q_c, hook[target])


def _configs(plane: BoomPlane, k_ik: IKConstants, t1: FloatArray, start: FloatArray, p_r: FloatArray,
             p_z: FloatArray, r: np.ndarray, col: np.ndarray) -> FloatArray:
    """Configurations ``(n, 7)`` of rows ``r`` and columns ``col``: :func:`robocrane.kinematics.planar.complete`
    and ``batch.telescope`` (sequential) with the same operations, the luffs' cos and sin tabulated.

    ``start`` holds the rows' current slew and luff ``(m, 2)`` [rad] (the over-the-top slew is the one
    nearest the current slew)."""
    lim = k_ik.lim
    out = np.empty((len(r), 7))
    out[:, 0] = t1[r]
    over = np.flatnonzero(col >= plane.n_grid)
    if len(over):
        rows = r[over]
        out[over, 0] = _clip_slew(k_ik, _slew(k_ik, t1[rows] + math.pi, _clip_slew(k_ik, start[rows, 0])))
    radius = p_r[r] * plane.sign[col]
    t2 = plane.luff[col]
    out[:, 1] = t2
    w_r = radius - plane.l3_cos[col]
    w_z = p_z[r] + plane.l3_sin[col]
    t3 = np.arctan2(w_r, w_z) - t2 - lim.t3_mid
    t3 -= TAU * np.rint(t3 / TAU)
    t3 += lim.t3_mid
    np.minimum(np.maximum(t3, lim.t3_lo), lim.t3_hi, out=out[:, 2])  # np.clip's operations, less overhead
    rest = out[:, 3:]  # the extension left before each telescope, then its take (batch_nearest's accumulate)
    ext = np.minimum(np.maximum(np.hypot(w_r, w_z), lim.d_min), lim.d_max)
    np.subtract(ext, lim.d_min, out=rest[:, 0])
    rest[:, 1:] = plane.tele_head
    np.subtract.accumulate(rest, axis=1, out=rest)
    np.maximum(rest, 0.0, out=rest)
    np.minimum(rest, plane.tele_span, out=rest)
    rest += plane.tele_lo
    return out


def _slew(k_ik: IKConstants, alpha: FloatArray, t1_0: FloatArray) -> FloatArray:
    """:func:`robocrane.kinematics.batch.slew` with the same operations, before its clip into the window."""
    t = alpha + TAU * np.rint((t1_0 - alpha) / TAU)
    t -= TAU * (t > k_ik.t1_hi + EPS_RAD)
    t += TAU * (t < k_ik.t1_lo - EPS_RAD)
    return t


def _clip_slew(k_ik: IKConstants, t1: FloatArray) -> FloatArray:
    """Slews [rad] clipped into the slew window."""
    out: FloatArray = np.minimum(np.maximum(t1, k_ik.t1_lo), k_ik.t1_hi)
    return out
