"""The goal of a lift in joint space: the crane's configurations that put the hook on the target.

The env's success condition is the hook within ``goal_tolerance`` (0.5 m) of the target. A joint-space
planner gets the configurations that put the hook exactly on it: the boom tip ``rope_length`` above the
target is redundant for the crane (three joints, two coordinates in the boom plane), so every luff of the
env's luff grid (5 deg apart over the luff range, ``world.luff_grid``) on both sides of the slew axis
(front, and over the top with the boom folded back) that reaches the tip within the limits gives one
configuration, completed in closed form (fold, total extension, sequential telescoping) as the env's
load-aware IK completes its candidates (:func:`robocrane.env.load_ik.move`). The slew of each side is the
one inside the slew window nearest the start's slew. The valid ones (:mod:`robocrane.planning.validity`)
form the goal set.
"""

from __future__ import annotations

import math

from numba import njit

from robocrane.env.world import tip_in_crane
from robocrane.kinematics.closed_form import SEQUENTIAL, complete, feasible, slew, telescope, unpack

__all__ = ["goal_configurations"]


@njit(cache=True)
def goal_configurations(g, world, setups, row, hx, hy, hz, t1_ref, out):
    """The configurations of the hook at (hx, hy, hz) [m, site] over the luff grid, both sides, into ``out``.

    ``out`` has at least ``2 * world.n_grid`` rows of 7; ``t1_ref`` [rad] picks each side's slew.

    Returns:
        The number of rows written.
    """
    k = unpack(g)
    w = world[0]
    setup = setups[row]
    x, y, z = tip_in_crane(setup, w.rope_length, hx, hy, hz)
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
