"""The swept check of one step's motion: conservative advancement along the joint-space line between two poses.

A step moves the crane from ``q0`` to ``q1`` along the straight line of joint space,
``q(s) = q0 + s (q1 - q0)`` for ``s`` in [0, 1] (every joint starts and stops together; the line stays
inside the joint limits and the outer-boom window, which are boxes and half-planes of joint space). The
check walks that line and evaluates, at each checked configuration, what the pose check of the step
evaluates: the container's clearance to the ground, the setup's static boxes and the other containers
(:func:`robocrane.env.world.clearance`), the counted booms' distance to the container
(:func:`robocrane.env.world.boom_distance`), and the margin of the hook's radius to the load chart's radius
for the load's mass (``world.max_radius``, DR6).

**How far anything moves.** Along the line, per unit of ``s``, no point of the booms, the hook or the load
moves faster than :func:`point_speed`, ``v = (|dq1| + |dq2|) (l3 + D) + |dq3| D + |dD|`` [m] (``D`` the larger
total extension of the two ends, ``dD`` its change): the slew turns every point about the slew axis at a
radius of at most ``l3 + D``, the luff every point about the pivot at most ``l3 + D`` away, the fold the
outer boom's points about the knuckle at most ``D`` away, and the telescopes push the tip by ``dD``. The
hook, and the container hanging from it without turning (the load rotator holds its yaw), moves as the tip
does, at most ``v_h = (|dq1| + |dq2|) rho + |dq3| D + |dD|`` (:func:`hook_speed`), ``rho`` the largest
distance of the tip from the pivot along the line, ``l3 + D`` only where the booms are in line. So the
container's clearance and the radius margin change by at most ``v_h ds``. The booms' distances to the
container are measured from the hook, which moves too: relative to it a point of the outer boom (``u D``
from the tip, along the boom) moves at most ``v_o = |dD| + D (|dq1| + |dq2| + |dq3|)`` (the boom turns about
the tip), a point of the inner boom at most ``v_i = v_h + l3 (|dq1| + |dq2|)`` (:func:`relative_speeds`).

**Conservative advancement.** From a checked configuration with container clearance ``c``, inner and outer
boom distances ``b_i``, ``b_o`` and radius margin ``m``, the next is ``ds = max(min(c / v_h, b_i / v_i, b_o /
v_o, m / v_h), RESOLUTION_M / v)`` further: a motion shorter than the clearance cannot collide, so open space
is crossed in one or two checks and the checks crowd only near an obstacle, where consecutive checked
configurations are at most :data:`RESOLUTION_M` apart for every point. The end pose (``s = 1``) is always
checked. The first event along the line decides: a clearance or a boom distance of 0 is a collision at
that configuration (the crane stops there), a negative radius margin is a move the crane cannot make (the
load-moment limiter refuses it: DR6).

**What each check measures.** The container's clearance and the radius margin, at every check. The booms'
distances only where they could decide: between two checks each shrinks by at most its speed times the
advance, and that lower bound stands in for it while it is above contact and would not set the next advance
(``b / v_b`` at least ``min(c, m) / v_h``); then the next ``ds`` and every event are the same as with the
distance measured. It is measured at a contact, at an exceeded radius, and the end's come from the IK.
"""

from __future__ import annotations

import math

from numba import njit

from robocrane.env.world import CONTACT_TOL, boom_gaps, clearance, slew_direction
from robocrane.kinematics.closed_form import unpack

__all__ = ["COLLISION", "FREE", "OVERLOAD", "RESOLUTION_M", "SINE_ALLOWANCE", "gaps_many", "gaps_of", "hook_and_radius",
           "hook_of", "hook_speed", "point_speed", "relative_speeds", "span", "sweep", "tip_reach"]

#: Largest distance [m] any point of the booms, the hook or the load travels between two checked
#: configurations near an obstacle: below the thinnest obstacle the check meets (case 3's 0.1 m guardrail,
#: grown by the container's half size to 2.6 m; the booms meet only the load).
RESOLUTION_M = 0.1

#: Added to the largest sine of the fold that :func:`hook_speed` takes from the ends' reaches: a reach from a hook
#: that matches its configuration to 1e-9 m moves the sine by about 1e-9.
SINE_ALLOWANCE = 1e-6

#: Outcomes of :func:`sweep`.
FREE, COLLISION, OVERLOAD = 0, 1, 2


@njit(cache=True)
def point_speed(k, q0, q1):
    """Bound [m per unit of ``s``] on the speed of every point of the booms, hook and load along ``q0 -> q1``.

    ``k`` is the crane's geometry (``closed_form.unpack(crane.geometry)``).
    """
    d0 = q0[3] + q0[4] + q0[5] + q0[6]
    d1 = q1[3] + q1[4] + q1[5] + q1[6]
    ext = max(d0, d1)
    return (abs(q1[0] - q0[0]) + abs(q1[1] - q0[1])) * (k.l3 + ext) + abs(q1[2] - q0[2]) * ext + abs(d1 - d0)


