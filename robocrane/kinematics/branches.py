"""Every closed-form branch of one target, for callers that choose for themselves (``Crane.ik_all``).

For a given total extension D the planar problem has two knuckle solutions (law of cosines), and the
target has two sides of the slew axis (front, and over the top with the boom folded back past it),
each with every slew angle ``atan2(y, x) (+ 180 deg) + n 360 deg`` inside the slew window.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, is_real
from robocrane.errors import InvalidInputError
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics.geometry import EPS_RAD, TAU
from robocrane.kinematics.result import IKBranch

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

#: A branch counts as reaching the target when FK lands within this [m].
REACH_TOL = 1e-9
#: Telescoping modes by name.
TELESCOPING = {"sequential": cf.SEQUENTIAL, "synchronous": cf.SYNCHRONOUS}


def all_branches(crane: Crane, target: Any, q0: Any = None, *, extension: float | None = None,
                 telescoping: str = "sequential") -> list[IKBranch]:
    """Every branch for ``target`` [m] at total extension ``extension`` [m].

    Args:
        crane: The crane.
        target: Boom-tip position (x, y, z) [m].
        q0: Current configuration (home when None); its slew is used on the slew axis.
        extension: Total extension D [m]; default: the D of the default-policy solution from ``q0``
            (of the nearest reachable point when the target is unreachable).
        telescoping: "sequential" or "synchronous" split of D over d4..d7.

    Raises:
        InvalidInputError: On a malformed target or ``q0``, an extension that is not a number or outside the
            telescopes' range, or an unknown telescoping.
    """
    from robocrane.kinematics import workspace
    from robocrane.kinematics.arguments import check_target, start_configuration

    point = check_target(target)
    start = start_configuration(crane, q0)
    if not isinstance(telescoping, str) or telescoping not in TELESCOPING:
        raise InvalidInputError(f"telescoping must be one of {', '.join(TELESCOPING)}, got {telescoping!r}")
    k = crane.geometry
    d_min, d_max = crane.extension_range
    if extension is None:
        near = workspace.nearest_reachable(crane, point)
        found = np.empty(7)
        ok = cf.solve(k, near[0], near[1], near[2], start, cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, found)
        ext = float(found[3:].sum()) if ok else d_min
    else:
        if not is_real(extension):
            raise InvalidInputError(f"extension must be a number of metres or None, got {extension!r}")
        ext = float(extension)
        if not (math.isfinite(ext) and d_min - 1e-12 <= ext <= d_max + 1e-12):
            raise InvalidInputError(f"extension = {ext} m is outside the telescopes' range "
                                    f"[{d_min:.6g}, {d_max:.6g}] m")
        ext = min(max(ext, d_min), d_max)
    q = np.zeros(7)
    cf.telescope(k, ext, TELESCOPING[telescoping], q)
    tele = tuple(q[3:].tolist())
    x, y, z = point.tolist()
    r = math.hypot(x, y)
    alpha = math.atan2(y, x)
    lower, upper = crane.limits.lower, crane.limits.upper
    out = []
    for side, p_r, base in (("front", r, alpha), ("over-the-top", -r, alpha + math.pi)):
        for turns, t1 in slews(crane, base, float(start[0]) if r == 0.0 else None):
            for knuckle, t2, t3 in knuckles(crane, p_r, z - crane.l1, ext):
                q = np.array((t1, t2, t3) + tele)
                q[:3] = snap(q[:3], lower[:3], upper[:3])
                error = float(np.linalg.norm(crane.position(q) - point))
                out.append(IKBranch(q=q, side=side, slew_turns=turns, knuckle=knuckle, extension=ext,
                                    reachable=error <= REACH_TOL, within_limits=bool(crane.limits.contains(q)),
                                    position_error=error))
    return out


def snap(angles: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """Angles within EPS_RAD outside a limit (rounding) moved onto it, as the solver does."""
    below = (angles < lower) & (angles >= lower - EPS_RAD)
    above = (angles > upper) & (angles <= upper + EPS_RAD)
    return np.where(below, lower, np.where(above, upper, angles))


def slews(crane: Crane, base: float, on_axis: float | None) -> list[tuple[int, float]]:
    """``(n, base + 2 pi n)`` inside the slew window; the nearest one outside it when none is inside."""
    if on_axis is not None:
        return [(0, on_axis)]
    t1_lo, t1_hi = float(crane.limits.lower[0]), float(crane.limits.upper[0])
    first = math.ceil((t1_lo - base) / TAU - 1e-12)
    found = [(n, base + TAU * n) for n in range(first, first + 3) if t1_lo - 1e-12 <= base + TAU * n <= t1_hi + 1e-12]
    if found:
        return [(n, min(max(t, t1_lo), t1_hi)) for n, t in found]
    n = round((0.5 * (t1_lo + t1_hi) - base) / TAU)
    return [(n, base + TAU * n)]


def knuckles(crane: Crane, p_r: float, p_z: float, ext: float) -> list[tuple[str, float, float]]:
    """The up and down knuckle solutions ``(name, t2, t3)``; the closest approach when there is none."""
    k = crane.geometry
    exists, up, down = cf.extension_luffs(k, p_r, p_z, ext)
    if not exists:  # no solution: the closest approach has the knuckle towards (or away from) the target
        rho = math.hypot(p_r, p_z)
        l3 = crane.l3
        arg = (rho * rho + l3 * l3 - ext * ext) / (2.0 * l3 * rho) if rho > 0.0 else 1.0
        t2 = -math.atan2(p_z, p_r) - math.acos(min(max(arg, -1.0), 1.0))
        mid = float(crane.geometry[0]["t2_mid"])
        up = down = mid + cf.wrap(t2 - mid)
    out = []
    for name, t2 in (("up", up), ("down", down)):
        t3, _ = cf.aim(k, p_r, p_z, t2, math.cos(t2), math.sin(t2))
        out.append((name, t2, t3))
    return out
