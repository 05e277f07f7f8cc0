"""One lift as a planning problem: the world, the scenario, and the env's rules on joint paths."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane.env.distances import FloatArray
from robocrane.env.scenarios import Scenario, ScenarioSet, from_scenario
from robocrane.env.sweep import gaps_many
from robocrane.env.world import LiftWorld, records, setup_dtype
from robocrane.errors import RobocraneError
from robocrane.planning.goal import goal_configurations
from robocrane.planning.validity import (
    CLEARANCE_STEP_M,
    VALID,
    motion_code,
    motion_failures,
    path_clearance,
    path_code,
    path_hooks,
    state_code,
)

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.motion.trajectory import Trajectory

__all__ = ["BOX_CAPACITY", "ROUNDING_M", "LiftProblem", "padded_setups"]

#: Static boxes per setup record the planning kernels take (every site's records are padded to it). One record
#: type for every case: numba names a compiled function after a per-process counter of its record types, so two
#: specializations of one kernel for two record types, each loaded from numba's cache, can be linked to each
#: other's code (measured: case 3's validity checks after case 1's, loaded from the cache, saw other boxes).
BOX_CAPACITY = 32

#: Slack [m] of the arrival test for rounding: the hook recomputed from the joints differs from the env's by
#: about 1e-14 m.
ROUNDING_M = 1e-9


def padded_setups(world: LiftWorld) -> np.ndarray:
    """``world.setups`` as records with room for :data:`BOX_CAPACITY` boxes (the same record type for every site).

    Raises:
        RobocraneError: If a setup has more boxes.
    """
    src = world.setups
    count = src.dtype["box_lo"].shape[0]
    if count > BOX_CAPACITY:
        raise RobocraneError(f"site {world.site.name!r} has {count} static boxes per setup; the planning kernels take "
                             f"at most {BOX_CAPACITY}")
    out = records(setup_dtype(BOX_CAPACITY), len(src))
    for name in ("slew_axis", "heading", "cos_h", "sin_h", "n_boxes"):
        out[name] = src[name]
    out["box_lo"][:, :count], out["box_hi"][:, :count] = src["box_lo"], src["box_hi"]
    out.flags.writeable = False
    return out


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
        #: the setups as the planning kernels take them (:func:`padded_setups`)
        self.setups = padded_setups(world)
        self._args = (world.geometry, world.params, self.setups, self.row, self.others_lo, self.others_hi)
        self._check_kernels()

    def _check_kernels(self) -> None:
        """The planning kernels' clearance of the start against the env's own kernel's: equal, or the compiled
        code is not what its source says (numba's cache; see :data:`BOX_CAPACITY`)."""
        w = self.world
        q = self.q_start[None].copy()
        env = gaps_many(w.geometry, w.params, w.setups, np.array([self.row]), q, self.others_lo[None],
                        self.others_hi[None], np.empty((1, 3))).min()
        mine = path_clearance(*self._args, q, CLEARANCE_STEP_M)
        if mine != env:
            raise RobocraneError(f"the planning kernels' clearance ({mine} m) differs from the env's ({env} m) for "
                                 f"the same pose: a stale compiled cache; delete robocrane's __pycache__/*.nbi and "
                                 f"*.nbc files and run again")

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

    def motion_failures(self, path: FloatArray) -> np.ndarray:
        """The indices ``i`` of the motions ``path[i - 1] -> path[i]`` the env's swept check refuses, ``(k,)``
        (:func:`robocrane.planning.validity.motion_failures`): the ``check`` of
        :func:`robocrane.motion.time_parametrize`."""
        q = np.ascontiguousarray(path, dtype=np.float64)
        out = np.empty(len(q), dtype=np.int64)
        n = motion_failures(*self._args, q, out)
        failed: np.ndarray = out[:n]
        return failed

    def time_parametrize(self, path_q: FloatArray, **options: Any) -> Trajectory:
        """The timed trajectory of the joint path ``path_q`` ``(N, 7)`` checked against this lift's obstacles:
        :func:`robocrane.motion.time_parametrize` with :meth:`motion_failures` as its ``check`` (every corner the
        swept check refuses between two consecutive samples rounded less, down to a stop at its waypoint).
        ``options`` are time_parametrize's (``rate_hz``, ``blend``, ``grid_step``).

        Raises:
            InvalidInputError: On bad waypoints or options (as time_parametrize).
            BackendUnavailableError: Without toppra (``pip install "robocrane[motion]"``).
        """
        from robocrane.motion import time_parametrize

        return time_parametrize(self.world.crane, path_q, check=self.motion_failures, **options)

    def clearance(self, path: FloatArray) -> float:
        """The path's smallest clearance [m] (container to anything, booms to the container), sampled densely."""
        return float(path_clearance(*self._args, np.ascontiguousarray(path, dtype=np.float64), CLEARANCE_STEP_M))

    def hooks(self, path: FloatArray) -> FloatArray:
        """The hook of every configuration of ``path`` ``(N, 7)``, ``(N, 3)`` [m, site]."""
        q = np.ascontiguousarray(path, dtype=np.float64)
        out: FloatArray = path_hooks(self.world.geometry, self.world.params, self.setups, self.row, q,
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
        n = goal_configurations(w.geometry, w.params, self.setups, self.row, float(self.target[0]),
                                float(self.target[1]), float(self.target[2]), float(self.q_start[0]), out)
        keep = [i for i in range(n) if self.state_code(out[i]) == VALID]
        goals: FloatArray = out[keep]
        return goals
