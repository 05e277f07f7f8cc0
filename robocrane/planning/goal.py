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

from numba import njit

from robocrane.env.load_ik import grid_configurations
from robocrane.env.world import tip_in_crane
from robocrane.kinematics.closed_form import unpack

__all__ = ["goal_configurations"]


@njit(cache=True)
def goal_configurations(g, world, setups, row, hx, hy, hz, t1_ref, out):
    """The configurations of the hook at (hx, hy, hz) [m, site] over the luff grid, both sides, into ``out``
    (:func:`robocrane.env.load_ik.grid_configurations` of its boom tip).

    ``out`` has at least ``2 * world.n_grid`` rows of 7; ``t1_ref`` [rad] picks each side's slew.

    Returns:
        The number of rows written.
    """
    x, y, z = tip_in_crane(setups[row], world[0].rope_length, hx, hy, hz)
    return grid_configurations(unpack(g), world, x, y, z, t1_ref, out)
