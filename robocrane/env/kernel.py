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
from robocrane.env.load_ik import move_batch
from robocrane.env.rewards import RewardParams, step_reward_batch
from robocrane.env.scenarios import ScenarioSet
from robocrane.env.world import MIN_START_DISTANCE, LiftWorld
from robocrane.errors import InvalidInputError

__all__ = ["LiftDynamics", "LiftBatch", "Layout", "pack", "OBS_SIZE", "MIN_START_DISTANCE"]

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

    The state is one ``(W, N)`` float array, axis-major: each field of :class:`Layout` is a block of
    rows with one column per environment, so that every numpy call of the step runs over contiguous
    rows of N values (at 64-256 environments a call costs mostly its fixed overhead, and strided
    ``(N, 3)`` views cost about twice as much). Starting episodes is one column copy from a packed pool
    (:func:`pack`). The attributes ``hook``, ``target``, ``q``, ... are ``(N, k)`` views of it.

    Args:
        world: Site, crane and load.
        dynamics: Step settings.
        n: Number of environments.
    """

    def __init__(self, world: LiftWorld, dynamics: LiftDynamics, n: int) -> None:
        self.world = world
        self.dyn = dynamics
        self.n = n
        self.layout = Layout(world.static_lo.shape[2] + 2)
        lay = self.layout
        self.state_t = np.zeros((lay.width, n))
        st = self.state_t
        self.setup_row = np.zeros(n, dtype=np.intp)
        self._hook_t, self._target_t, self._v_tdm_t = st[lay.hook], st[lay.target], st[lay.v_tdm]
        self._q_t, self._base_t = st[lay.q], st[lay.base]
        self.d0, self.d, self.clear = st[lay.d0], st[lay.d], st[lay.clear]
        self.hook, self.target, self.v_tdm = self._hook_t.T, self._target_t.T, self._v_tdm_t.T
        self.q, self.base = self._q_t.T, self._base_t.T
        self._bx, self._by = st[lay.base.start], st[lay.base.start + 1]
        self._cos, self._sin = st[lay.cos_h], st[lay.sin_h]
        # the grown boxes axis-major, (3, boxes, N): views of the state, as the clearance takes them
        self._box_lo_t = st[lay.box_lo].reshape(3, lay.boxes, n)
        self._box_hi_t = st[lay.box_hi].reshape(3, lay.boxes, n)
        self.steps = np.zeros(n, dtype=np.int64)
        self._inv_scale = (1.0 / world.site.obs_scale)[:, None]
        self._center = world.site.obs_center[:, None]
        self._obs_t = np.empty((OBS_SIZE, n))
        self._ws_lo = world.site.workspace_lo[:, None]
        self._ws_hi = world.site.workspace_hi[:, None]
        self._tips_t = np.empty((3, n))
        self._new_t = np.empty((3, n))
        self._diff_t = np.empty((3, n))

    def load(self, rows: np.ndarray, packed: FloatArray) -> None:
        """Start new episodes in environments ``rows`` from packed scenarios (:func:`pack`), one per row."""
        self.state_t[:, rows] = packed.T
        self.setup_row[rows] = packed[:, self.layout.setup]  # (whole numbers: the cast is exact)
        self.steps[rows] = 0

    def step(self, actions: FloatArray) -> StepResult:
        """Advance every environment by one action, ``(N, 3)``."""
        w, dyn = self.world, self.dyn
        new = self._new_t
        np.maximum(actions.T, -1.0, out=new)
        np.minimum(new, 1.0, out=new)
        new *= dyn.step_size
        new += self._hook_t
        self.steps += 1
        inside = new >= self._ws_lo
        inside &= new <= self._ws_hi
        moved = inside[0] & inside[1]
        moved &= inside[2]
        q_new, ok, boom_dist = self.move(new)
        moved &= ok
        exit_ = ~moved
        np.copyto(self._hook_t, new, where=moved)
        np.copyto(self._q_t, q_new.T, where=moved)
        clear = w.clearance_axis_major(self._box_lo_t, self._box_hi_t, self.hook)
        np.minimum(clear, boom_dist, out=clear)
        np.copyto(self.clear, clear, where=moved)  # a refused move leaves hook, crane and clearance as they were
        collision = self.clear <= 0.0
        collision &= moved
        d_prev = self.d.copy()
        diff = np.subtract(self._target_t, self._hook_t, out=self._diff_t)
        sq = diff * diff
        d = self.d
        np.add(sq[0], sq[1], out=d)  # x, y, z in the scalar step's order
        d += sq[2]
        np.sqrt(d, out=d)
        success = d <= dyn.goal_tolerance
        success &= moved
        success &= ~collision
        terminated = exit_ | collision
        terminated |= success
        truncated = self.steps >= dyn.max_steps
        truncated &= ~terminated
        if dyn.rewards.cr2 == "cosine":
            dot = diff * self._v_tdm_t
            cosine = dot[0] + dot[1]
            cosine += dot[2]
            cosine /= np.where(d > 0.0, d, np.inf)
        else:
            cosine = d_prev  # unused by the progress reading
        reward = step_reward_batch(dyn.rewards, d_prev, d, cosine, success, collision, exit_, truncated)
        return StepResult(reward, terminated, truncated, success, collision, exit_)

    def move(self, hook_t: FloatArray) -> tuple[FloatArray, BoolArray, FloatArray]:
        """The crane's move to the hooks ``(3, N)``: :func:`robocrane.env.load_ik.move_batch` from the current
        configurations; ``(N, 7)`` joints, ``(N,)`` success and the booms' distance to the load ``(N,)`` [m]."""
        return move_batch(self.world, self.setup_row, hook_t.T, self._tips(hook_t).T, self.q, self.base)

    def _tips(self, hook_t: FloatArray) -> FloatArray:
        """:meth:`LiftWorld.tips_in_crane` of hooks ``(3, N)`` with each environment's pose read from the state."""
        dx = hook_t[0] - self._bx
        dy = hook_t[1] - self._by
        out = self._tips_t
        np.multiply(self._cos, dx, out=out[0])
        out[0] += self._sin * dy
        np.multiply(self._cos, dy, out=out[1])
        out[1] -= self._sin * dx
        np.add(hook_t[2], self.world.rope_length, out=out[2])
        return out

    def observations(self) -> np.ndarray:
        """The 14 states of every environment, ``(N, 14)`` float32 (order in :mod:`robocrane.env.crane_env`)."""
        out = self._obs_t
        hook, target = self._hook_t, self._target_t
        np.subtract(hook, self._center, out=out[0:3])
        out[0:3] *= self._inv_scale
        np.subtract(target, self._center, out=out[3:6])
        out[3:6] *= self._inv_scale
        np.subtract(target, hook, out=out[6:9])
        out[6:9] /= np.where(self.d > 0.0, self.d, np.inf)
        out[9:12] = self._v_tdm_t
        np.divide(self.d, self.d0, out=out[12])
        np.minimum(self.clear, self.world.lidar_range, out=out[13])
        out[13] /= self.world.lidar_range
        return np.ascontiguousarray(out.T, dtype=np.float32)