@njit(cache=True)
def tip_reach(k, world, setup, hx, hy, hz):
    """The boom tip's radius (from the slew axis) and its distance from the luff pivot [m] for the hook at
    (hx, hy, hz) [m, site]: ``(radius, reach)``."""
    dx, dy, dz = hx - setup.slew_axis[0], hy - setup.slew_axis[1], hz + world[0].rope_length - k.l1
    horizontal = dx * dx + dy * dy
    return math.sqrt(horizontal), math.sqrt(horizontal + dz * dz)


@njit(cache=True)
def hook_speed(k, q0, q1, reach0, reach1):
    """Bound [m per unit of ``s``] on the speed of the hook, and of the container under it, along ``q0 -> q1``.

    ``reach0``, ``reach1`` are the tip's distances from the luff pivot at the two ends (:func:`tip_reach`).
    The tip turns with the slew and the luff at most ``rho`` from their axes (the pivot lies on the slew
    axis), ``rho`` its distance from the pivot, with the fold at ``D`` from the knuckle, and the telescopes
    push it by ``dD``: ``v_h = (|dq1| + |dq2|) rho_max + |dq3| D + |dD|``. By the law of cosines ``rho^2 = l3^2
    + D^2 + 2 l3 D sin(q3)`` (the booms meet at ``pi/2 + q3``), so ``rho_max^2`` is the larger, over the two
    ends' extensions, of ``l3^2 + D^2 + 2 l3 D S``, with ``S`` the largest sine of the fold along the line: 1
    when the fold passes ``pi/2``, else the larger of the two ends' sines, which their reaches give.
    :data:`SINE_ALLOWANCE` covers a reach taken from a hook that matches its configuration only to the IK's
    precision.
    """
    d0 = q0[3] + q0[4] + q0[5] + q0[6]
    d1 = q1[3] + q1[4] + q1[5] + q1[6]
    l3 = k.l3
    low, high = min(q0[2], q1[2]), max(q0[2], q1[2])
    top = 0.5 * math.pi + 2.0 * math.pi * math.floor((high - 0.5 * math.pi) / (2.0 * math.pi))
    sine = 1.0
    if top < low and d0 > 0.0 and d1 > 0.0:  # no maximum of the sine along the line: the ends' are the largest
        sine = min(1.0, max((reach0 * reach0 - l3 * l3 - d0 * d0) / (2.0 * l3 * d0),
                            (reach1 * reach1 - l3 * l3 - d1 * d1) / (2.0 * l3 * d1)) + SINE_ALLOWANCE)
    ext = max(d0, d1)
    rho2 = max(l3 * l3 + d0 * d0 + 2.0 * l3 * d0 * sine, l3 * l3 + d1 * d1 + 2.0 * l3 * d1 * sine)
    return ((abs(q1[0] - q0[0]) + abs(q1[1] - q0[1])) * math.sqrt(max(rho2, 0.0)) + abs(q1[2] - q0[2]) * ext
            + abs(d1 - d0))


@njit(cache=True)
def relative_speeds(k, q0, q1, hook):
    """Bounds [m per unit of ``s``] on the speed, relative to the hook, of the inner and of the outer boom's points.

    ``hook`` is the hook's own bound (:func:`hook_speed`).

    Returns:
        ``(inner, outer)``: ``hook + l3 (|dq1| + |dq2|)`` and ``|dD| + D (|dq1| + |dq2| + |dq3|)``.
    """
    d0 = q0[3] + q0[4] + q0[5] + q0[6]
    d1 = q1[3] + q1[4] + q1[5] + q1[6]
    turn = abs(q1[0] - q0[0]) + abs(q1[1] - q0[1])
    return hook + k.l3 * turn, abs(d1 - d0) + max(d0, d1) * (turn + abs(q1[2] - q0[2]))


@njit(cache=True)
def hook_and_radius(k, world, setup, q):
    """The hook (site frame [m]) of configuration ``q`` (:func:`hook_of`) and its radius, its horizontal distance
    from the slew axis [m]."""
    phi = q[1] + q[2]
    ext = q[3] + q[4] + q[5] + q[6]
    radial = k.l3 * math.cos(q[1]) + ext * math.sin(phi)
    ux, uy = slew_direction(setup, q[0])
    z = k.l1 - k.l3 * math.sin(q[1]) + ext * math.cos(phi)
    return (setup.slew_axis[0] + ux * radial, setup.slew_axis[1] + uy * radial, z - world[0].rope_length,
            abs(radial))


@njit(cache=True)
def hook_of(k, world, setup, q):
    """The hook (site frame [m]) of configuration ``q``: ``rope_length`` under the boom tip of the setup's crane."""
    hx, hy, hz, _ = hook_and_radius(k, world, setup, q)
    return hx, hy, hz


