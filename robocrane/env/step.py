"""The lifting step: one compiled kernel over N environments, the engine of the single and the vector env.

The state of N episodes is one numpy record array (dtype :data:`STATE`, one row per environment): setup row,
step count, hook, target, the initial direction to the target, the start and current distance to it, the
clearance, the joints, and the other two containers as boxes grown by the carried one's half size. A scenario
pool is an array of the same records at their start (:func:`pack`), so starting an episode is one row copy.

:func:`step` advances every row by one action, for every environment: clip the action to [-1, 1], move the
hook by ``action * step_size`` [m per axis]; a hook outside the site's working box, a boom tip the crane's
IK cannot reach within the joint limits, or one it can reach only by moving some joint more than its
velocity limit times ``step_time`` (the joints' reach per step) is a working-space exit (DR6) and the hook
stays where it was; otherwise the crane moves from its configuration to the IK's
(:func:`robocrane.env.load_ik.move`) along the straight joint-space line, and the swept check of that motion
(:func:`robocrane.env.sweep.sweep`) decides: the container's clearance or the booms' distance reaching 0
anywhere on the way is a collision (DR5, the crane stops at the contact), the hook's radius passing the load
chart's radius for the load is a move the crane cannot make (DR6, refused); a hook within ``goal_tolerance``
of the target without collision is a success (DR4); ``max_steps`` steps without an end truncate the
episode (DR7). Given a pool, rows that ended on the previous step are reset instead (gymnasium's next-step
autoreset): the row draws its scenario from its block of uniform draws, its action is ignored, its reward is 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from robocrane.env.distances import FloatArray
from robocrane.env.load_ik import move
from robocrane.env.rewards import (
    CR2_AROUND,
    CR2_COSINE,
    CR2_MODES,
    RewardParams,
    around_distance,
    step_reward,
)
from robocrane.env.scenarios import ScenarioSet
from robocrane.env.sweep import COLLISION, OVERLOAD, gaps_many, hook_of, sweep
from robocrane.env.world import MAX_GRID, MIN_START_DISTANCE, LiftWorld, records
from robocrane.errors import InvalidInputError
from robocrane.kinematics.closed_form import unpack

__all__ = ["DRAW_BLOCK", "DYNAMICS", "OBS_SIZE", "OUTCOME", "OUTCOME_COLUMN", "SCRATCH", "STATE", "STEP_TIME_S",
           "LiftBatch", "LiftDynamics", "observe", "pack", "step"]

#: Length of the paper's observation (its 14 states); ``world.obs_size`` is the observation's length.
OBS_SIZE = 14

#: Uniform draws per environment and refill (the vector env's scenario draws, taken in blocks).
DRAW_BLOCK = 64

#: The default duration of one step [s] (docs/env.md, "One step"): at the COPMA 510's joint speeds, 96 % of
#: the scripted planner's steps of 1 m per axis fit in it; the telescopes, 0.25 m/s each and extended one
#: after the other, set it.
STEP_TIME_S = 4.0

STATE = np.dtype([
    ("setup", np.int64), ("steps", np.int64), ("draw", np.int64), ("done", np.bool_),
    ("hook", np.float64, 3), ("target", np.float64, 3), ("v_tdm", np.float64, 3), ("d0", np.float64),
    ("d", np.float64), ("clear", np.float64), ("gaps", np.float64, 3), ("q", np.float64, 7),
    ("others_lo", np.float64, (2, 3)), ("others_hi", np.float64, (2, 3)),
], align=True)

#: What one step reports per environment, all float64 (one flat row, cheap to read from Python): the reward,
#: the events (1.0 when it happened, else 0.0), the clearance and hook-target distance after the step [m], the
#: hook [m] and the joints.
OUTCOME = np.dtype([("reward", np.float64), ("terminated", np.float64), ("truncated", np.float64),
                    ("success", np.float64), ("collision", np.float64), ("exit", np.float64),
                    ("clear", np.float64), ("distance", np.float64), ("hook", np.float64, 3),
                    ("q", np.float64, 7)], align=True)

#: The column of each field of an outcome record viewed as a row of floats (every field is float64; an array
#: field's first element): how the environments read a step's outcome in one pass.
OUTCOME_COLUMN = {name: int(spec[1]) // 8 for name, spec in (OUTCOME.fields or {}).items()}

#: The step's work arrays, the fields of one record: a record's array fields carry no reference count, so the
#: per-row code that takes them (``_step_one``, ``load_ik.move``, ``sweep.sweep``) makes no atomic operation
#: for them, where separate arrays cost two per call each (docs/benchmarks.md, "Issue 13: reference counts in
#: the step").
SCRATCH = np.dtype([("q_new", np.float64, 7), ("q_at", np.float64, 7), ("reach", np.float64, 7),
                    ("gaps", np.float64, 3), ("work", np.float64, 7 + MAX_GRID)], align=True)

DYNAMICS = np.dtype([("step_size", np.float64), ("step_time", np.float64), ("max_steps", np.int64),
                     ("goal_tolerance", np.float64),
                     ("p1", np.float64), ("p2", np.float64), ("p3", np.float64), ("p4", np.float64),
                     ("p5", np.float64), ("p6", np.float64), ("p7", np.float64), ("cr2", np.int64),
                     ("around_radius", np.float64)], align=True)


@dataclass(frozen=True)
class LiftDynamics:
    """Settings of the step shared by the single and the vectorized environment.

    Attributes:
        step_size: Hook displacement for an action of 1, per axis [m] (the paper's policy moved about
            0.75 m per axis per step with actions below 1).
        step_time: Duration of one step [s]: each joint moves at most its velocity limit times this per
            step (docs/env.md, "One step").
        max_steps: Step limit of an episode (DR7 and truncation).
        goal_tolerance: Hook-target distance that counts as reaching the target [m].
        rewards: The reward magnitudes of Table 3.
    """

    step_size: float = 1.0
    step_time: float = STEP_TIME_S
    max_steps: int = 200
    goal_tolerance: float = 0.5
    rewards: RewardParams = field(default_factory=RewardParams)

    def __post_init__(self) -> None:
        for name, unit in (("step_size", "metres"), ("step_time", "seconds"), ("goal_tolerance", "metres")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                    or value <= 0:
                raise InvalidInputError(f"{name} must be a positive number of {unit}, got {value!r}")
            object.__setattr__(self, name, float(value))
        if isinstance(self.max_steps, bool) or not isinstance(self.max_steps, (int, np.integer)) \
                or self.max_steps < 1:
            raise InvalidInputError(f"max_steps must be a positive integer, got {self.max_steps!r}")
        object.__setattr__(self, "max_steps", int(self.max_steps))
        if not isinstance(self.rewards, RewardParams):
            raise InvalidInputError(f"rewards must be a RewardParams, got {self.rewards!r}")

    @property
    def record(self) -> np.ndarray:
        """These settings as a read-only :data:`DYNAMICS` record, shape (1,) (the step kernel's argument)."""
        r = self.rewards
        out = records(DYNAMICS, 1)
        out[0] = (self.step_size, self.step_time, self.max_steps, self.goal_tolerance, r.p1, r.p2, r.p3, r.p4, r.p5,
                  r.p6, r.p7, CR2_MODES.index(r.cr2), r.around_radius)
        out.flags.writeable = False
        return out


def pack(world: LiftWorld, scenarios: ScenarioSet) -> np.ndarray:
    """Scenarios as :data:`STATE` rows at their start, ``(K,)``.

    Raises:
        InvalidInputError: If a scenario starts closer than 1 m to its target.
    """
    n = len(scenarios)
    out = records(STATE, n)
    diff = scenarios.target - scenarios.start
    d0 = np.sqrt(np.einsum("nk,nk->n", diff, diff))
    if n and d0.min() < MIN_START_DISTANCE:
        raise InvalidInputError(f"a scenario starts {d0.min():.3g} m from its target; at least "
                                f"{MIN_START_DISTANCE} m are needed")
    out["setup"] = scenarios.setup_row
    out["hook"], out["target"] = scenarios.start, scenarios.target
    out["v_tdm"] = diff / np.maximum(d0, MIN_START_DISTANCE)[:, None]
    out["d0"], out["d"] = d0, d0
    out["q"] = scenarios.q_start
    out["others_lo"], out["others_hi"] = scenarios.others - world.size, scenarios.others + world.size
    k = np.ascontiguousarray(scenarios.setup_row, dtype=np.int64)
    gaps = gaps_many(world.geometry, world.params, world.setups, k, np.ascontiguousarray(scenarios.q_start),
                     np.ascontiguousarray(out["others_lo"]), np.ascontiguousarray(out["others_hi"]), np.empty((n, 3)))
    out["gaps"] = gaps
    out["clear"] = gaps.min(axis=1)
    return out


@njit(cache=True, inline="always")
def _step_one(k, world, setup, dyn, s, action, o, reach, q_new, q_at, gaps, work):
    """One environment's step: updates the state record ``s``, writes the outcome record ``o``.

    Compiled into :func:`step` (``inline="always"``), whose work arrays are the fields of one
    :data:`SCRATCH` record: so the loop takes and gives back no reference on them for each row, which cost
    atomic operations (docs/benchmarks.md, "Issue 13: reference counts in the step").
    """
    w, p = world[0], dyn[0]
    hx, hy, hz = s.hook[0], s.hook[1], s.hook[2]  # before the step
    nx = hx + min(max(action[0], -1.0), 1.0) * p.step_size
    ny = hy + min(max(action[1], -1.0), 1.0) * p.step_size
    nz = hz + min(max(action[2], -1.0), 1.0) * p.step_size
    s.steps += 1
    moved = (w.ws_lo[0] <= nx <= w.ws_hi[0] and w.ws_lo[1] <= ny <= w.ws_hi[1]
             and w.ws_lo[2] <= nz <= w.ws_hi[2])
    inner = outer = math.inf
    if moved:
        moved, inner, outer = move(k, world, setup, nx, ny, nz, s.q, reach, q_new, work)
    collision = False
    if moved:  # the motion q -> q_new, checked all along (robocrane.env.sweep)
        gaps[:] = s.gaps
        event, _ = sweep(k, world, setup, s.others_lo, s.others_hi, s.q, q_new, (hx, hy, hz),
                         (nx, ny, nz, inner, outer), gaps, q_at)
        if event == OVERLOAD:  # refused: hook, crane and clearances stay as they were
            moved = False
        else:
            if event == COLLISION:  # the crane stops at the contact
                s.hook[0], s.hook[1], s.hook[2] = hook_of(k, world, setup, q_at)
                collision = True
            else:
                s.hook[0], s.hook[1], s.hook[2] = nx, ny, nz
            s.q[:] = q_at
            s.gaps[:] = gaps
            s.clear = min(gaps[0], gaps[1], gaps[2])
    d_prev = s.d
    dx, dy, dz = s.target[0] - s.hook[0], s.target[1] - s.hook[1], s.target[2] - s.hook[2]
    d = math.sqrt(dx * dx + dy * dy + dz * dz)
    s.d = d
    success = moved and not collision and d <= p.goal_tolerance
    terminated = not moved or collision or success
    truncated = not terminated and s.steps >= p.max_steps
    measure = 0.0  # CR2's, by its reading (robocrane.env.rewards): the cosine, or the progress round the axis
    if p.cr2 == CR2_COSINE and d > 0.0:
        measure = (dx * s.v_tdm[0] + dy * s.v_tdm[1] + dz * s.v_tdm[2]) / d
    elif p.cr2 == CR2_AROUND:
        ax, ay, tx, ty, tz = setup.slew_axis[0], setup.slew_axis[1], s.target[0], s.target[1], s.target[2]
        measure = (around_distance(hx, hy, hz, tx, ty, tz, ax, ay, p.around_radius)
                   - around_distance(s.hook[0], s.hook[1], s.hook[2], tx, ty, tz, ax, ay, p.around_radius))
    o.reward = step_reward(dyn[0], d_prev, d, measure, success, collision, not moved, truncated)
    o.terminated = 1.0 if terminated else 0.0
    o.truncated = 1.0 if truncated else 0.0
    o.success = 1.0 if success else 0.0
    o.collision = 1.0 if collision else 0.0
    o.exit = 0.0 if moved else 1.0
    s.done = terminated or truncated


@njit(cache=True)
def _observe_one(world, setup, s, obs):
    """The states of one environment into ``obs`` (order in docs/env.md, "Spaces"): the paper's 14, and with
    ``world.n_obs`` 25 the crane's 11."""
    w = world[0]
    inv_d = 1.0 / s.d if s.d > 0.0 else 0.0
    for a in range(3):
        obs[a] = (s.hook[a] - w.obs_center[a]) * w.obs_inv_scale[a]
        obs[3 + a] = (s.target[a] - w.obs_center[a]) * w.obs_inv_scale[a]
        obs[6 + a] = (s.target[a] - s.hook[a]) * inv_d
        obs[9 + a] = s.v_tdm[a]
    obs[12] = s.d / s.d0
    obs[13] = min(s.clear, w.lidar_range) / w.lidar_range
    if w.n_obs > OBS_SIZE:
        obs[14] = min(s.gaps[1], w.lidar_range) / w.lidar_range  # inner boom to the load
        obs[15] = min(s.gaps[2], w.lidar_range) / w.lidar_range  # outer boom to the load
        obs[16] = min(s.gaps[0], w.lidar_range) / w.lidar_range  # the container to everything else
        obs[17] = 2.0 * (s.q[1] - w.joint_lo[1]) * w.joint_inv_span[1] - 1.0  # luff, -1 to 1 over its range
        obs[18] = 2.0 * (s.q[2] - w.joint_lo[2]) * w.joint_inv_span[2] - 1.0  # fold
        extension = s.q[3] + s.q[4] + s.q[5] + s.q[6]
        obs[19] = 2.0 * (extension - w.ext_lo) * w.ext_inv_span - 1.0  # the telescopes' total extension
        ax, ay = setup.slew_axis[0], setup.slew_axis[1]
        obs[20] = (s.hook[0] - ax) * w.obs_inv_scale[0]  # the hook from the slew axis
        obs[21] = (s.hook[1] - ay) * w.obs_inv_scale[1]
        obs[22] = (s.target[0] - ax) * w.obs_inv_scale[0]  # the target from the slew axis
        obs[23] = (s.target[1] - ay) * w.obs_inv_scale[1]
        obs[24] = math.hypot(s.hook[0] - ax, s.hook[1] - ay) / w.max_radius  # the hook's radius over the chart's


@njit(cache=True)
def observe(world, setups, state, obs):
    """The observations of every row of ``state`` into ``obs`` ``(N, world.n_obs)`` float32."""
    for i in range(state.shape[0]):
        _observe_one(world, setups[state[i].setup], state[i], obs[i])


@njit(cache=True)
def step(g, world, setups, dyn, state, actions, pool, draws, outcome, obs):
    """Advance every row of ``state`` ``(N,)`` by its action ``(N, 3)``; outcomes ``(N,)``, observations
    ``(N, world.n_obs)``.

    With a non-empty ``pool`` (:func:`pack`), a row that ended on the previous step starts the pool row
    ``min(floor(u * K), K - 1)`` instead, ``u`` its next draw of ``draws`` ``(N, DRAW_BLOCK)``.

    Returns:
        The number of rows that used their last draw (the caller refills their blocks), or ``-1 - i`` when
        the action of row ``i`` is not finite (then nothing has changed).
    """
    for i in range(actions.shape[0]):
        if not (math.isfinite(actions[i, 0]) and math.isfinite(actions[i, 1]) and math.isfinite(actions[i, 2])):
            return -1 - i
    k = unpack(g)
    scratch = np.empty(1, dtype=SCRATCH)[0]  # its fields by name: the record is a plain numpy one uncompiled
    q_new, q_at, reach, gaps, work = (scratch["q_new"], scratch["q_at"], scratch["reach"], scratch["gaps"],
                                      scratch["work"])
    for j in range(7):
        reach[j] = world[0].velocity[j] * dyn[0].step_time
    spent = 0
    size = pool.shape[0]
    for i in range(state.shape[0]):
        s, o = state[i], outcome[i]
        if size > 0 and s.done:
            at = s.draw
            state[i] = pool[min(int(draws[i, at] * size), size - 1)]
            s.draw = at + 1
            spent += s.draw >= DRAW_BLOCK
            o.reward = o.terminated = o.truncated = o.success = o.collision = o.exit = 0.0
        else:
            _step_one(k, world, setups[s.setup], dyn, s, actions[i], o, reach, q_new, q_at, gaps, work)
        o.clear, o.distance = s.clear, s.d
        o.hook[:] = s.hook
        o.q[:] = s.q
        _observe_one(world, setups[s.setup], s, obs[i])
    return spent


class LiftBatch:
    """The state of N lifting episodes and its step, without autoreset (the pool builder's and planner's engine).

    Args:
        world: Site, crane and load.
        dynamics: Step settings.
        n: Number of environments.
    """

    def __init__(self, world: LiftWorld, dynamics: LiftDynamics, n: int) -> None:
        self.world = world
        self.dynamics = dynamics
        self._dyn = dynamics.record
        self.state = records(STATE, n)
        self.outcome = records(OUTCOME, n)
        self.obs = np.zeros((n, world.obs_size), dtype=np.float32)
        self._no_pool = records(STATE, 0)
        self._no_draws = np.zeros((n, 1))

    def load(self, rows: np.ndarray, packed: np.ndarray) -> None:
        """Start new episodes in environments ``rows`` from packed scenarios (:func:`pack`), one per row."""
        self.state[rows] = packed

    @property
    def hook(self) -> FloatArray:
        """The hooks ``(N, 3)`` [m] (a view of the state)."""
        out: FloatArray = self.state["hook"]
        return out

    def step(self, actions: FloatArray) -> np.ndarray:
        """Advance every environment by one action ``(N, 3)``; the :data:`OUTCOME` records ``(N,)``."""
        w = self.world
        step(w.geometry, w.params, w.setups, self._dyn, self.state, actions, self._no_pool, self._no_draws,
             self.outcome, self.obs)
        return self.outcome