class Layout:
    """Column blocks of :attr:`LiftBatch.state` and of packed scenarios, for ``boxes`` grown boxes per row.

    The boxes are stored axis-major: all lower x, then y, then z (``(3, boxes)`` per row).
    """

    def __init__(self, boxes: int) -> None:
        self.boxes = boxes
        self.setup = 0
        self.hook = slice(1, 4)
        self.target = slice(4, 7)
        self.v_tdm = slice(7, 10)
        self.d0 = 10
        self.d = 11
        self.clear = 12
        self.q = slice(13, 20)
        self.base = slice(20, 22)  # the setup's slew axis (x, y) [m]
        self.cos_h = 22  # cosine and sine of its heading
        self.sin_h = 23
        self.box_lo = slice(24, 24 + 3 * boxes)
        self.box_hi = slice(24 + 3 * boxes, 24 + 6 * boxes)
        self.width = 24 + 6 * boxes


def pack(world: LiftWorld, scenarios: ScenarioSet) -> FloatArray:
    """Scenarios as rows of :attr:`LiftBatch.state` at their start, ``(K, W)``.

    Raises:
        InvalidInputError: If a scenario starts closer than 1 m to its target.
    """
    n = len(scenarios)
    lay = Layout(world.static_lo.shape[2] + 2)
    out = np.zeros((n, lay.width))
    k = scenarios.setup_row
    out[:, lay.setup] = k
    out[:, lay.hook] = scenarios.start
    out[:, lay.target] = scenarios.target
    diff = scenarios.target - scenarios.start
    d0 = np.sqrt(np.einsum("nk,nk->n", diff, diff))
    if n and d0.min() < MIN_START_DISTANCE:
        raise InvalidInputError(f"a scenario starts {d0.min():.3g} m from its target; at least "
                                f"{MIN_START_DISTANCE} m are needed")
    out[:, lay.d0] = d0
    out[:, lay.d] = d0
    out[:, lay.v_tdm] = diff / d0[:, None]
    out[:, lay.q] = scenarios.q_start
    out[:, lay.base] = world.base_xy[k]
    out[:, lay.cos_h] = world.cos_h[k]
    out[:, lay.sin_h] = world.sin_h[k]
    m = world.static_lo.shape[2]
    box_lo = out[:, lay.box_lo].reshape(n, 3, lay.boxes)
    box_hi = out[:, lay.box_hi].reshape(n, 3, lay.boxes)
    box_lo[:, :, :m] = world.static_lo[k]
    box_hi[:, :, :m] = world.static_hi[k]
    box_lo[:, :, m:], box_hi[:, :, m:] = world.grown_others(scenarios.others, world.size)
    clear = world.clearance_batch(box_lo, box_hi, scenarios.start)
    out[:, lay.clear] = np.minimum(clear, world.boom_distance_batch(k, scenarios.q_start, scenarios.start))
    return out
