"""The reward of Table 3: three continuous terms (CR1-CR3) and four discrete ones (DR4-DR7).

Every step pays ``CR1 + CR2 + CR3`` and, on the step where the event happens, the discrete reward of
that event. CR2 has two readings (:attr:`RewardParams.cr2`):

- ``"progress"`` (default): ``p2 * (d_prev - d)``, the metres the hook came closer to the target in
  this step. It sums to ``p2 * (d_start - d_end)`` over an episode whatever the path, a potential-based
  shaping term (Ng, Harada and Russell 1999) that cannot be farmed and leaves the optimal policy alone.
  (The other progress formula, the move projected on the old direction to the target, is not used:
  stepping across the target scores a full step of progress while the distance stays the same.)
- ``"cosine"``: ``p2 * v_cdm . v_tdm``, the literal table entry: the cosine between the current
  direction to the target (state 3) and the initial one (state 4). It pays ``p2`` for every step spent
  anywhere on the initial line short of the target, so a policy can farm it by hovering or oscillating
  across the target instead of arriving; offered for comparison with the paper.
- ``"around"``: ``p2 * (g_prev - g)``, the progress in the distance ``g`` *around the slew axis*
  (:func:`around_distance`): the shortest way from hook to target that keeps out of the vertical cylinder of
  ``around_radius`` about the setup's slew axis, where the hanging container meets the column and the inner
  boom. Potential-based like ``"progress"`` (it sums to ``p2 * (g_start - g_end)``), so it leaves the best
  policy alone; it pays for going round the axis where the straight distance pays for heading at it
  (docs/rl.md, "Going round the slew axis"). It equals ``"progress"`` wherever the straight line misses
  the cylinder; a step into the cylinder costs, a step out of it pays.

With ``p1 <= |p3|`` (the default) ``CR1 + CR3 <= 0`` on every step, so waiting never pays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from robocrane.errors import InvalidInputError

__all__ = ["AROUND_RADIUS_M", "CR2_AROUND", "CR2_COSINE", "CR2_MODES", "CR2_PROGRESS", "INSIDE_COST", "RewardParams",
           "around_distance", "step_reward"]

#: The readings of CR2, in the order of their codes in the step's settings (``DYNAMICS.cr2``).
CR2_MODES = ("progress", "cosine", "around")
#: Their codes (``DYNAMICS.cr2``).
CR2_PROGRESS, CR2_COSINE, CR2_AROUND = (CR2_MODES.index(mode) for mode in ("progress", "cosine", "around"))

#: Default radius of the cylinder about the slew axis that ``cr2="around"`` goes round [m]: the case sites'
#: container (6 m x 2.5 m, yaw held along the site axes) reaches 3.25 m from the hook in plan, the booms are
#: 0.3 m wide each side, and the load-aware IK keeps 0.5 m between booms and load
#: (:data:`robocrane.env.world.BOOM_MARGIN_M`): 3.25 + 0.3 + 0.5 = 4.05 m.
AROUND_RADIUS_M = 4.05

#: What ``cr2="around"`` adds per metre a hook is inside the cylinder: more than pi, because crossing the axis
#: saves at most half the circle (pi r) while reaching the axis costs INSIDE_COST r.
INSIDE_COST = 4.0


@dataclass(frozen=True)
class RewardParams:
    """The magnitudes p1..p7 of Table 3 and the reading of CR2.

    The defaults trained well in the lifting-task prototype (docs/env.md); the signs are those of Table 3.

    Attributes:
        p1: CR1, proximity: ``p1 * exp(-d / 10 m)`` per step, ``p1 > 0``; d is the hook-target distance [m].
        p2: CR2, direction, ``p2 > 0``: per metre of progress, or per unit of cosine (see ``cr2``).
        p3: CR3, time: paid every step, ``p3 < 0``.
        p4: DR4, reaching the target (within the goal tolerance), ``p4 > 0``.
        p5: DR5, a collision of the container, ``p5 < 0``.
        p6: DR6, a move out of the working space (the crane cannot make it, or it leaves the site), ``p6 < 0``.
        p7: DR7, reaching the step limit without arriving, ``p7 < 0``.
        cr2: ``"progress"`` (default), ``"cosine"`` (the literal reading) or ``"around"`` (the progress
            around the slew axis).
        around_radius: Radius of the cylinder about the slew axis that ``"around"`` goes round [m].
    """

    p1: float = 0.1
    p2: float = 0.1
    p3: float = -0.1
    p4: float = 10.0
    p5: float = -10.0
    p6: float = -10.0
    p7: float = -5.0
    cr2: str = "progress"
    around_radius: float = AROUND_RADIUS_M

    def __post_init__(self) -> None:
        for name in ("p1", "p2", "p3", "p4", "p5", "p6", "p7"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise InvalidInputError(f"RewardParams.{name} must be a finite number, got {value!r}")
            object.__setattr__(self, name, float(value))
        signs = {"p1": 1, "p2": 1, "p3": -1, "p4": 1, "p5": -1, "p6": -1, "p7": -1}
        for name, sign in signs.items():
            if getattr(self, name) * sign <= 0:
                word = "positive" if sign > 0 else "negative"
                raise InvalidInputError(f"RewardParams.{name} must be {word} (Table 3), got {getattr(self, name)}")
        if self.cr2 not in CR2_MODES:
            raise InvalidInputError(f"RewardParams.cr2 must be one of {', '.join(CR2_MODES)}, got {self.cr2!r}")
        radius = self.around_radius
        if isinstance(radius, bool) or not isinstance(radius, (int, float)) or not math.isfinite(radius) \
                or radius < 0:
            raise InvalidInputError(f"RewardParams.around_radius must be a non-negative number of metres, "
                                    f"got {radius!r}")
        object.__setattr__(self, "around_radius", float(radius))


@njit(cache=True)
def around_distance(hx, hy, hz, tx, ty, tz, ax, ay, radius):
    """The hook-target distance around the slew axis [m]: the shortest way that stays out of the vertical
    cylinder of ``radius`` about the axis ``(ax, ay)`` in plan, combined with the height difference.

    In plan the way is the straight line when it misses the circle, else the two tangents and the arc between
    them. A hook inside the cylinder starts from its radial projection onto the circle and adds
    :data:`INSIDE_COST` per metre it is inside, so a step towards the axis costs and a step out pays, and a way
    through the axis never pays more than the way round. A target inside the cylinder (none of the sites'
    is) shrinks the circle to its distance from the axis. Returns ``sqrt(plan**2 + (tz - hz)**2) + inside``,
    the straight distance when nothing is in the way.
    """
    px, py, qx, qy = hx - ax, hy - ay, tx - ax, ty - ay
    rp, rq = math.hypot(px, py), math.hypot(qx, qy)
    r = min(radius, rq)
    inside = 0.0
    if rp < r:  # from the hook's radial projection onto the circle (any point of it from the axis itself)
        inside = INSIDE_COST * (r - rp)
        if rp > 0.0:
            px, py = px * r / rp, py * r / rp
        else:
            px, py = r, 0.0
        rp = r
    plan = math.hypot(qx - px, qy - py)
    if r > 0.0:
        cross, dot = px * qy - py * qx, px * qx + py * qy
        sweep = math.atan2(abs(cross), dot) - math.acos(min(r / rp, 1.0)) - math.acos(min(r / rq, 1.0))
        if sweep > 0.0:  # the straight line enters the circle
            plan = math.sqrt(max(rp * rp - r * r, 0.0)) + math.sqrt(max(rq * rq - r * r, 0.0)) + r * sweep
    return math.sqrt(plan * plan + (tz - hz) * (tz - hz)) + inside


@njit(cache=True)
def step_reward(dyn, d_prev, d, measure, success, collision, exit_, truncated):
    """The reward of one step.

    Args:
        dyn: The step's settings (a :data:`robocrane.env.step.DYNAMICS` record: ``p1`` .. ``p7``, ``cr2``).
        d_prev: Hook-target distance before the step [m].
        d: Hook-target distance after the step [m].
        measure: CR2's measure of the step (unused by ``"progress"``): ``v_cdm . v_tdm`` after it for
            ``"cosine"``, the progress ``g_prev - g`` around the slew axis [m] for ``"around"``.
        success: DR4 fires.
        collision: DR5 fires.
        exit_: DR6 fires.
        truncated: DR7 fires.
    """
    cr2 = dyn.p2 * (d_prev - d) if dyn.cr2 == CR2_PROGRESS else dyn.p2 * measure
    reward = dyn.p1 * math.exp(-d / 10.0) + cr2 + dyn.p3
    if success:
        reward += dyn.p4
    if collision:
        reward += dyn.p5
    if exit_:
        reward += dyn.p6
    if truncated:
        reward += dyn.p7
    return reward
