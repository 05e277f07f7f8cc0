"""OMPL's sampling-based planners (RRT-Connect, RRT*, BIT*) on a lift, in the crane's joint space.

Needs the ``plan`` extra (``pip install "robocrane[plan]"``: the ``ompl`` package, OMPL 2.x's Python
bindings); nothing else imports ``ompl``.

**The state space.** The crane's joints with the env's sequential telescoping: slew, luff and fold [rad]
and the total extension of the four telescopes [m] (a ``RealVectorStateSpace(4)``), bounded by the joint
limits (the extension by the sum of the telescopes' limits, 3.2-13.6 m for the COPMA 510). The env's crane
extends its telescopes one after the other, and the lift's geometry depends on their sum only, so the
three other dimensions of the seven joints would change nothing about the lift; a state maps to the seven
joints by the same split (:func:`robocrane.planning.validity.joints`). Distances are OMPL's Euclidean
metric of these coordinates (radians and metres).

**Validity.** The state validity checker is the env's rules on one configuration (joint limits and the
outer-boom window, the hook in the working box, the load chart's radius, no contact:
:func:`~robocrane.planning.validity.state_code_reduced`); the motion validator is the env's swept check of
the joint-space line (:func:`~robocrane.planning.validity.motion_code_reduced`), so every edge a planner
keeps is a motion the env would execute without an event.

**The goal.** ``GoalStates`` holding the valid configurations that put the hook exactly on the target
(:mod:`robocrane.planning.goal`: the luff grid on both sides), inside the env's success condition.

**Search and simplification.** The planner searches for at most ``time_limit`` seconds
(``SimpleSetup.solve``); RRT* and BIT* optimise the path length (``PathLengthOptimizationObjective``) and,
being anytime planners, use the whole limit. An exact solution is then shortened by OMPL's
``SimpleSetup.simplifySolution`` for at most a fifth of the time limit (shortcutting and vertex reduction,
every new edge checked by the motion validator).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from robocrane.env.distances import FloatArray
from robocrane.errors import BackendUnavailableError
from robocrane.planning.problem import LiftProblem
from robocrane.planning.validity import VALID, joints, motion_code_reduced, state_code_reduced

__all__ = ["OMPL_PLANNERS", "SIMPLIFY_SHARE", "ompl_plan", "prepare", "reduced", "require_ompl", "seed_ompl"]

#: Planner name -> OMPL class name (``ompl.geometric``).
OMPL_PLANNERS = {"rrtconnect": "RRTConnect", "rrtstar": "RRTstar", "bitstar": "BITstar"}

#: Share of the time limit the path simplification may take after the search.
SIMPLIFY_SHARE = 0.2


def require_ompl() -> tuple[Any, Any, Any]:
    """OMPL's ``base``, ``geometric`` and ``util`` modules, or the one-line install hint.

    Raises:
        BackendUnavailableError: Without the ``ompl`` package.
    """
    try:
        from ompl import base, geometric, util
    except ImportError as exc:
        raise BackendUnavailableError(f'the OMPL planners need the ompl package: pip install "robocrane[plan]" '
                                      f'({exc})') from exc
    return base, geometric, util


def prepare(problem: LiftProblem) -> None:
    """Import OMPL and load the validators' compiled kernels (from numba's cache), before a timed plan."""
    require_ompl()
    world = problem.world
    args = (world.geometry, world.params, problem.setups, problem.row, problem.others_lo, problem.others_hi)
    x = reduced(problem.q_start)
    state_code_reduced(*args, x)
    motion_code_reduced(*args, x, x)
    joints(world.geometry, x[None], np.empty((1, 7)))
    problem.goals()


_SEED: list[int] = []  # the seed OMPL took in this process


def seed_ompl(util: Any, seed: int) -> None:
    """Seed OMPL's random numbers with ``seed`` at the first plan of the process; warn when a later plan asks for
    another seed: OMPL takes its global seed only before its first sampler exists, so the first plan's seed fixes
    the random sequence of every OMPL plan after it (a run is reproducible as a whole, from a fresh process)."""
    if not _SEED:
        util.RNG.setSeed(int(seed) + 1)  # OMPL's seeds must be positive
        _SEED.append(int(seed))
    elif _SEED[0] != int(seed):
        warnings.warn(f"OMPL was seeded with {_SEED[0]} by the first plan of this process and takes no other seed; "
                      f"seed={seed} has no effect (start a new process for another seed)", stacklevel=3)


def reduced(q: FloatArray) -> FloatArray:
    """The reduced coordinates (slew, luff, fold, total extension) of configurations ``(..., 7)``."""
    q = np.asarray(q, dtype=np.float64)
    out: FloatArray = np.concatenate([q[..., :3], q[..., 3:].sum(axis=-1, keepdims=True)], axis=-1)
    return out


def ompl_plan(problem: LiftProblem, planner: str, time_limit: float,
              seed: int) -> tuple[bool, FloatArray, str]:
    """Plan the lift with OMPL's ``planner`` (a key of :data:`OMPL_PLANNERS`).

    Returns:
        ``(success, q_path (N, 7), reason)``; on failure ``q_path`` holds the start only.
    """
    base, geometric, util = require_ompl()
    util.setLogLevel(util.LOG_NONE)
    seed_ompl(util, seed)
    goals = problem.goals()
    start = problem.q_start[None].copy()
    if len(goals) == 0:
        return False, start, "no valid configuration puts the hook on the target"
    return _search(base, geometric, problem, planner, time_limit, goals)


def _search(base: Any, geometric: Any, problem: LiftProblem, planner: str, time_limit: float,
            goals: FloatArray) -> tuple[bool, FloatArray, str]:
    world = problem.world
    lo, hi = world.crane.limits.lower, world.crane.limits.upper
    space = base.RealVectorStateSpace(4)
    bounds = base.RealVectorBounds(4)
    for i, (a, b) in enumerate(zip(reduced(lo), reduced(hi), strict=True)):
        bounds.setLow(i, float(a))
        bounds.setHigh(i, float(b))
    space.setBounds(bounds)
    si = base.SpaceInformation(space)
    args = (world.geometry, world.params, problem.setups, problem.row, problem.others_lo, problem.others_hi)
    checker = _checker(base, si, args)
    validator = _validator(base, si, args)
    si.setStateValidityChecker(checker)
    si.setMotionValidator(validator)
    si.setup()
    setup = geometric.SimpleSetup(si)
    setup.setStartState(_state(si, reduced(problem.q_start)))
    goal = base.GoalStates(si)
    for x in reduced(goals):
        goal.addState(_state(si, x))
    setup.setGoal(goal)
    setup.setOptimizationObjective(base.PathLengthOptimizationObjective(si))
    setup.setPlanner(getattr(geometric, OMPL_PLANNERS[planner])(si))
    setup.solve(float(time_limit))
    if not setup.haveExactSolutionPath():
        return False, problem.q_start[None].copy(), f"{OMPL_PLANNERS[planner]} found no path in {time_limit:g} s"
    setup.simplifySolution(SIMPLIFY_SHARE * float(time_limit))
    states = setup.getSolutionPath().getStates()
    x = np.array([[s[i] for i in range(4)] for s in states], dtype=np.float64)
    q: FloatArray = joints(world.geometry, x, np.empty((len(x), 7)))
    q[0] = problem.q_start  # the start exactly as given (its split may differ from the sequential one)
    return True, q, "reached the target"


def _state(si: Any, x: FloatArray) -> Any:
    state = si.allocState()
    for i in range(4):
        state[i] = float(x[i])
    return state


def _checker(base: Any, si: Any, args: tuple[Any, ...]) -> Any:
    buf = np.empty(4)
    g, world, setups, row, lo, hi = args

    class Checker(base.StateValidityChecker):
        def isValid(self, state: Any) -> bool:  # noqa: N802 (OMPL's name)
            buf[0], buf[1], buf[2], buf[3] = state[0], state[1], state[2], state[3]
            return bool(state_code_reduced(g, world, setups, row, lo, hi, buf) == VALID)

    return Checker(si)


def _validator(base: Any, si: Any, args: tuple[Any, ...]) -> Any:
    a, b = np.empty(4), np.empty(4)
    g, world, setups, row, lo, hi = args

    class Validator(base.MotionValidator):
        def checkMotion(self, s1: Any, s2: Any) -> bool:  # noqa: N802 (OMPL's name)
            a[0], a[1], a[2], a[3] = s1[0], s1[1], s1[2], s1[3]
            b[0], b[1], b[2], b[3] = s2[0], s2[1], s2[2], s2[3]
            return bool(motion_code_reduced(g, world, setups, row, lo, hi, a, b) == VALID)

    return Validator(si)

