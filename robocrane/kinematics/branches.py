"""Every closed-form branch of one target, for callers that choose for themselves (``Crane.ik_all``).

For a given total extension D the planar problem has two knuckle solutions (law of cosines), and the
target has two sides of the slew axis (front, and over the top with the boom folded back past it),
each with every slew angle ``atan2(y, x) (+ 180 deg) + n 360 deg`` inside the slew window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, is_real
from robocrane.errors import InvalidInputError
from robocrane.kinematics import scalar
from robocrane.kinematics.planar import EPS_RAD, TAU, IKConstants, constants

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

#: A branch counts as reaching the target when FK lands within this [m].
REACH_TOL = 1e-9


@dataclass(frozen=True)
class IKBranch:
    """One closed-form branch for a target.

    Attributes:
        q: Configuration ``(7,)`` [rad, m]; finite, but outside the limits when ``within_limits`` is False.
        side: "front" (positive signed radius) or "over-the-top" (negative: boom folded back past the slew axis).
        slew_turns: ``n`` in ``slew = atan2(y, x) (+ pi) + 2 pi n``.
        knuckle: "up" (the higher knuckle) or "down".
        extension: Total telescope extension D [m].
        reachable: True when FK(q) is the target (within 1e-9 m): the law of cosines has a solution.
        within_limits: True when every joint is within its limits.
        position_error: Distance from FK(q) to the target [m].
    """

    q: FloatArray
    side: str
    slew_turns: int
    knuckle: str
    extension: float
    reachable: bool
    within_limits: bool
    position_error: float

    def __post_init__(self) -> None:
        self.q.setflags(write=False)

    @property
    def success(self) -> bool:
        """Reachable and within the limits."""
        return self.reachable and self.within_limits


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
    from robocrane.kinematics import ik, workspace

    point = ik.check_target(target)
    start = ik.start_configuration(crane, q0)
    if not isinstance(telescoping, str) or telescoping not in scalar.TELESCOPING:
        raise InvalidInputError(f"telescoping must be one of {', '.join(scalar.TELESCOPING)}, got {telescoping!r}")
    k = constants(crane)
    if extension is None:
        near = workspace.nearest_reachable(crane, point)
        nx, ny, nz = near.tolist()
        found = scalar.solve(k, nx, ny, nz, tuple(start.tolist()))
        ext = k.lim.d_min if found is None else sum(found[3:])
    else:
        if not is_real(extension):
            raise InvalidInputError(f"extension must be a number of metres or None, got {extension!r}")
        ext = float(extension)
        if not (math.isfinite(ext) and k.lim.d_min - 1e-12 <= ext <= k.lim.d_max + 1e-12):
            raise InvalidInputError(f"extension = {ext} m is outside the telescopes' range "
                                    f"[{k.lim.d_min:.6g}, {k.lim.d_max:.6g}] m")
        ext = min(max(ext, k.lim.d_min), k.lim.d_max)
    tele = scalar.telescope(k, ext, telescoping)
    x, y, z = point.tolist()
    r = math.hypot(x, y)
    alpha = math.atan2(y, x)
    out = []
    for side, p_r, base in (("front", r, alpha), ("over-the-top", -r, alpha + math.pi)):
        for turns, t1 in _slews(k, base, float(start[0]) if r == 0.0 else None):
            for knuckle, t2, t3 in _knuckles(k, p_r, z - k.lim.l1, ext):
                q = np.array((t1, t2, t3) + tele)
                q[:3] = _snap(q[:3], crane.limits.lower[:3], crane.limits.upper[:3])
                error = float(np.linalg.norm(crane.position(q) - point))
                out.append(IKBranch(q=q, side=side, slew_turns=turns, knuckle=knuckle, extension=ext,
                                    reachable=error <= REACH_TOL, within_limits=bool(crane.limits.contains(q)),
                                    position_error=error))
    return out


def _snap(angles: FloatArray, lower: FloatArray, upper: FloatArray) -> FloatArray:
    """Angles within EPS_RAD outside a limit (rounding) moved onto it, as the solver does."""
    below = (angles < lower) & (angles >= lower - EPS_RAD)
    above = (angles > upper) & (angles <= upper + EPS_RAD)
    return np.where(below, lower, np.where(above, upper, angles))


def _slews(k: IKConstants, base: float, on_axis: float | None) -> list[tuple[int, float]]:
    """``(n, base + 2 pi n)`` inside the slew window; the nearest one outside it when none is inside."""
    if on_axis is not None:
        return [(0, on_axis)]
    first = math.ceil((k.t1_lo - base) / TAU - 1e-12)
    found = [(n, base + TAU * n) for n in range(first, first + 3)
             if k.t1_lo - 1e-12 <= base + TAU * n <= k.t1_hi + 1e-12]
    if found:
        return [(n, min(max(t, k.t1_lo), k.t1_hi)) for n, t in found]
    n = round((0.5 * (k.t1_lo + k.t1_hi) - base) / TAU)
    return [(n, base + TAU * n)]


def _knuckles(k: IKConstants, p_r: float, p_z: float, ext: float) -> list[tuple[str, float, float]]:
    """The up and down knuckle solutions ``(name, t2, t3)``; the closest approach when there is none."""
    from robocrane.kinematics.policy_reasons import complete_fold

    lim = k.lim
    luffs = scalar.extension_luffs(lim, p_r, p_z, ext, None)
    if not luffs:  # no solution: the closest approach has the knuckle towards (or away from) the target
        rho = math.hypot(p_r, p_z)
        arg = (rho * rho + lim.l3sq - ext * ext) / (2.0 * lim.l3 * rho) if rho > 0.0 else 1.0
        t2 = -math.atan2(p_z, p_r) - math.acos(min(max(arg, -1.0), 1.0))
        luffs = [lim.t2_mid + scalar.wrap(t2 - lim.t2_mid)] * 2
    up_first = math.sin(luffs[0]) <= math.sin(luffs[1])
    ordered = luffs if up_first else luffs[::-1]
    return [(name, t2, complete_fold(k, p_r, p_z, t2)) for name, t2 in zip(("up", "down"), ordered, strict=True)]
