"""The lifting step for N environments at once, as numpy arrays (no Python loop over environments).

:class:`LiftBatch` is the engine under :class:`~robocrane.env.vector_env.CraneLiftVectorEnv`, the pool
builder and the planner check. :class:`LiftDynamics` holds the settings shared with the single
environment, whose plain-Python step (:mod:`robocrane.env.crane_env`) computes the same numbers.

One step, for every environment: clip the action to [-1, 1], move the hook by ``action * step_size``
[m per axis]; a hook outside the site's working box or a boom tip the crane's IK cannot reach from the
current configuration within the joint limits is a working-space exit (DR6) and the hook stays where it
was; otherwise the crane moves, and the container's clearance (lidar) and the boom check decide a
collision (DR5); a hook within ``goal_tolerance`` of the target without collision is a success (DR4);
``max_steps`` steps without an end truncate the episode (DR7).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from robocrane.env.geometry import BoolArray, FloatArray
from robocrane.env.rewards import RewardParams, step_reward_batch
from robocrane.env.scenarios import ScenarioSet
from robocrane.env.world import LiftWorld
from robocrane.errors import InvalidInputError

__all__ = ["LiftDynamics", "LiftBatch", "OBS_SIZE"]

#: Length of the observation: the paper's 14 states.
OBS_SIZE = 14


@dataclass(frozen=True)
class LiftDynamics:
    """Settings of the step shared by the single and the vectorized environment.

    Attributes:
        step_size: Hook displacement for an action of 1, per axis [m] (the paper's policy moved about
            0.75 m per axis per step with actions below 1).
        max_steps: Step limit of an episode (DR7 and truncation).
        goal_tolerance: Hook-target distance that counts as reaching the target [m].
        rewards: The reward magnitudes of Table 3.
    """

    step_size: float = 1.0
    max_steps: int = 200
    goal_tolerance: float = 0.5
    rewards: RewardParams = field(default_factory=RewardParams)

    def __post_init__(self) -> None:
        for name in ("step_size", "goal_tolerance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InvalidInputError(f"{name} must be a positive number of metres, got {value!r}")
            object.__setattr__(self, name, float(value))
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, (int, np.integer)) \
                or self.max_steps < 1:
            raise InvalidInputError(f"max_steps must be a positive integer, got {self.max_steps!r}")
        object.__setattr__(self, "max_steps", int(self.max_steps))
        if not isinstance(self.rewards, RewardParams):
            raise InvalidInputError(f"rewards must be a RewardParams, got {self.rewards!r}")


@dataclass
class StepResult:
    """What one batched step produced (arrays of shape ``(N,)``)."""

    reward: FloatArray
    terminated: BoolArray
    truncated: BoolArray
    success: BoolArray
    collision: BoolArray
    exit: BoolArray


class LiftBatch:
    """The state of N lifting episodes and their step.

    Args:
        world: Site, crane and load.
        dynamics: Step settings.
        n: Number of environments.
    """

    def __init__(self, world: LiftWorld, dynamics: LiftDynamics, n: int) -> None:
        self.world = world
        self.dyn = dynamics
        self.n = n
        m = world.static_lo.shape[1]
        self._m_static = m
        self.setup_row = np.zeros(n, dtype=np.intp)
        self.hook = np.zeros((n, 3))
        self.start = np.zeros((n, 3))
        self.target = np.zeros((n, 3))
        self.v_tdm = np.zeros((n, 3))
        self.d0 = np.ones(n)
        self.d = np.ones(n)
        self.q = np.zeros((n, 7))
        self.steps = np.zeros(n, dtype=np.int64)
        self.clear = np.zeros(n)
        self.box_lo = np.zeros((n, m + 2, 3))
        self.box_hi = np.zeros((n, m + 2, 3))
        self._inv_scale = 1.0 / world.site.obs_scale
        self._center = world.site.obs_center

    def load(self, rows: np.ndarray, scenarios: ScenarioSet) -> None:
        """Start new episodes in environments ``rows`` from ``scenarios`` (one per row)."""
        w = self.world
        k = scenarios.setup_row
        self.setup_row[rows] = k
        self.hook[rows] = scenarios.start
        self.start[rows] = scenarios.start
        self.target[rows] = scenarios.target
        diff = scenarios.target - scenarios.start
        d0 = np.sqrt(np.einsum("nk,nk->n", diff, diff))
        self.d0[rows] = d0
        self.d[rows] = d0
        self.v_tdm[rows] = diff / np.where(d0 > 0.0, d0, 1.0)[:, None]
        self.q[rows] = scenarios.q_start
        self.steps[rows] = 0
        m = self._m_static
        self.box_lo[rows, :m] = w.static_lo[k]
        self.box_hi[rows, :m] = w.static_hi[k]
        self.box_lo[rows, m:] = scenarios.others - w.size
        self.box_hi[rows, m:] = scenarios.others + w.size
        self.clear[rows] = w.clearance_batch(self.box_lo[rows], self.box_hi[rows], self.hook[rows])

    def step(self, actions: FloatArray) -> StepResult:
        """Advance every environment by one action, ``(N, 3)``."""
        w, dyn = self.world, self.dyn
        move = np.clip(actions, -1.0, 1.0) * dyn.step_size
        new = self.hook + move
        self.steps += 1
        inside = w.in_workspace_batch(new)
        q_new, ok = w.kin.solve_batch(w.tips_in_crane(self.setup_row, new), self.q)
        moved = inside & ok
        exit_ = ~moved
        self.hook = np.where(moved[:, None], new, self.hook)
        self.q = np.where(moved[:, None], q_new, self.q)
        self.clear = w.clearance_batch(self.box_lo, self.box_hi, self.hook)
        collision = moved & ((self.clear <= 0.0) | w.boom_hit_batch(self.setup_row, self.q, self.hook))
        d_prev = self.d
        diff = self.target - self.hook
        self.d = np.sqrt(np.einsum("nk,nk->n", diff, diff))
        success = moved & ~collision & (self.d <= dyn.goal_tolerance)
        terminated = exit_ | collision | success
        truncated = ~terminated & (self.steps >= dyn.max_steps)
        cosine = np.einsum("nk,nk->n", diff, self.v_tdm) / np.where(self.d > 0.0, self.d, np.inf)
        reward = step_reward_batch(dyn.rewards, d_prev, self.d, cosine, success, collision, exit_, truncated)
        return StepResult(reward, terminated, truncated, success, collision, exit_)

    def observations(self) -> np.ndarray:
        """The 14 states of every environment, ``(N, 14)`` float32 (order in :mod:`robocrane.env.crane_env`)."""
        out = np.empty((self.n, OBS_SIZE))
        out[:, 0:3] = (self.hook - self._center) * self._inv_scale
        out[:, 3:6] = (self.target - self._center) * self._inv_scale
        diff = self.target - self.hook
        out[:, 6:9] = diff / np.where(self.d > 0.0, self.d, np.inf)[:, None]
        out[:, 9:12] = self.v_tdm
        out[:, 12] = self.d / self.d0
        out[:, 13] = np.minimum(self.clear, self.world.lidar_range) / self.world.lidar_range
        return out.astype(np.float32)
