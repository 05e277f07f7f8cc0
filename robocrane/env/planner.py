"""A scripted, non-learned planner: lift, traverse at a safe height, lower. The baseline, and the solvability proof.

A plan is a polyline of hook waypoints: straight up from the start to a traverse height, across to
the point above the target, straight down to the target. The traverse is either a straight line or an
arc around the crane's slew axis (angle and radius interpolated linearly, the short or the long way
round), at the higher of the start and the target plus an extra height. :data:`VARIANTS` lists the
combinations in the order they are tried; :func:`check_variants` runs a variant for many scenarios at
once through the real step (:class:`~robocrane.env.step.LiftBatch`), so "solved" means the
environment itself reached the target without collision or working-space exit.

The planner follows its polyline by moving straight at the next waypoint, at most ``step_size`` per
axis per step: action = (waypoint - hook) / max(step_size, |waypoint - hook|_inf).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane.env.distances import FloatArray
from robocrane.env.scenarios import ScenarioSet
from robocrane.env.step import LiftBatch, LiftDynamics, pack
from robocrane.env.world import LiftWorld

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.env.crane_env import CraneLiftEnv

__all__ = ["VARIANTS", "waypoints", "planner_actions", "check_variants", "ScriptedPlanner"]

#: (traverse kind, extra height [m]) in the order the planner tries them.
VARIANTS: tuple[tuple[str, float], ...] = (
    ("line", 0.5), ("arc", 0.5), ("line", 3.0), ("arc", 3.0), ("arc-long", 0.5), ("arc-long", 3.0),
    ("line", 6.0), ("arc", 6.0), ("arc", 1.5), ("line", 1.5),
)

_REACHED = 1e-6  # [m]: the hook is at a waypoint (moves land on it up to rounding)


def waypoints(world: LiftWorld, scenarios: ScenarioSet, variant: np.ndarray, step_size: float) -> FloatArray:
    """The polylines of ``variant[i]`` for every scenario, ``(K, W, 3)`` padded with the target [m]."""
    start, target = scenarios.start, scenarios.target
    kinds = np.array([VARIANTS[v][0] for v in variant])
    extra = np.array([VARIANTS[v][1] for v in variant])
    z_t = np.maximum(start[:, 2], target[:, 2]) + extra
    z_t = np.minimum(z_t, world.site.workspace_hi[2])
    base = world.setups["slew_axis"][scenarios.setup_row]
    bx, by = base[:, 0], base[:, 1]
    a0 = np.arctan2(start[:, 1] - by, start[:, 0] - bx)
    a1 = np.arctan2(target[:, 1] - by, target[:, 0] - bx)
    r0 = np.hypot(start[:, 1] - by, start[:, 0] - bx)
    r1 = np.hypot(target[:, 1] - by, target[:, 0] - bx)
    sweep = (a1 - a0 + math.pi) % (2.0 * math.pi) - math.pi
    sweep = np.where(kinds == "arc-long", sweep - np.copysign(2.0 * math.pi, sweep), sweep)
    length = np.abs(sweep) * np.maximum(r0, r1) + np.abs(r1 - r0)
    pieces = np.where(kinds == "line", 1, np.maximum(1, np.ceil(length / (0.9 * step_size)))).astype(int)
    width = int(pieces.max()) + 3
    out = np.repeat(target[:, None, :], width, axis=1)
    out[:, 0, :2] = start[:, :2]
    out[:, 0, 2] = z_t
    for j in range(1, width - 1):
        frac = np.minimum(j / pieces, 1.0)
        ang = a0 + frac * sweep
        rad = r0 + frac * (r1 - r0)
        arc = np.stack([bx + rad * np.cos(ang), by + rad * np.sin(ang)], axis=1)
        line = start[:, :2] + frac[:, None] * (target[:, :2] - start[:, :2])
        xy = np.where((kinds == "line")[:, None], line, arc)
        done = j > pieces
        out[:, j, :2] = np.where(done[:, None], target[:, :2], xy)
        out[:, j, 2] = np.where(done, target[:, 2], z_t)
        at_end = j == pieces
        out[at_end, j, :2] = target[at_end, :2]  # exactly over the target, before going down
    return out


def planner_actions(path: FloatArray, index: np.ndarray, hook: FloatArray, step_size: float) -> FloatArray:
    """Actions that follow ``path`` (``(N, W, 3)``) from waypoint ``index`` (updated in place), ``(N, 3)``."""
    rows = np.arange(len(hook))
    last = path.shape[1] - 1
    for _ in range(3):  # skip waypoints the hook already stands on (a start above the traverse height)
        delta = path[rows, index] - hook
        reached = (np.abs(delta).max(axis=1) <= _REACHED) & (index < last)
        if not reached.any():
            break
        index[reached] += 1
    delta = path[rows, index] - hook
    scale = np.maximum(step_size, np.abs(delta).max(axis=1))
    actions: FloatArray = delta / scale[:, None]
    return actions


def check_variants(world: LiftWorld, dynamics: LiftDynamics, scenarios: ScenarioSet,
                   variant: np.ndarray) -> np.ndarray:
    """Run the planner's ``variant[i]`` on scenario ``i`` through the real step; whether it succeeded, ``(K,)``."""
    n = len(scenarios)
    batch = LiftBatch(world, dynamics, n)
    batch.load(np.arange(n), pack(world, scenarios))
    path = waypoints(world, scenarios, variant, dynamics.step_size)
    index = np.zeros(n, dtype=np.intp)
    running = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    for _ in range(dynamics.max_steps):
        actions = planner_actions(path, index, batch.hook, dynamics.step_size)
        result = batch.step(actions)
        success |= running & (result["success"] > 0.0)
        running &= (result["terminated"] == 0.0) & (result["truncated"] == 0.0)
        if not running.any():
            break
    return success


def solve_variant(world: LiftWorld, dynamics: LiftDynamics, scenarios: ScenarioSet) -> np.ndarray:
    """The first variant that solves each scenario, or -1, ``(K,)``."""
    found = np.full(len(scenarios), -1)
    for v in range(len(VARIANTS)):
        todo = np.flatnonzero(found < 0)
        if len(todo) == 0:
            break
        ok = check_variants(world, dynamics, scenarios.take(todo), np.full(len(todo), v))
        found[todo[ok]] = v
    return found


class ScriptedPlanner:
    """The scripted planner as a policy for a :class:`~robocrane.env.crane_env.CraneLiftEnv`.

    ``planner(obs)`` returns the next action of the current episode's plan (observations are not
    needed: the plan comes from the scenario). Scenarios from the pool carry their solving variant; a
    scenario given to ``reset`` is planned on first use.

    Args:
        env: The environment (a wrapper around it is unwrapped).
    """

    def __init__(self, env: Any) -> None:
        self.env: CraneLiftEnv = env.unwrapped
        self._episode = -1
        self._path: FloatArray = np.zeros((1, 1, 3))
        self._index = np.zeros(1, dtype=np.intp)

    def __call__(self, observation: Any = None) -> np.ndarray:
        env = self.env
        if self._episode != env.episode_id:
            scen = env.scenario_set
            variant = int(scen.variant[0])
            if variant < 0:
                variant = int(solve_variant(env.world, env.dynamics, scen)[0])
            self._path = waypoints(env.world, scen, np.array([max(variant, 0)]), env.dynamics.step_size)
            self._index = np.zeros(1, dtype=np.intp)
            self._episode = env.episode_id
        hook = np.array([env.hook])
        return planner_actions(self._path, self._index, hook, env.dynamics.step_size)[0]
