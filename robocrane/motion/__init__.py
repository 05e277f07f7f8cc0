"""Timed motion of the crane: joint trajectories within its speeds, the load's swing, the load chart along a path.

A layer above :mod:`robocrane.kinematics` (it imports nothing of env, rl or the CLI):

- :func:`time_parametrize` -> :class:`Trajectory`: the time-optimal timing of a joint path within
  ``crane.velocity_limits`` and ``crane.acceleration_limits`` (toppra, ``pip install "robocrane[motion]"``);
  with ``check=`` (a site's swept check, :meth:`robocrane.planning.LiftProblem.time_parametrize`) the corners it
  refuses are rounded less (:mod:`robocrane.motion.corners`);
- :func:`tip_motion`: the boom tip's position, velocity and acceleration along a trajectory (equations 4-6
  differentiated twice);
- :func:`swing` -> :class:`Swing`: the load as a spherical pendulum under the moving tip (scipy's solve_ivp);
- :func:`radius`, :func:`utilization`: the load's radius and load / rated capacity along a path.

docs/motion.md describes the models, their equations and how they are checked.
"""

from robocrane.motion.swing import GRAVITY, Swing, integrate_pendulum, swing
from robocrane.motion.tip import tip_motion
from robocrane.motion.trajectory import RATE_HZ, Trajectory, time_parametrize
from robocrane.motion.utilization import radius, utilization

__all__ = ["GRAVITY", "RATE_HZ", "Swing", "Trajectory", "integrate_pendulum", "radius", "swing",
           "time_parametrize", "tip_motion", "utilization"]
