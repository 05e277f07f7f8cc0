"""The environment's IK with the load: the crane's "nearest" closed form, or the nearest luff that clears the load.

The crane's closed-form IK (policy "nearest") keeps the current luff whenever it still reaches the boom
tip. Lifting the hook straight up then steepens the outer boom until it passes through the container
hanging ``rope_length`` under the tip. A crane operator would lower or raise the inner boom instead:
the planar problem is redundant (three joints, two coordinates), and the other configurations of the
same tip can keep both booms clear of the load.

So each move (:func:`move`) is solved in two stages:

1. the crane's "nearest" closed form from the current configuration (``closed_form.solve`` with policy
   NEAREST, sequential telescoping);
2. only when that configuration's booms meet the carried container (their exact distance to it,
   :func:`~robocrane.env.world.boom_distance`, is 0) and the world clears booms: the luff angles of the
   world's grid (:data:`~robocrane.env.world.LUFF_GRID_STEP_DEG` over the luff range, both ends included)
   in order of their distance to the current luff (ties: the lower angle first), first all on the same
   side of the slew axis with the stage-1 slew, then all over the top (the slew ``t1 + pi`` nearest the
   current slew, when the slew window has it); each is checked by ``closed_form.feasible``, completed by
   ``closed_form.complete`` and ``telescope`` (sequential), and the first whose booms clear the load
   (exact distance > 0) is taken. When none does, the stage-1 answer stands and the step is a collision.

Both stages return the booms' distance to the load for the configuration they chose: the environment's
lidar and collision test use it, so the booms are measured once per step.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robocrane.env.world import boom_distance, tip_in_crane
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

__all__ = ["candidate_order", "move", "moves"]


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
def move(k, world, setup, hx, hy, hz, q0, out, work):
    """Configuration for the hook at (hx, hy, hz) [m, site] from ``q0`` (7,), written into ``out`` (7,).

    ``k`` is the crane's geometry as the kinematics kernels read it (``closed_form.unpack(crane.geometry)``),
    ``work`` scratch space of at least ``world.n_grid + 7`` floats.

    Returns:
        ``(ok, boom_distance)``: ``ok`` False when the crane cannot reach the tip within its limits (the
        distance is then inf, ``out`` unspecified); the distance [m] from the counted booms of ``out`` to the
        container, 0 when they meet it (no clear configuration found).
    """
    w = world[0]
    x, y, z = tip_in_crane(setup, w.rope_length, hx, hy, hz)
    if not solve(k, x, y, z, q0, NEAREST, 0.0, ANY, SEQUENTIAL, out):
        return False, math.inf
    dist = boom_distance(k, world, setup, out, hx, hy, hz)
    if dist > 0.0 or not w.clear_booms:
        return True, dist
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
        for i in range(n):
            t2 = w.luff_grid[int(order[i])]
            if not feasible(k, radius, p_z, t2):
                continue
            cand[0] = slew_c
            cand[1], cand[2], ext = complete(k, radius, p_z, t2)
            telescope(k, ext, SEQUENTIAL, cand)
            d = boom_distance(k, world, setup, cand, hx, hy, hz)
            if d > 0.0:
                out[:] = cand
                return True, d
    return True, 0.0


@njit(cache=True)
def moves(g, world, setups, rows, hook, q0, q_out, ok_out, dist_out):
    """:func:`move` of rows ``i``: the crane's geometry ``g`` (``crane.geometry``), setup rows ``rows (N,)``, hooks
    ``(N, 3)``, starts ``(N, 7)``; rows that fail keep q0."""
    k = unpack(g)
    work = np.empty(7 + world[0].n_grid)
    for i in range(hook.shape[0]):
        ok, dist = move(k, world, setups[rows[i]], hook[i, 0], hook[i, 1], hook[i, 2], q0[i], q_out[i], work)
        if not ok:
            q_out[i] = q0[i]
        ok_out[i], dist_out[i] = ok, dist
