"""Why the closed-form solver returned no configuration: the workspace, or the chosen policy (issue 3).

A target outside the workspace gets the sentence of :mod:`robocrane.kinematics.reasons`. A target
inside it that the fixed luff or fixed extension cannot reach gets the joint values those would need
and the limits they break, per side of the slew axis.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from robocrane._checks import FloatArray
from robocrane.kinematics import scalar
from robocrane.kinematics.planar import EPS_M, EPS_RAD, IKConstants, constants
from robocrane.kinematics.reasons import unreachable_reasons
from robocrane.kinematics.workspace import reachable_flat

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane


def policy_reasons(crane: Crane, pts: FloatArray, starts: FloatArray, policy: str, value: float,
                   knuckle: str | None) -> list[str]:
    """Reasons for ``(N, 3)`` unsolved targets [m] from ``(N, 7)`` starts (vectorized where it matters)."""
    k = constants(crane)
    inside = reachable_flat(k, pts) if pts.shape[0] else np.zeros(0, dtype=bool)
    out = [""] * pts.shape[0]
    outside = np.flatnonzero(~inside)
    for i, text in zip(outside.tolist(), unreachable_reasons(crane, pts[outside]), strict=True):
        out[i] = text
    for i in np.flatnonzero(inside).tolist():
        out[i] = _policy_sentence(k, pts[i].tolist(), starts[i].tolist(), policy, value, knuckle)
    return out


def policy_reason(crane: Crane, target: FloatArray, start: Sequence[float], policy: str, value: float,
                  knuckle: str | None) -> str:
    """:func:`policy_reasons` of one target."""
    return policy_reasons(crane, target[None, :], np.asarray(start, dtype=np.float64)[None, :], policy, value,
                          knuckle)[0]


def _policy_sentence(k: IKConstants, target: list[float], start: list[float], policy: str, value: float,
                     knuckle: str | None) -> str:
    x, y, z = target
    r = math.hypot(x, y)
    alpha = math.atan2(y, x)
    t1_0 = min(max(start[0], k.t1_lo), k.t1_hi)
    parts = []
    for label, p_r, angle in (("front", r, alpha), ("over the top", -r, alpha + math.pi)):
        t1 = t1_0 if r == 0.0 else scalar.slew(k, angle, t1_0)
        if t1 is None:
            parts.append(f"{label}: the slew would be outside [{math.degrees(k.t1_lo):.4g}, "
                         f"{math.degrees(k.t1_hi):.4g}] deg")
        elif policy == "luff":
            parts.append(f"{label}: {_luff_needs(k, p_r, z - k.lim.l1, value)}")
        else:
            parts.append(f"{label}: {_extension_needs(k, p_r, z - k.lim.l1, value, knuckle)}")
    if policy == "luff":
        head = f"with joint {k.names[1]} fixed at {math.degrees(value):.4g} deg the target is out of reach"
    else:
        which = f" and the {knuckle} knuckle" if knuckle else ""
        head = f"with the total extension fixed at D = {value:.4g} m{which} the target is out of reach"
    return f"{head} ({'; '.join(parts)}); other policies reach it"


def _luff_needs(k: IKConstants, p_r: float, p_z: float, t2: float) -> str:
    lim = k.lim
    w_r, w_z = p_r - lim.l3 * math.cos(t2), p_z + lim.l3 * math.sin(t2)
    ext = math.hypot(w_r, w_z)
    t3 = scalar.wrap(math.atan2(w_r, w_z) - t2 - lim.t3_mid) + lim.t3_mid
    return _violations(k, None, t3, ext) or "blocked at a limit by rounding"


def _extension_needs(k: IKConstants, p_r: float, p_z: float, ext: float, knuckle: str | None) -> str:
    lim = k.lim
    rho = math.hypot(p_r, p_z)
    luffs = scalar.extension_luffs(lim, p_r, p_z, ext, knuckle)
    if not luffs:
        return (f"the tip is {rho:.4g} m from the inner-boom pivot but with D = {ext:.4g} m it can only be "
                f"{abs(lim.l3 - ext):.4g} to {lim.l3 + ext:.4g} m from it")
    found = []
    for t2 in luffs:
        t3 = complete_fold(k, p_r, p_z, t2)
        name = knuckle or ("up" if math.sin(t2) <= min(math.sin(v) for v in luffs) else "down")
        found.append(f"{name} knuckle: {_violations(k, t2, t3, None) or 'blocked at a limit by rounding'}")
    return ", ".join(found)


def complete_fold(k: IKConstants, p_r: float, p_z: float, t2: float) -> float:
    """The fold angle [rad] (unclipped, near the fold window) that aims the outer boom at ``p`` from luff ``t2``."""
    lim = k.lim
    w_r, w_z = p_r - lim.l3 * math.cos(t2), p_z + lim.l3 * math.sin(t2)
    return scalar.wrap(math.atan2(w_r, w_z) - t2 - lim.t3_mid) + lim.t3_mid


def _violations(k: IKConstants, t2: float | None, t3: float, ext: float | None) -> str:
    lim = k.lim
    out = []
    for j, value in ((1, t2), (2, t3)):
        if value is None:
            continue
        lo, hi = k.lower[j], k.upper[j]
        if value < lo - EPS_RAD or value > hi + EPS_RAD:
            side, bound = ("below its lower", lo) if value < lo else ("above its upper", hi)
            out.append(f"joint {k.names[j]} would be {math.degrees(value):.4g} deg, {side} limit "
                       f"{math.degrees(bound):.4g} deg")
    if ext is not None and not (lim.d_min - EPS_M <= ext <= lim.d_max + EPS_M):
        out.append(f"the total extension would be {ext:.4g} m, outside the telescopes' range "
                   f"[{lim.d_min:.4g}, {lim.d_max:.4g}] m")
    return " and ".join(out)
