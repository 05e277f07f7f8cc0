"""A lift run in the env, timed within the joint speeds and checked against its site: :func:`time_lift_in_site`.

The env checks every step's joint-space line (its swept check, docs/env.md); the timing rounds the corners
between the lines (:func:`robocrane.motion.time_parametrize`), so the timed lift is checked again, between
consecutive samples, with the same swept check (:meth:`LiftProblem.time_parametrize`): a corner that would
touch an obstacle is rounded less, down to a stop at its waypoint.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from robocrane.errors import RobocraneError
from robocrane.planning.problem import LiftProblem

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.motion.trajectory import Trajectory
    from robocrane.rl.lift import LiftTiming, LiftTrajectory

__all__ = ["lift_problem", "time_lift_in_site"]


def lift_problem(case: int, seed: int, observation: str = "paper") -> LiftProblem:
    """The :class:`LiftProblem` of the scenario ``reset(seed=seed)`` draws in case ``case``'s env (the env of
    :func:`robocrane.rl.lift.run_lift`, the observation ``observation``: the same pool, so the same lift)."""
    from robocrane.env import CraneLiftEnv

    env = CraneLiftEnv(case=case, observation=observation)
    env.reset(seed=seed)
    problem = LiftProblem(env.world, env.scenario_set.scenario(0, env.world), env.dynamics.goal_tolerance)
    env.close()
    return problem


def time_lift_in_site(lift: LiftTrajectory, observation: str = "paper") -> tuple[LiftTiming, Trajectory | None]:
    """Time the lift's configurations rest to rest and check the timing against the lift's site and scenario.

    The trajectory is :meth:`LiftProblem.time_parametrize` of ``lift.path_q()``: every motion between two
    consecutive samples passes the env's swept check, but for motions on the lift's own joint-space lines
    (``Trajectory.refused``: the last step of a lift that ended in a collision, or a line the env's 0.1 m
    resolution let graze an obstacle). The load swings as a pendulum from the boom tip to the container's centre;
    the utilization is the site's container mass over the rated capacity.

    Args:
        lift: A lift of :func:`robocrane.rl.lift.run_lift` (its ``case`` and ``seed`` give the scenario).
        observation: The observation of the policy that ran it (its env's pool is the one drawn from).

    Returns:
        ``(timing, trajectory)``: the :class:`~robocrane.rl.lift.LiftTiming` and the checked trajectory (None
        when the crane never moved: the timing is then one sample at t = 0).

    Raises:
        RobocraneError: If the scenario drawn again is not the lift's (another pool).
        BackendUnavailableError: Without toppra (``pip install "robocrane[motion]"``).
    """
    from robocrane.motion import swing, utilization
    from robocrane.rl.lift import LiftTiming

    problem = lift_problem(lift.case, lift.seed, observation)
    if not np.allclose(problem.start, lift.start, rtol=0.0, atol=1e-9):
        raise RobocraneError(f"case {lift.case}, seed {lift.seed}: the scenario drawn again starts at "
                             f"{problem.start.tolist()} m, the lift at {lift.start} m (another scenario pool)")
    world = problem.world
    path = lift.path_q()
    if len(path) < 2:
        load = float(np.max(utilization(world.crane, path, world.load_mass)))
        return LiftTiming(np.zeros(1), path, np.zeros((1, 7)), 0.0, load), None
    traj = problem.time_parametrize(path)
    peak = float(np.degrees(swing(traj, world.rope_length + world.half[2]).peak))
    load = float(np.max(utilization(world.crane, traj.q, world.load_mass)))
    return LiftTiming(np.asarray(traj.t), np.asarray(traj.q), np.asarray(traj.qd), peak, load), traj
