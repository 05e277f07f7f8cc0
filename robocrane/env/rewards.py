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

With ``p1 <= |p3|`` (the default) ``CR1 + CR3 <= 0`` on every step, so waiting never pays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numba import njit

from robocrane.errors import InvalidInputError

__all__ = ["RewardParams", "step_reward"]

_CR2_MODES = ("progress", "cosine")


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
        cr2: ``"progress"`` (default) or ``"cosine"`` (the literal reading).
    """

    p1: float = 0.1
    p2: float = 0.1
    p3: float = -0.1
    p4: float = 10.0
    p5: float = -10.0
    p6: float = -10.0
    p7: float = -5.0
    cr2: str = "progress"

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
        if self.cr2 not in _CR2_MODES:
            raise InvalidInputError(f"RewardParams.cr2 must be 'progress' or 'cosine', got {self.cr2!r}")


@njit(cache=True)
def step_reward(dyn, d_prev, d, cosine, success, collision, exit_, truncated):
    """The reward of one step.

    Args:
        dyn: The step's settings (a :data:`robocrane.env.step.DYNAMICS` record: ``p1`` .. ``p7``, ``cosine``).
        d_prev: Hook-target distance before the step [m].
        d: Hook-target distance after the step [m].
        cosine: ``v_cdm . v_tdm`` after the step (used by the ``"cosine"`` reading of CR2).
        success: DR4 fires.
        collision: DR5 fires.
        exit_: DR6 fires.
        truncated: DR7 fires.
    """
    cr2 = dyn.p2 * cosine if dyn.cosine else dyn.p2 * (d_prev - d)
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
