"""One lift as a planning problem: the world, the scenario, and the env's rules on joint paths."""

from __future__ import annotations

import numpy as np

from robocrane.env.distances import FloatArray
from robocrane.env.scenarios import Scenario, ScenarioSet, from_scenario
from robocrane.env.world import LiftWorld
from robocrane.planning.goal import goal_configurations
from robocrane.planning.validity import (
    CLEARANCE_STEP_M,
    VALID,
    motion_code,
    path_clearance,
    path_code,
    path_hooks,
    state_code,
)

__all__ = ["ROUNDING_M", "LiftProblem"]

#: Slack [m] of the arrival test for rounding: the hook recomputed from the joints differs from the env's by
#: about 1e-14 m.
ROUNDING_M = 1e-9


class LiftProblem:
    """A scenario of a world with the checks a joint-space planner and the replay use.

    Args:
        world: Site, crane and load (``CraneLiftEnv(case=c).world``).
        scenario: The lift (its start configuration comes from the env's start pose, as in the env).
        goal_tolerance: Hook-target distance that counts as arrival [m] (the env's, 0.5 m).

    Raises:
        InvalidInputError: If the scenario is malformed or its start unreachable (as ``reset`` refuses it).
    """

    def __init__(self, world: LiftWorld, scenario: Scenario, goal_tolerance: float) -> None:
        self.world = world
        self.scenario = scenario
        self.goal_tolerance = float(goal_tolerance)
        one: ScenarioSet = from_scenario(world, scenario)
        self.row = int(one.setup_row[0])
        self.start = one.start[0].copy()
        self.target = one.target[0].copy()
        self.q_start: FloatArray = one.q_start[0].copy()
        others = one.others[0]
        self.others_lo = np.ascontiguousarray(others - world.size)
        self.others_hi = np.ascontiguousarray(others + world.size)
        self._args = (world.geometry, world.params, world.setups, self.row, self.others_lo, self.others_hi)

    def state_code(self, q: FloatArray) -> int:
        """The verdict on configuration ``q`` (7,) (:func:`robocrane.planning.validity.state_code`)."""
        return int(state_code(*self._args, q))

    def motion_code(self, q0: FloatArray, q1: FloatArray) -> int:
        """The verdict on the motion ``q0 -> q1`` by the env's swept check (both ends valid)."""
        return int(motion_code(*self._args, q0, q1))

    def path_code(self, path: FloatArray) -> tuple[int, int]:
        """``(verdict, index)`` of the first invalid waypoint or motion of ``path`` ``(N, 7)``, or ``(0, -1)``."""
        code, index = path_code(*self._args, np.ascontiguousarray(path, dtype=np.float64))
        return int(code), int(index)

    def clearance(self, path: FloatArray) -> float:
        """The path's smallest clearance [m] (container to anything, booms to the container), sampled densely."""
        return float(path_clearance(*self._args, np.ascontiguousarray(path, dtype=np.float64), CLEARANCE_STEP_M))

    def hooks(self, path: FloatArray) -> FloatArray:
        """The hook of every configuration of ``path`` ``(N, 7)``, ``(N, 3)`` [m, site]."""
        q = np.ascontiguousarray(path, dtype=np.float64)
        out: FloatArray = path_hooks(self.world.geometry, self.world.params, self.world.setups, self.row, q,
                                     np.empty((len(q), 3)))
        return out

    def arrives(self, path: FloatArray) -> bool:
        """Whether the path's last hook lies within the goal tolerance of the target (and :data:`ROUNDING_M`: the
        env's arrival exactly at the tolerance, the scripted planner's, is recomputed here up to rounding)."""
        end = self.hooks(np.asarray(path)[-1:])[0]
        return bool(np.linalg.norm(end - self.target) <= self.goal_tolerance + ROUNDING_M)

    def goals(self) -> FloatArray:
        """The valid configurations that put the hook on the target (:mod:`robocrane.planning.goal`), ``(n, 7)``."""
        w = self.world
        out = np.empty((2 * len(w.luff_grid), 7))
        n = goal_configurations(w.geometry, w.params, w.setups, self.row, float(self.target[0]),
                                float(self.target[1]), float(self.target[2]), float(self.q_start[0]), out)
        keep = [i for i in range(n) if self.state_code(out[i]) == VALID]
        goals: FloatArray = out[keep]
        return goals
