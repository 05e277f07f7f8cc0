"""The environment's IK with the load: the crane's "nearest" closed form, or the nearest luff that clears the load.

The crane's closed-form IK (policy "nearest") keeps the current luff whenever it still reaches the boom
tip. Lifting the hook straight up then steepens the outer boom until it passes through the container
hanging ``rope_length`` under the tip. A crane operator would lower or raise the inner boom instead:
the planar problem is redundant (three joints, two coordinates), and the other configurations of the
same tip can keep both booms clear of the load.

So each move (:func:`move`) is solved in two stages, within one step's reach (each joint's largest change,
its velocity limit times the step time):

1. the crane's "nearest" closed form from the current configuration (``closed_form.solve`` with policy
   NEAREST, sequential telescoping);
2. only when that configuration's booms come within ``world.boom_margin`` of the carried container (their
   exact distances to it, :func:`~robocrane.env.world.boom_gaps`) or it lies beyond the reach (a slew flip,
   say), and the world clears booms: the luff angles of the world's grid
   (:data:`~robocrane.env.world.LUFF_GRID_STEP_DEG` over the luff range, both ends included) in order of
   their distance to the current luff (ties: the lower angle first), first all on the same side of the
   slew axis with the stage-1 slew, then all over the top (the slew ``t1 + pi`` nearest the current slew,
   when the slew window has it); each is checked by ``closed_form.feasible``, completed by
   ``closed_form.complete`` and ``telescope`` (sequential), and the first within the reach whose booms are
   at least the margin from the load is taken. When none is, the stage-1 answer stands if it lies within
   the reach (a collision if its booms meet the load), and the move fails if it does not.

Both stages return the booms' distances to the load for the configuration they chose: the environment's
swept check, lidar and collision test use them, so the booms of the end pose are measured once per step.
:func:`roomiest` (the scenarios' start pose) takes the candidate whose booms are farthest from the load.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robocrane.env.world import boom_distance, boom_gaps, tip_in_crane
from robocrane.kinematics.closed_form import (
    ANY,
    NEAREST,
    SEQUENTIAL,
    complete,
    feasible,
    slew,
    solve,
    telescope,
    unpack,
)

__all__ = ["candidate_order", "grid_configurations", "move", "moves", "roomiest", "roomiest_many", "within"]


@njit(cache=True)
def candidate_order(grid, n, t2_0, order):
    """The indices of ``grid[:n]`` (increasing) by distance to ``t2_0``, ties lower first, into ``order[:n]``.

    The grid luffs at or below ``t2_0`` get nearer going down, those above going up: merging the two runs
    (the lower one first on equal distance) is the stable sort by distance.
    """
    below = -1
    while below + 1 < n and grid[below + 1] <= t2_0:
        below += 1
    above = below + 1
    for i in range(n):
        if above >= n or (below >= 0 and abs(grid[below] - t2_0) <= abs(grid[above] - t2_0)):
            order[i] = below
            below -= 1
        else:
            order[i] = above
            above += 1


@njit(cache=True)
def within(q0, q, reach):
    """Whether every joint of ``q`` (7,) is within ``reach`` (7,) of ``q0`` ([rad, m]; inf: no bound)."""
    for j in range(7):
        if not abs(q[j] - q0[j]) <= reach[j]:
            return False
    return True


@njit(cache=True)
def move(k, world, setup, hx, hy, hz, q0, reach, out, work):
    """Configuration for the hook at (hx, hy, hz) [m, site] from ``q0`` (7,), written into ``out`` (7,).

    ``k`` is the crane's geometry as the kinematics kernels read it (``closed_form.unpack(crane.geometry)``),
    ``reach`` (7,) the largest change of each joint [rad, m] the move may make (the joint's velocity limit
    times the step time; inf for none), ``work`` scratch space of at least ``world.n_grid + 7`` floats.
    A stage-1 answer beyond ``reach`` (a slew flip, say) is replaced by the first stage-2 candidate within
    it whose booms clear the load; stage-2 candidates beyond it are skipped.

    Returns:
        ``(ok, inner, outer)``: ``ok`` False when the crane cannot reach the tip within its limits and
        ``reach`` (the distances are then inf, ``out`` unspecified); the distances [m] from the inner and the
        outer boom of ``out`` to the container (:func:`~robocrane.env.world.boom_gaps`), 0 for a boom that
        meets it (no clear configuration found).
    """
    w = world[0]
    x, y, z = tip_in_crane(setup, w.rope_length, hx, hy, hz)
    if not solve(k, x, y, z, q0, NEAREST, 0.0, ANY, SEQUENTIAL, out):
        return False, math.inf, math.inf
    inner, outer = boom_gaps(k, world, setup, out, hx, hy, hz)
    in_reach = within(q0, out, reach)
    if in_reach and (min(inner, outer) >= w.boom_margin or not w.clear_booms):
        return True, inner, outer
    if not w.clear_booms:
        return False, math.inf, math.inf
    t1 = out[0]
    p_r = x * math.cos(t1) + y * math.sin(t1)  # the tip's signed radius along the stage-1 slew
    p_z = z - k.l1
    t2_0 = min(max(q0[1], k.lower[1]), k.upper[1])
    n = w.n_grid
    order = work[7:7 + n]
    candidate_order(w.luff_grid, n, t2_0, order)
    cand = work[:7]
    for side in range(2):
        slew_c, radius = t1, p_r
        if side == 1:  # over the top: the other slew, nearest the current one
            slew_c = slew(k, t1 + math.pi, min(max(q0[0], k.lower[0]), k.upper[0]))
            if slew_c != slew_c:
                break
            radius = -p_r
        if not abs(slew_c - q0[0]) <= reach[0]:
            continue
        for i in range(n):
            t2 = w.luff_grid[int(order[i])]
            if not abs(t2 - q0[1]) <= reach[1]:
                break  # the grid goes on away from the current luff
            if not feasible(k, radius, p_z, t2):
                continue
            cand[0] = slew_c
            cand[1], cand[2], ext = complete(k, radius, p_z, t2)
            telescope(k, ext, SEQUENTIAL, cand)
            if not within(q0, cand, reach):
                continue
            c_inner, c_outer = boom_gaps(k, world, setup, cand, hx, hy, hz)
            if min(c_inner, c_outer) >= w.boom_margin:
                out[:] = cand
                return True, c_inner, c_outer
    if in_reach:  # the stage-1 answer stands (a collision when its booms meet the load)
        return True, inner, outer
    return False, math.inf, math.inf


@njit(cache=True)
def moves(g, world, setups, rows, hook, q0, reach, q_out, ok_out, dist_out):
    """:func:`move` of rows ``i``: the crane's geometry ``g`` (``crane.geometry``), setup rows ``rows (N,)``, hooks
    ``(N, 3)``, starts ``(N, 7)``, the joints' reach ``(7,)``; rows that fail keep q0."""
    k = unpack(g)
    work = np.empty(7 + world[0].n_grid)
    for i in range(hook.shape[0]):
        ok, inner, outer = move(k, world, setups[rows[i]], hook[i, 0], hook[i, 1], hook[i, 2], q0[i], reach,
                                q_out[i], work)
        if not ok:
            q_out[i] = q0[i]
        ok_out[i], dist_out[i] = ok, min(inner, outer)


