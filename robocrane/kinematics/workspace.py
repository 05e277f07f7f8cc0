"""The exact workspace: which boom-tip points the crane reaches, the nearest reachable point, the envelope.

The test is the closed form's (:func:`robocrane.kinematics.closed_form.reachable`: a side of the slew
axis inside the slew window and a feasible breakpoint of its planar problem), so the solver and the
workspace never disagree. The nearest reachable point of a point outside is the nearest point of the
boundary curves of :mod:`robocrane.kinematics.envelope`, in closed form (docs/ik.md).
"""

from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_vector
from robocrane.kinematics import envelope
from robocrane.kinematics.geometry import reach_limits as geometry_reach_limits

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

def reachable(crane: Crane, points: Any) -> np.ndarray:
    """Exact workspace test of boom-tip points [m]: ``(..., 3) -> (...)`` booleans.

    Raises:
        InvalidInputError: On a wrong last axis or non-finite values.
    """
    arr = check_vector(points, 3, "points", hint="x, y, z in metres")
    return reachable_points(crane.geometry, arr.reshape(-1, 3)).reshape(arr.shape[:-1])


def reachable_points(geometry: np.ndarray, pts: FloatArray) -> np.ndarray:
    """:func:`reachable` of finite ``(N, 3)`` points on a geometry value (``crane.geometry`` or a variant)."""
    from robocrane.kinematics.closed_form import reachable_many

    out = np.empty(pts.shape[0], dtype=np.bool_)
    reachable_many(geometry, np.ascontiguousarray(pts, dtype=np.float64), out)
    return out


def reachable_rz(crane: Crane, r_signed: Any, z: Any) -> np.ndarray:
    """Exact planar test on a grid: signed radius ``r_signed`` and height ``z`` [m], broadcast together.

    A negative radius is the over-the-top side (boom folded back past the slew axis).
    """
    r_arr, z_arr = np.broadcast_arrays(np.asarray(r_signed, dtype=np.float64), np.asarray(z, dtype=np.float64))
    flat = envelope.reachable_rz(crane.geometry, r_arr.ravel(), z_arr.ravel())
    return flat.reshape(r_arr.shape)


def envelope_rz(crane: Crane, step_m: float = 0.05) -> list[FloatArray]:
    """The boundary of the reachable (signed R, Z) region as closed polylines ``(M, 2)`` [m].

    The full 3-D workspace is this region turned about the slew axis (both signs of R: the front and
    over-the-top sides) within the slew window; for a side view in unsigned radius, draw it with R and
    with -R. Arcs are sampled every ``step_m`` metres and at most 2 degrees.
    """
    return envelope.boundary_polylines(envelope.Planar(crane.geometry), step_m)


def reach_limits(crane: Crane) -> tuple[float, float]:
    """Least and greatest distance of the boom tip from the inner-boom pivot (0, 0, l1) [m]."""
    return geometry_reach_limits(crane.geometry)


def nearest_reachable(crane: Crane, point: Any) -> FloatArray:
    """The reachable boom-tip point nearest to ``point`` [m] (``point`` itself when reachable)."""
    arr = check_vector(point, 3, "point", hint="x, y, z in metres")
    if arr.ndim != 1:
        return nearest_many(crane, arr.reshape(-1, 3))[0].reshape(arr.shape)
    return nearest_many(crane, arr[None, :])[0][0]


def nearest_many(crane: Crane, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Nearest reachable points of ``(N, 3)`` finite points and their distances [m] (0 where reachable).

    Compiled: :func:`robocrane.kinematics.nearest_point.nearest` of each row.
    """
    from robocrane.kinematics.nearest_point import nearest_many as nearest_rows

    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    out = np.empty((pts.shape[0], 3))
    dist = np.empty(pts.shape[0])
    nearest_rows(crane.geometry, arcs, segs, np.ascontiguousarray(pts, dtype=np.float64), out, dist)
    return out, dist


def boundary_curves(crane: Crane) -> envelope.Curves:
    """The curves holding the boundary of the crane's (R, Z) region (only its pieces, with an outer-boom window)."""
    return curves_of(crane.geometry.tobytes())


@functools.lru_cache(maxsize=32)
def curves_of(geometry_bytes: bytes) -> envelope.Curves:
    """:func:`boundary_curves` of a geometry value given as its bytes (memoized: cutting the pieces is slow)."""
    from robocrane.kinematics.geometry import GEOMETRY

    geometry = np.frombuffer(geometry_bytes, dtype=GEOMETRY)
    planar = envelope.Planar(geometry)
    if planar.outer_phis:  # with an outer-boom window not every candidate curve is reachable
        return envelope.pieces_as_curves(envelope.boundary_pieces(planar))
    return envelope.boundary_curves(planar)


@functools.lru_cache(maxsize=32)
def curve_tables_of(geometry_bytes: bytes) -> tuple[FloatArray, FloatArray]:
    """The boundary curves of a geometry value (given as its bytes) as the compiled search's tables (memoized)."""
    from robocrane.kinematics.nearest_point import curve_tables

    return curve_tables(curves_of(geometry_bytes))


def unreachable_reason(crane: Crane, point: Any) -> str:
    """Why ``point`` [m] cannot be reached, with the nearest reachable point; empty when it can.

    Examples: "the target is beyond the maximum reach by 2.3 m (...)", "the target is blocked by the
    upper limit of joint fold (100 deg)".
    """
    from robocrane.kinematics import explain

    return explain.unreachable_reason(crane, point)
