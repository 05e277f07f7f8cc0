"""Why a boom-tip target is unreachable, in one sentence per target (issue 3).

First the distance from the inner-boom pivot: beyond the greatest or below the least distance the
boom tip can have from it, no luff can help. Otherwise joint limits block the target: the sentence
names the limits that are active at the nearest reachable point, i.e. the ones that stop the boom
tip from coming closer. Every sentence ends with that nearest point and its distance.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.kinematics.batch import solve_arrays
from robocrane.kinematics.planar import constants
from robocrane.kinematics.workspace import _reach_limits, nearest_many

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

#: A joint counts as at its limit within this [rad] or [m].
ACTIVE_TOL = 1e-7


def unreachable_reasons(crane: Crane, pts: FloatArray) -> list[str]:
    """One sentence per ``(N, 3)`` point [m]: empty where reachable, else why not and the nearest point."""
    k = constants(crane)
    lim = k.lim
    near, dist = nearest_many(crane, pts)
    with np.errstate(over="ignore"):  # a distance beyond the largest float is inf
        rho = np.hypot(np.hypot(pts[:, 0], pts[:, 1]), pts[:, 2] - lim.l1)
    low, high = _reach_limits(lim)
    blocked = np.flatnonzero((dist > 0.0) & (rho >= low) & (rho <= high))
    active = _active_limits(crane, near[blocked]) if blocked.size else []
    by_row = dict(zip(blocked.tolist(), active, strict=True))
    pivot = f"the inner-boom pivot at (0, 0, {lim.l1:g}) m"
    out = []
    for i in range(pts.shape[0]):
        if dist[i] == 0.0:
            out.append("")
            continue
        if rho[i] > high:
            head = (f"the target is beyond the maximum reach by {rho[i] - high:.4g} m (the boom tip reaches at most "
                    f"{high:.4g} m from {pivot})")
        elif rho[i] < low:
            head = (f"the target is below the minimum reach by {low - rho[i]:.4g} m (the boom tip stays at least "
                    f"{low:.4g} m from {pivot})")
        else:
            head = f"the target is blocked by joint limits: {by_row[i]}"
        a, b, c = near[i].tolist()
        out.append(f"{head}; the nearest reachable point is ({a:.4f}, {b:.4f}, {c:.4f}) m, {dist[i]:.4g} m away")
    return out


def _active_limits(crane: Crane, near: FloatArray) -> list[str]:
    """Which limits hold the configuration that reaches each (boundary) point: a clause per point."""
    k = constants(crane)
    q, ok = solve_arrays(k, near, np.asarray(crane.home))
    ext = q[:, 3:].sum(axis=1)
    tele = f"{k.names[3]}..{k.names[6]}"
    out = []
    for row, total, good in zip(q, ext, ok, strict=True):
        parts = []
        for j in range(3):
            for side, bound in (("lower", k.lower[j]), ("upper", k.upper[j])):
                if good and abs(row[j] - bound) <= ACTIVE_TOL:
                    parts.append(f"joint {k.names[j]} at its {side} limit ({math.degrees(bound):.4g} deg)")
        if good and abs(total - k.lim.d_max) <= ACTIVE_TOL:
            parts.append(f"the telescopes {tele} fully extended (D = {k.lim.d_max:.4g} m)")
        elif good and abs(total - k.lim.d_min) <= ACTIVE_TOL and k.lim.d_max > k.lim.d_min:
            parts.append(f"the telescopes {tele} fully retracted (D = {k.lim.d_min:.4g} m)")
        out.append("the closest the boom tip gets is with " + " and ".join(parts) if parts else "the joint limits")
    return out


def unreachable_reason(crane: Crane, point: Any) -> str:
    """Why ``point`` [m] is unreachable (empty when it is reachable); see :func:`unreachable_reasons`."""
    from robocrane.kinematics.ik import check_target

    return unreachable_reasons(crane, check_target(point)[None, :])[0]