@njit(cache=True)
def grid_configurations(k, world, x, y, z, t1_ref, out):
    """The configurations of the boom tip at (x, y, z) [m, crane frame] over the luff grid, both sides of the
    slew axis, into ``out`` (at least ``2 * world.n_grid`` rows of 7): the front side first, each side's luffs
    in the grid's order, each checked by ``feasible``, completed in closed form and telescoped sequentially;
    ``t1_ref`` [rad] picks each side's slew (the one inside the slew window nearest it).

    Returns:
        The number of rows written.
    """
    w = world[0]
    radius = math.sqrt(x * x + y * y)
    alpha = math.atan2(y, x)
    p_z = z - k.l1
    n = 0
    for side in range(2):
        t1 = slew(k, alpha + side * math.pi, t1_ref)
        if t1 != t1:  # NaN: no slew of this side inside the window
            continue
        p_r = radius if side == 0 else -radius
        for i in range(w.n_grid):
            t2 = w.luff_grid[i]
            if not feasible(k, p_r, p_z, t2):
                continue
            q = out[n]
            q[0] = t1
            q[1], q[2], ext = complete(k, p_r, p_z, t2)
            telescope(k, ext, SEQUENTIAL, q)
            n += 1
    return n


@njit(cache=True)
def roomiest(k, world, setup, hx, hy, hz, out, cand):
    """The configuration for the hook at (hx, hy, hz) [m, site] whose booms are farthest from the load, into ``out``.

    The candidates are :func:`grid_configurations` (both sides of the slew axis, every luff of the grid,
    completed in closed form), the slew of each side taken nearest 0; ties go to the first (the front side,
    the lower luff). ``cand`` is scratch space of at least ``2 * world.n_grid`` rows of 7.

    Returns:
        ``(ok, boom_distance)``: ``ok`` False when no configuration reaches the tip within the limits.
    """
    w = world[0]
    x, y, z = tip_in_crane(setup, w.rope_length, hx, hy, hz)
    best = -math.inf
    for i in range(grid_configurations(k, world, x, y, z, 0.0, cand)):
        d = boom_distance(k, world, setup, cand[i], hx, hy, hz)
        if d > best:
            best = d
            out[:] = cand[i]
    return best > -math.inf, best


@njit(cache=True)
def roomiest_many(g, world, setups, rows, hook, q_out, ok_out, dist_out):
    """:func:`roomiest` of rows ``i``: setup rows ``rows (N,)``, hooks ``(N, 3)``."""
    k = unpack(g)
    cand = np.empty((2 * world[0].n_grid, 7))
    for i in range(hook.shape[0]):
        ok, dist = roomiest(k, world, setups[rows[i]], hook[i, 0], hook[i, 1], hook[i, 2], q_out[i], cand)
        ok_out[i], dist_out[i] = ok, dist
