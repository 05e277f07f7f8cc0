"""The nearest reachable point of a boom-tip point, compiled (numba): the nearest point of the boundary curves.

The boundary of the reachable (signed R, Z) region lies on arcs and segments
(:func:`robocrane.kinematics.envelope.boundary_curves`). The nearest reachable point of an unreachable point
lies in one of the vertical half-planes through the point's azimuth, its opposite (over the top), or a slew
limit (the distance to a rotated point grows with the slew difference); in each, it is the nearest point of the
curves, or in a slew limit's plane the point's foot there when that is reachable. No angle is computed: the
curves come as a table of their ends' unit vectors (:func:`curve_tables`), an arc's sweep is tested with cross
products and a point's azimuth plane with ``x / r`` and ``y / r``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from robocrane._checks import FloatArray
from robocrane.kinematics import closed_form
from robocrane.kinematics.envelope import Curves
from robocrane.kinematics.geometry import TAU

#: Points farther than this from the inner-boom pivot [m] are searched for their nearest reachable point at this
#: distance on their ray from the pivot: the answer moves by less than reach^2 / FAR_M (4e-10 m for the COPMA 510),
#: while a search at the full distance loses it past about 1e14 m (|p - q|^2 swamps the differences of candidates).
FAR_M = 1e12
#: Columns of an arc row of :func:`curve_tables`.
ARC_COLUMNS = ("center_r", "center_z", "radius", "sin_start", "cos_start", "sin_end", "cos_end", "sweep")


def curve_tables(curves: Curves) -> tuple[FloatArray, FloatArray]:
    """The arcs ``(A, 8)`` (columns :data:`ARC_COLUMNS`) and segments ``(S, 4)`` (start r, z, end r, z) of ``curves``.

    An arc's angles are v-angles (from +Z towards +R): its point at angle ``a`` is
    ``center + radius (sin a, cos a)``.
    """
    ends = curves.starts + curves.sweeps
    arcs = np.column_stack((curves.centers, curves.radii, np.sin(curves.starts), np.cos(curves.starts),
                            np.sin(ends), np.cos(ends), curves.sweeps)).reshape(-1, len(ARC_COLUMNS))
    segs = np.column_stack((curves.seg_starts, curves.seg_ends)).reshape(-1, 4)
    tables = np.ascontiguousarray(arcs, dtype=np.float64), np.ascontiguousarray(segs, dtype=np.float64)
    for table in tables:
        table.setflags(write=False)
    return tables


@njit(cache=True)
def in_sweep(u_r: float, u_z: float, arc) -> bool:
    """Whether the direction ``(u_r, u_z)`` (a unit vector, v-angle theta) lies within the arc's sweep.

    With ``sin(theta - start) = u_r cos_start - u_z sin_start`` and ``sin(end - theta) = sin_end u_z -
    cos_end u_r``: a sweep of at most half a turn holds theta when both are >= 0; a larger one, unless both
    are < 0 (theta in the complement, shorter than half a turn).
    """
    sweep = arc[7]
    if sweep >= TAU:
        return True
    after_start = u_r * arc[4] - u_z * arc[3]
    before_end = arc[5] * u_z - arc[6] * u_r
    if sweep <= math.pi:
        return after_start >= 0.0 and before_end >= 0.0
    return not (after_start < 0.0 and before_end < 0.0)


@njit(cache=True)
def nearest_on_curves(arcs, segs, r: float, z: float):
    """The nearest point of the curves to ``(r, z)`` [m]: ``(R, Z, squared distance)``; inf without curves.

    Ties go to the first curve, arcs before segments. An arc whose circle is no nearer than the best curve so
    far (``|norm - radius|``, the distance to the whole circle, bounds the arc's from below) is skipped.
    """
    best, best_r, best_z = math.inf, 0.0, 0.0
    for i in range(arcs.shape[0]):
        a = arcs[i]
        dr, dz = r - a[0], z - a[1]
        norm = math.sqrt(dr * dr + dz * dz)
        if (norm - a[2]) ** 2 >= best:  # no point of the arc's whole circle is nearer than the best so far
            continue
        u_r, u_z = (dr / norm, dz / norm) if norm > 0.0 else (0.0, 1.0)  # at the centre: v-angle 0
        if in_sweep(u_r, u_z, a):
            cand_r, cand_z = a[0] + a[2] * u_r, a[1] + a[2] * u_z
        else:  # the nearer end
            s_r, s_z = a[0] + a[2] * a[3], a[1] + a[2] * a[4]
            e_r, e_z = a[0] + a[2] * a[5], a[1] + a[2] * a[6]
            if (r - s_r) ** 2 + (z - s_z) ** 2 <= (r - e_r) ** 2 + (z - e_z) ** 2:
                cand_r, cand_z = s_r, s_z
            else:
                cand_r, cand_z = e_r, e_z
        d2 = (cand_r - r) ** 2 + (cand_z - z) ** 2
        if d2 < best:
            best, best_r, best_z = d2, cand_r, cand_z
    for i in range(segs.shape[0]):
        s = segs[i]
        d_r, d_z = s[2] - s[0], s[3] - s[1]
        length2 = max(d_r * d_r + d_z * d_z, 1e-300)
        t = min(max(((r - s[0]) * d_r + (z - s[1]) * d_z) / length2, 0.0), 1.0)
        cand_r, cand_z = s[0] + t * d_r, s[1] + t * d_z
        d2 = (cand_r - r) ** 2 + (cand_z - z) ** 2
        if d2 < best:
            best, best_r, best_z = d2, cand_r, cand_z
    return best_r, best_z, best


@njit(cache=True, inline="always")
def nearest_outside(g, arcs, segs, x: float, y: float, z: float):
    """The nearest point of the curves over the four half-planes (module docstring): ``(x, y, z, distance)``.

    A half-plane whose distance from the point alone is no less than the best so far is skipped. The slew
    limits' planes only when a side is missing: a reachable point ``(R, Z)`` of the (signed) planar region
    turned to slew ``phi`` lies ``r^2 + R^2 - 2 r R cos(phi - azimuth) + (z - Z)^2`` from the target, least at
    ``cos = 1`` for ``R > 0`` and at ``cos = -1`` for ``R < 0``: with both the azimuth (front) and its opposite
    (back) inside the slew window no other slew comes nearer. In a slew limit's plane the point's foot may be
    reachable (it is not in the front and back planes, where it is the unreachable point itself): it is then
    that plane's nearest point.
    """
    k = closed_form.as_geometry(g)
    radius = math.sqrt(x * x + y * y)
    c, s = (x / radius, y / radius) if radius > 0.0 else (1.0, 0.0)  # the azimuth plane (atan2(0, 0) = 0)
    front, back = closed_form.slew_sides(k, x, y)
    best, bx, by, bz = math.inf, 0.0, 0.0, 0.0
    for plane in range(4):
        if plane == 0:
            if not front:
                continue
            m_c, m_s = c, s
        elif plane == 1:
            if not back:
                continue
            m_c, m_s = -c, -s
        elif front and back:
            break
        else:
            limit = k.lower[0] if plane == 2 else k.upper[0]
            m_c, m_s = math.cos(limit), math.sin(limit)
        off2 = (x * m_s - y * m_c) ** 2
        if off2 >= best:
            continue
        along = x * m_c + y * m_s
        if plane >= 2 and closed_form.reachable_planar(k, along, z - k.l1):  # the point's foot in the plane
            r_near, z_near, d2 = along, z, 0.0
        else:
            r_near, z_near, d2 = nearest_on_curves(arcs, segs, along, z)
        if d2 + off2 < best:
            best, bx, by, bz = d2 + off2, r_near * m_c, r_near * m_s, z_near
    return bx, by, bz, math.sqrt(best)


@njit(cache=True, inline="always")
def nearest(g, arcs, segs, x: float, y: float, z: float):
    """The reachable boom-tip point nearest ``(x, y, z)`` [m] (finite) and its distance: ``(x, y, z, distance)``.

    A reachable point is its own nearest (distance 0). A point farther than FAR_M from the pivot is searched
    at FAR_M on its ray from the pivot; its distance is then measured from the point itself, without
    overflow of the squares (inf beyond the largest float).
    """
    k = closed_form.as_geometry(g)
    if closed_form.reachable(k, x, y, z):
        return x, y, z, 0.0
    return nearest_unreachable(k, arcs, segs, x, y, z)


@njit(cache=True, inline="always")
def nearest_unreachable(g, arcs, segs, x: float, y: float, z: float):
    """:func:`nearest` of a point known to be unreachable (finite): ``(x, y, z, distance)``."""
    k = closed_form.as_geometry(g)
    rx, ry, rz = x, y, z - k.l1
    scale = max(abs(rx), abs(ry), abs(rz))
    if scale <= FAR_M:
        return nearest_outside(k, arcs, segs, x, y, z)
    ux, uy, uz = rx / scale, ry / scale, rz / scale
    norm = math.sqrt(ux * ux + uy * uy + uz * uz)
    f = FAR_M / norm
    nx, ny, nz, _ = nearest_outside(k, arcs, segs, ux * f, uy * f, uz * f + k.l1)
    dx, dy, dz = x - nx, y - ny, z - nz
    size = max(abs(dx), abs(dy), abs(dz))
    dx, dy, dz = dx / size, dy / size, dz / size
    return nx, ny, nz, size * math.sqrt(dx * dx + dy * dy + dz * dz)


@njit(cache=True)
def nearest_many(g, arcs, segs, points, out, distance) -> None:
    """:func:`nearest` of each row of ``points`` (N, 3) into ``out`` (N, 3) and ``distance`` (N,)."""
    k = closed_form.as_geometry(g)
    for i in range(points.shape[0]):
        out[i, 0], out[i, 1], out[i, 2], distance[i] = nearest(k, arcs, segs, points[i, 0], points[i, 1],
                                                               points[i, 2])


@njit(cache=True, inline="always")
def nearest_answer(g, arcs, segs, x: float, y: float, z: float, q0, policy: int, value: float, knuckle: int,
                   telescoping: int, out):
    """The answer to a target the policy cannot reach: ``(near_x, near_y, near_z, distance, verdict, error)``.

    Outside the workspace, ``out`` (7,) receives the policy's configuration at the target's nearest reachable
    point (policy "nearest" where a fixed extension or luff cannot reach that point, the start where neither
    can); inside it (a fixed extension or luff that cannot reach the target), the start ``q0``. Then
    :func:`~robocrane.kinematics.closed_form.recheck` against the target itself: ``error`` is the distance
    [m] from that configuration's boom tip to the target.
    """
    k = closed_form.as_geometry(g)
    # policy "nearest" fails exactly where the workspace test does: no need to run that test again
    if policy == closed_form.NEAREST:
        nx, ny, nz, distance = nearest_unreachable(k, arcs, segs, x, y, z)
    else:
        nx, ny, nz, distance = nearest(k, arcs, segs, x, y, z)
    solved = False
    if nx != x or ny != y or nz != z:  # outside: the policy at the nearest point, else policy "nearest" there
        # one call site of the inlined solve, in a loop over the policies tried, rather than two copies of it
        for attempt in range(1 if policy == closed_form.NEAREST else 2):
            p, v, kn = (policy, value, knuckle) if attempt == 0 else (closed_form.NEAREST, 0.0, closed_form.ANY)
            solved = closed_form.solve(k, nx, ny, nz, q0, p, v, kn, telescoping, out)
            if solved:
                break
    if not solved:
        for i in range(7):
            out[i] = q0[i]
    verdict, error = closed_form.recheck(k, x, y, z, out, out)
    return nx, ny, nz, distance, verdict, error


@njit(cache=True)
def answer_many(g, arcs, segs, points, q0, policy: int, value: float, knuckle: int, telescoping: int, q_out,
                solved, verdict, error, near, distance) -> None:
    """Every row's whole closed-form answer: :func:`~robocrane.kinematics.closed_form.checked` of ``points``
    (N, 3) from ``q0`` (N, 7), and where the policy cannot reach a row (``solved`` False) its
    :func:`nearest_answer`, the nearest reachable point and its distance into ``near`` (N, 3) and
    ``distance`` (N,) (the row itself and 0 where solved)."""
    k = closed_form.as_geometry(g)
    for i in range(points.shape[0]):
        x, y, z = points[i, 0], points[i, 1], points[i, 2]
        ok, v, e = closed_form.checked(k, x, y, z, q0[i], policy, value, knuckle, telescoping, q_out[i])
        if ok:
            near[i, 0], near[i, 1], near[i, 2], distance[i] = x, y, z, 0.0
        else:
            near[i, 0], near[i, 1], near[i, 2], distance[i], v, e = nearest_answer(
                k, arcs, segs, x, y, z, q0[i], policy, value, knuckle, telescoping, q_out[i])
        solved[i], verdict[i], error[i] = ok, v, e
