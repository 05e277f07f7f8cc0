"""The sentences of a failed closed-form solve: why a target is out of reach, and what reaches nearest.

Outside the workspace: beyond the maximum reach, below the minimum reach, or blocked by the joint
limits (the limits active at the nearest reachable point), each with that point. Inside the workspace,
for a policy with a fixed extension or luff: which limits the fixed value runs into on each side.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics.geometry import EPS_M, EPS_RAD, reach_limits
from robocrane.kinematics.workspace import nearest_many, reachable_points

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

#: A joint counts as at its limit within this [rad] or [m].
ACTIVE_TOL = 1e-7
#: Policy names, by code of :mod:`robocrane.kinematics.closed_form`.
POLICY_CODES = {"nearest": cf.NEAREST, "min-extension": cf.MIN_EXTENSION, "extension": cf.EXTENSION,
                "luff": cf.LUFF}
KNUCKLE_CODES = {None: cf.ANY, "up": cf.UP, "down": cf.DOWN}


def unreachable_reasons(crane: Crane, pts: FloatArray,
                        nearest: tuple[FloatArray, FloatArray] | None = None) -> list[str]:
    """One sentence per ``(N, 3)`` point [m]: empty where reachable, else why not and the nearest point.

    ``nearest``: the points' :func:`~robocrane.kinematics.workspace.nearest_many`, when the caller has it.
    """
    l1 = crane.l1
    near, dist = nearest_many(crane, pts) if nearest is None else nearest
    with np.errstate(over="ignore"):  # a distance beyond the largest float is inf
        rho = np.hypot(np.hypot(pts[:, 0], pts[:, 1]), pts[:, 2] - l1)
    low, high = reach_limits(crane.geometry)
    blocked = np.flatnonzero((dist > 0.0) & (rho >= low) & (rho <= high))
    active = active_limits(crane, near[blocked]) if blocked.size else []
    by_row = dict(zip(blocked.tolist(), active, strict=True))
    pivot = f"the inner-boom pivot at (0, 0, {l1:g}) m"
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
        out.append(f"{head}; the nearest reachable point is ({a:.4f}, {b:.4f}, {c:.4f}) m (crane frame), "
                   f"{dist[i]:.4g} m away")
    return out


def active_limits(crane: Crane, near: FloatArray) -> list[str]:
    """Which limits hold the configuration that reaches each (boundary) point: a clause per point."""
    names = crane.joint_names
    lower, upper = crane.limits.lower, crane.limits.upper
    d_min, d_max = crane.extension_range
    tele = f"{names[3]}..{names[6]}"
    out = []
    n = near.shape[0]
    configs, solved = np.empty((n, 7)), np.empty(n, dtype=np.bool_)
    cf.solve_many(crane.geometry, np.ascontiguousarray(near), np.broadcast_to(crane.home, (n, 7)), cf.NEAREST, 0.0,
                  cf.ANY, cf.SEQUENTIAL, configs, solved, np.empty(n, dtype=np.int64), np.empty(n))
    for q, good in zip(configs, solved.tolist(), strict=True):
        parts = []
        for j in range(3):
            for side, bound in (("lower", lower[j]), ("upper", upper[j])):
                if good and abs(q[j] - bound) <= ACTIVE_TOL:
                    parts.append(f"joint {names[j]} at its {side} limit ({math.degrees(bound):.4g} deg)")
        total = float(q[3:].sum())
        if good and abs(total - d_max) <= ACTIVE_TOL:
            parts.append(f"the telescopes {tele} fully extended (D = {d_max:.4g} m)")
        elif good and abs(total - d_min) <= ACTIVE_TOL and d_max > d_min:
            parts.append(f"the telescopes {tele} fully retracted (D = {d_min:.4g} m)")
        out.append("the closest the boom tip gets is with " + " and ".join(parts) if parts else "the joint limits")
    return out


def unreachable_reason(crane: Crane, point: Any) -> str:
    """Why ``point`` [m] is unreachable (empty when it is reachable); see :func:`unreachable_reasons`."""
    from robocrane.kinematics.arguments import check_target

    return unreachable_reasons(crane, check_target(point)[None, :])[0]


def policy_reasons(crane: Crane, pts: FloatArray, starts: FloatArray, policy: str, value: float,
                   knuckle: str | None, nearest: tuple[FloatArray, FloatArray] | None = None) -> list[str]:
    """Reasons for ``(N, 3)`` unsolved targets [m] from ``(N, 7)`` starts: outside the workspace or the policy.

    ``nearest``: the targets' :func:`~robocrane.kinematics.workspace.nearest_many`, when the caller has it.
    """
    if nearest is None:
        inside = reachable_points(crane.geometry, pts) if pts.shape[0] else np.zeros(0, dtype=bool)
    else:
        inside = nearest[1] == 0.0  # nearest_many's distance is 0 exactly where the workspace test holds
    out = [""] * pts.shape[0]
    outside = np.flatnonzero(~inside)
    given = None if nearest is None else (nearest[0][outside], nearest[1][outside])
    for i, text in zip(outside.tolist(), unreachable_reasons(crane, pts[outside], given), strict=True):
        out[i] = text
    for i in np.flatnonzero(inside).tolist():
        out[i] = policy_sentence(crane, pts[i].tolist(), starts[i].tolist(), policy, value, knuckle)
    return out


def policy_sentence(crane: Crane, target: list[float], start: list[float], policy: str, value: float,
                    knuckle: str | None) -> str:
    """Why a fixed extension or luff cannot reach a target inside the workspace, side by side."""
    k = crane.geometry
    x, y, z = target
    r = math.hypot(x, y)
    alpha = math.atan2(y, x)
    t1_lo, t1_hi = float(crane.limits.lower[0]), float(crane.limits.upper[0])
    t1_0 = min(max(start[0], t1_lo), t1_hi)
    p_z = z - crane.l1
    parts = []
    for label, p_r, angle in (("front", r, alpha), ("over the top", -r, alpha + math.pi)):
        t1 = t1_0 if r == 0.0 else cf.slew(k, angle, t1_0)
        if math.isnan(t1):
            parts.append(f"{label}: the slew would be outside [{math.degrees(t1_lo):.4g}, "
                         f"{math.degrees(t1_hi):.4g}] deg")
        elif policy == "luff":
            t3, ext = cf.aim(k, p_r, p_z, value, math.cos(value), math.sin(value))
            parts.append(f"{label}: {violations(crane, None, t3, ext) or 'blocked at a limit by rounding'}")
        else:
            parts.append(f"{label}: {extension_needs(crane, p_r, p_z, value, knuckle)}")
    if policy == "luff":
        head = f"with joint {crane.joint_names[1]} fixed at {math.degrees(value):.4g} deg the target is out of reach"
    else:
        which = f" and the {knuckle} knuckle" if knuckle else ""
        head = f"with the total extension fixed at D = {value:.4g} m{which} the target is out of reach"
    return f"{head} ({'; '.join(parts)}); other policies reach it"


def extension_needs(crane: Crane, p_r: float, p_z: float, ext: float, knuckle: str | None) -> str:
    """What the two knuckle solutions of a fixed extension ``ext`` [m] would violate."""
    k = crane.geometry
    exists, up, down = cf.extension_luffs(k, p_r, p_z, ext)
    if not exists:
        rho = math.hypot(p_r, p_z)
        return (f"the tip is {rho:.4g} m from the inner-boom pivot but with D = {ext:.4g} m it can only be "
                f"{abs(crane.l3 - ext):.4g} to {crane.l3 + ext:.4g} m from it")
    found = []
    for name, t2 in (("up", up), ("down", down)):
        if knuckle is not None and name != knuckle:
            continue
        t3, _ = cf.aim(k, p_r, p_z, t2, math.cos(t2), math.sin(t2))
        found.append(f"{name} knuckle: {violations(crane, t2, t3, None) or 'blocked at a limit by rounding'}")
    return ", ".join(found)


def violations(crane: Crane, t2: float | None, t3: float, ext: float | None) -> str:
    """The limits a luff ``t2``, fold ``t3`` [rad] and total extension ``ext`` [m] would break, as a clause."""
    lower, upper, names = crane.limits.lower, crane.limits.upper, crane.joint_names
    d_min, d_max = crane.extension_range
    out = []
    for j, value in ((1, t2), (2, t3)):
        if value is None:
            continue
        lo, hi = float(lower[j]), float(upper[j])
        if value < lo - EPS_RAD or value > hi + EPS_RAD:
            side, bound = ("below its lower", lo) if value < lo else ("above its upper", hi)
            out.append(f"joint {names[j]} would be {math.degrees(value):.4g} deg, {side} limit "
                       f"{math.degrees(bound):.4g} deg")
    if ext is not None and not (d_min - EPS_M <= ext <= d_max + EPS_M):
        out.append(f"the total extension would be {ext:.4g} m, outside the telescopes' range "
                   f"[{d_min:.4g}, {d_max:.4g}] m")
    return " and ".join(out)


def verdict_reason(crane: Crane, verdict: int, q: FloatArray, error: float, tol: float, method: str) -> str:
    """The sentence of a re-check verdict of :func:`robocrane.kinematics.closed_form.recheck`; empty for a success."""
    if verdict & cf.NOT_FINITE:
        return f"backend {method} returned an invalid configuration"
    parts = []
    if verdict & cf.OUT_OF_LIMITS:
        parts.append(f"backend {method} returned joints outside the limits: "
                     + "; ".join(crane.limits.violations(q, tol=cf.LIMIT_TOL)))
    if verdict & cf.OUT_OF_WINDOW:
        window = crane.outer_boom_window
        assert window is not None  # OUT_OF_WINDOW comes only from a crane with a window
        phi = float(q[1] + q[2])
        parts.append(f"backend {method} returned the outer boom at {math.degrees(phi):.6g} deg from the vertical "
                     f"(theta2 + theta3), outside the crane's outer-boom window [{math.degrees(window[0]):.6g}, "
                     f"{math.degrees(window[1]):.6g}] deg; the numeric backends do not know the window, use "
                     f"method 'closed-form'")
    if not parts and not error <= tol:
        parts.append(f"the boom tip ends {error:.3g} m from the target (tolerance {tol:g} m)")
    return " ".join(parts)
