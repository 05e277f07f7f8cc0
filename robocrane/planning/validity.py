"""The lift's rules on joint paths: one configuration, one motion, a whole path, as the environment applies them.

A planner that works in joint space (OMPL's, :mod:`robocrane.planning.ompl_planners`) is checked by the
same rules as every step of ``CraneLiftEnv`` (docs/env.md, "One step"), through the env's own kernels:

- a configuration (:func:`state_code`) is valid when it lies within the joint limits and the outer-boom
  window, its hook inside the site's working box (DR6), its hook's radius within the load chart's radius for
  the load (rated capacity, DR6), and the container's clearance and both booms' distances to it above 0
  (:func:`robocrane.env.sweep.gaps_of`, DR5);
- a motion between two valid configurations (:func:`motion_code`) is the straight joint-space line between
  them, checked by the env's swept check (:func:`robocrane.env.sweep.sweep`: conservative advancement,
  0.1 m resolution): a contact or a radius beyond the chart anywhere along it makes it invalid;
- a path (:func:`path_code`) is valid when every waypoint and every motion between consecutive waypoints is;
- :func:`motion_failures` lists every motion of a path the swept check refuses (a timed trajectory's
  samples: :func:`robocrane.motion.time_parametrize` tightens the corners it names).

:func:`path_clearance` measures a path's smallest clearance (container to anything, booms to the container),
sampled densely along every motion.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robocrane.env.sweep import COLLISION, FREE, gaps_of, hook_and_radius, point_speed, sweep
from robocrane.env.world import boom_gaps
from robocrane.kinematics.closed_form import SEQUENTIAL, telescope, unpack

__all__ = ["CLEARANCE_STEP_M", "CODES", "COLLIDES", "LIMITS", "OVERLOADED", "OUTSIDE", "VALID",
           "joints", "motion_code", "motion_code_reduced", "motion_failures", "path_clearance", "path_code",
           "path_hooks", "state_code", "state_code_reduced"]

#: Verdicts of the checks (0: valid).
VALID, LIMITS, OUTSIDE, OVERLOADED, COLLIDES = 0, 1, 2, 3, 4

#: What each verdict means, for messages.
CODES = {VALID: "valid", LIMITS: "a joint beyond its limits or the outer boom outside its window",
         OUTSIDE: "the hook outside the site's working box",
         OVERLOADED: "the hook beyond the load chart's radius for the load",
         COLLIDES: "a contact of the container or a boom"}

#: Largest travel [m] of any point of the booms, hook or load between two samples of :func:`path_clearance`.
CLEARANCE_STEP_M = 0.02


@njit(cache=True)
def _state(k, world, setup, others_lo, others_hi, q, gaps):
    """:func:`state_code` with the unpacked geometry; ``gaps`` (3,) receives the configuration's gaps."""
    w = world[0]
    for j in range(7):
        if not (k.lower[j] <= q[j] <= k.upper[j]):
            return LIMITS
    if k.has_window and not (k.outer_lo <= q[1] + q[2] <= k.outer_hi):
        return LIMITS
    hx, hy, hz, radius = hook_and_radius(k, world, setup, q)
    if not (w.ws_lo[0] <= hx <= w.ws_hi[0] and w.ws_lo[1] <= hy <= w.ws_hi[1] and w.ws_lo[2] <= hz <= w.ws_hi[2]):
        return OUTSIDE
    if radius > w.max_radius:
        return OVERLOADED
    gaps_of(k, world, setup, others_lo, others_hi, q, gaps)
    if gaps[0] <= 0.0 or gaps[1] <= 0.0 or gaps[2] <= 0.0:
        return COLLIDES
    return VALID


@njit(cache=True)
def state_code(g, world, setups, row, others_lo, others_hi, q):
    """The verdict on configuration ``q`` (7,) of the crane at setup row ``row``, the other containers grown
    boxes ``others_lo``/``others_hi`` (2, 3): :data:`VALID` or why not (module docstring)."""
    return _state(unpack(g), world, setups[row], others_lo, others_hi, q, np.empty(3))


@njit(cache=True)
def _swept(k, world, setup, others_lo, others_hi, q0, q1, start, gaps, q_at):
    """The env's swept check of the line ``q0 -> q1``, ``start`` the hook of ``q0`` and ``gaps`` its gaps (the sweep
    advances them): ``(event, end)``, its event (``FREE``, ``COLLISION`` or ``OVERLOAD``) and the hook of ``q1``."""
    hx, hy, hz, _ = hook_and_radius(k, world, setup, q1)
    inner, outer = boom_gaps(k, world, setup, q1, hx, hy, hz)
    event, _ = sweep(k, world, setup, others_lo, others_hi, q0, q1, start, (hx, hy, hz, inner, outer), gaps, q_at)
    return event, (hx, hy, hz)


@njit(cache=True)
def _motion(k, world, setup, others_lo, others_hi, q0, q1, gaps, q_at):
    """:func:`motion_code` with the unpacked geometry; both ends are assumed valid."""
    start = gaps_of(k, world, setup, others_lo, others_hi, q0, gaps)
    event, _ = _swept(k, world, setup, others_lo, others_hi, q0, q1, start, gaps, q_at)
    if event == FREE:
        return VALID
    return COLLIDES if event == COLLISION else OVERLOADED