@njit(cache=True)
def gaps_of(k, world, setup, others_lo, others_hi, q, gaps):
    """The container's clearance and the inner and outer boom distances of configuration ``q`` into ``gaps`` (3,);
    returns the hook of ``q`` (site frame [m]) they were measured from."""
    hx, hy, hz = hook_of(k, world, setup, q)
    gaps[0] = clearance(world, setup, others_lo, others_hi, hx, hy, hz)
    gaps[1], gaps[2] = boom_gaps(k, world, setup, q, hx, hy, hz)
    return hx, hy, hz


@njit(cache=True)
def sweep(k, world, setup, others_lo, others_hi, q0, q1, start, end, gaps, q_at):
    """Check the motion ``q0 -> q1`` (7,) by conservative advancement (module docstring).

    ``start`` is the hook of ``q0`` (site frame [m]), ``end`` is ``(hx, hy, hz, inner, outer)``: the hook of
    ``q1`` and its booms' distances (:func:`~robocrane.env.world.boom_gaps`), which the step's IK has computed
    already. ``gaps`` (3,) holds the container's clearance and the inner and outer boom distances of ``q0``
    [m] (as the previous step left them, :func:`gaps_of`) and receives those of the last checked
    configuration, ``q_at`` (7,).

    Returns:
        ``(outcome, checks)``: :data:`FREE` (``q_at`` is ``q1``), :data:`COLLISION` (``q_at`` is the
        configuration in contact) or :data:`OVERLOAD` (``q_at`` is where the radius passed the chart's); the
        number of configurations checked.
    """
    w = world[0]
    radius, reach0 = tip_reach(k, world, setup, start[0], start[1], start[2])
    end_radius, reach1 = tip_reach(k, world, setup, end[0], end[1], end[2])
    speed = hook_speed(k, q0, q1, reach0, reach1)
    inner_speed, outer_speed = relative_speeds(k, q0, q1, speed)
    fastest = point_speed(k, q0, q1)
    margin = w.max_radius - radius
    near = min(span(gaps[0], speed), span(margin, speed))  # how far the container's clearance and margin last
    s = 0.0
    checks = 0
    while True:
        if fastest > 0.0:
            ds = min(near, span(gaps[1], inner_speed), span(gaps[2], outer_speed))
            s_next = min(1.0, s + max(ds, RESOLUTION_M / fastest))
        else:
            s_next = 1.0
        advance, s = s_next - s, s_next
        checks += 1
        if s >= 1.0:
            q_at[:] = q1
            gaps[0] = clearance(world, setup, others_lo, others_hi, end[0], end[1], end[2])
            gaps[1], gaps[2] = end[3], end[4]
            if gaps[0] <= 0.0 or gaps[1] <= 0.0 or gaps[2] <= 0.0:
                return COLLISION, checks
            return (OVERLOAD if end_radius > w.max_radius else FREE), checks
        for j in range(7):
            q_at[j] = q0[j] + s * (q1[j] - q0[j])
        hx, hy, hz, radius = hook_and_radius(k, world, setup, q_at)
        gaps[0] = clearance(world, setup, others_lo, others_hi, hx, hy, hz)
        margin = w.max_radius - radius
        # The booms' distances are lower bounds now, smaller by their speeds times the advance; each is measured
        # only where its bound could decide what the measured value decides: a contact, the next advance (then
        # the two agree: module docstring), or the last check's distances
        gaps[1] -= inner_speed * advance
        gaps[2] -= outer_speed * advance
        near = min(span(gaps[0], speed), span(margin, speed))
        if (gaps[0] <= 0.0 or margin < 0.0 or min(gaps[1], gaps[2]) <= 2.0 * CONTACT_TOL
                or span(gaps[1], inner_speed) < near or span(gaps[2], outer_speed) < near):
            gaps[1], gaps[2] = boom_gaps(k, world, setup, q_at, hx, hy, hz)
        if gaps[0] <= 0.0 or gaps[1] <= 0.0 or gaps[2] <= 0.0:
            return COLLISION, checks
        if margin < 0.0:
            return OVERLOAD, checks


@njit(cache=True)
def span(distance, speed):
    """How far along the line [unit of ``s``] a distance [m] lasts at a bounded speed [m per unit of ``s``]:
    ``distance / speed``, inf for a speed of 0."""
    return distance / speed if speed > 0.0 else math.inf


@njit(cache=True)
def gaps_many(g, world, setups, rows, q, others_lo, others_hi, out):
    """:func:`gaps_of` of rows ``i``: setup rows ``rows (N,)``, configurations ``(N, 7)``, the other containers
    ``(N, 2, 3)``, into ``out (N, 3)``."""
    k = unpack(g)
    for i in range(q.shape[0]):
        gaps_of(k, world, setups[rows[i]], others_lo[i], others_hi[i], q[i], out[i])
    return out