@njit(cache=True)
def motion_code(g, world, setups, row, others_lo, others_hi, q0, q1):
    """The verdict on the joint-space line ``q0 -> q1`` (7,) between two valid configurations, by the env's
    swept check: :data:`VALID`, :data:`COLLIDES` or :data:`OVERLOADED`."""
    return _motion(unpack(g), world, setups[row], others_lo, others_hi, q0, q1, np.empty(3), np.empty(7))


@njit(cache=True)
def path_code(g, world, setups, row, others_lo, others_hi, path):
    """The verdict on a path ``(N, 7)``: ``(code, i)``, the first invalid waypoint (``i``) or motion
    (``i - 1 -> i``) found walking the path, or ``(VALID, -1)``."""
    k = unpack(g)
    setup = setups[row]
    gaps, q_at = np.empty(3), np.empty(7)
    for i in range(path.shape[0]):
        code = _state(k, world, setup, others_lo, others_hi, path[i], gaps)
        if code != VALID:
            return code, i
        if i > 0:
            code = _motion(k, world, setup, others_lo, others_hi, path[i - 1], path[i], gaps, q_at)
            if code != VALID:
                return code, i
    return VALID, -1


@njit(cache=True)
def motion_failures(g, world, setups, row, others_lo, others_hi, path, out):
    """The motions ``i - 1 -> i`` of a path ``(N, 7)`` that the env's swept check refuses (a contact or the radius
    beyond the chart anywhere along the joint-space line, waypoint ``i`` included): their indices ``i`` into
    ``out`` ``(N,)``, the count returned. Each motion starts from the gaps of its first waypoint, as the env's
    steps chain (:func:`robocrane.env.sweep.sweep`); the working box and the joint limits are not checked (the
    env does not check them along a step either)."""
    k = unpack(g)
    setup = setups[row]
    gaps, q_at = np.empty(3), np.empty(7)
    count = 0
    if path.shape[0] == 0:
        return count
    start = gaps_of(k, world, setup, others_lo, others_hi, path[0], gaps)
    for i in range(1, path.shape[0]):
        event, start = _swept(k, world, setup, others_lo, others_hi, path[i - 1], path[i], start, gaps, q_at)
        if event != FREE:
            out[count] = i
            count += 1
            start = gaps_of(k, world, setup, others_lo, others_hi, path[i], gaps)  # the next motion starts at i
    return count


@njit(cache=True)
def path_clearance(g, world, setups, row, others_lo, others_hi, path, step_m):
    """The smallest of the container's clearance and the two booms' distances to it [m] along a path ``(N, 7)``,
    sampled so that no point of the booms, hook or load moves more than ``step_m`` between samples."""
    k = unpack(g)
    setup = setups[row]
    gaps, q = np.empty(3), np.empty(7)
    least = math.inf
    for i in range(path.shape[0]):
        parts = 1
        if i > 0:
            parts = max(1, int(math.ceil(point_speed(k, path[i - 1], path[i]) / step_m)))
        for n in range(parts):
            s = (n + 1.0) / parts
            for j in range(7):
                q[j] = path[i, j] if i == 0 else path[i - 1, j] + s * (path[i, j] - path[i - 1, j])
            gaps_of(k, world, setup, others_lo, others_hi, q, gaps)
            least = min(least, gaps[0], gaps[1], gaps[2])
    return least


@njit(cache=True)
def path_hooks(g, world, setups, row, path, out):
    """The hook (site frame [m]) of every configuration of a path ``(N, 7)`` into ``out`` ``(N, 3)``."""
    k = unpack(g)
    setup = setups[row]
    for i in range(path.shape[0]):
        hx, hy, hz, _ = hook_and_radius(k, world, setup, path[i])
        out[i, 0], out[i, 1], out[i, 2] = hx, hy, hz
    return out


@njit(cache=True)
def _joints(k, x, q):
    """The configuration (7,) of reduced coordinates ``x`` (4,): slew, luff, fold [rad] and the total extension
    [m], split over the telescopes one after the other (sequential telescoping, as the env's IK does)."""
    q[0], q[1], q[2] = x[0], x[1], x[2]
    telescope(k, x[3], SEQUENTIAL, q)


@njit(cache=True)
def joints(g, x, out):
    """The configurations ``(N, 7)`` of reduced coordinates ``x`` ``(N, 4)`` (:func:`_joints`) into ``out``."""
    k = unpack(g)
    for i in range(x.shape[0]):
        _joints(k, x[i], out[i])
    return out


@njit(cache=True)
def state_code_reduced(g, world, setups, row, others_lo, others_hi, x):
    """:func:`state_code` of the configuration of reduced coordinates ``x`` (4,)."""
    k = unpack(g)
    q = np.empty(7)
    _joints(k, x, q)
    return _state(k, world, setups[row], others_lo, others_hi, q, np.empty(3))


@njit(cache=True)
def motion_code_reduced(g, world, setups, row, others_lo, others_hi, x0, x1):
    """:func:`motion_code` of the line between the configurations of reduced coordinates ``x0``, ``x1`` (4,).

    Between two sequential splits the telescopes' sum changes linearly along the joint-space line, and the
    geometry depends on the sum only, so this is the line of the reduced coordinates too.
    """
    k = unpack(g)
    q0, q1 = np.empty(7), np.empty(7)
    _joints(k, x0, q0)
    _joints(k, x1, q1)
    return _motion(k, world, setups[row], others_lo, others_hi, q0, q1, np.empty(3), np.empty(7))
