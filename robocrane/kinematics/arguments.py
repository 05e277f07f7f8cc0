"""The IK's arguments, validated once at the edge: boom-tip targets, start configurations, tolerances."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_vector, is_real
from robocrane.errors import InvalidInputError
from robocrane.kinematics.closed_form import LIMIT_TOL
from robocrane.kinematics.result import FLOAT64

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane


def check_target(target: Any) -> FloatArray:
    """A boom-tip target as a finite, read-only float64 ``(3,)`` array [m].

    Raises:
        InvalidInputError: On a wrong count, non-numeric or non-finite values, or more than one point.
    """
    kind = type(target)
    if (kind is list or kind is tuple) and len(target) == 3:  # three plain floats: plain checks
        x, y, z = target
        if type(x) is float and type(y) is float and type(z) is float and math.isfinite(x + y + z):
            point = np.array(target)
            point.setflags(False)  # write=False, positional: a keyword or the flags object's setter costs 2-4x more
            return point
    elif kind is np.ndarray and target.shape == (3,) and target.dtype is FLOAT64:
        x, y, z = target.tolist()
        if math.isfinite(x + y + z):
            point = target.copy()
            point.setflags(False)
            return point
    arr = check_vector(target, 3, "target", hint="x, y, z in metres")
    if arr.ndim != 1:
        raise InvalidInputError(f"target must be one point (x, y, z), got shape {arr.shape}; use ik_batch")
    arr = arr.copy()
    arr.setflags(write=False)
    return arr


def start_configuration(crane: Crane, q0: Any) -> FloatArray:
    """``q0`` validated and within the joint limits (home when None), as a float64 ``(7,)`` array.

    Overshoots of at most ``LIMIT_TOL`` (rounding) are clipped onto the limits.

    Raises:
        InvalidInputError: On a wrong count or non-finite values.
        JointLimitError: On a joint beyond its limit, naming it.
    """
    if q0 is None:
        return crane.home
    arr = crane.check_q(q0)
    if arr.ndim != 1:
        raise InvalidInputError(f"q0 must be one configuration of 7 values, got shape {arr.shape}")
    crane.limits.check(arr, tol=LIMIT_TOL)
    return crane.limits.clip(arr)


def start_configurations(crane: Crane, q0: Any, n: int) -> FloatArray:
    """Starts for ``n`` targets, ``(n, 7)``: ``q0`` of shape (7,) (shared) or (n, 7), validated and within limits.

    Home when None. A shared start is a read-only broadcast view (no copy of n rows).

    Raises:
        InvalidInputError: On a wrong shape or non-finite values.
        JointLimitError: On a start beyond a joint limit.
    """
    if q0 is None:
        return np.broadcast_to(crane.home, (n, 7))
    arr = crane.check_q(q0)
    if arr.ndim == 1:
        crane.limits.check(arr, tol=LIMIT_TOL)
        return np.broadcast_to(crane.limits.clip(arr), (n, 7))
    if arr.shape != (n, 7):
        raise InvalidInputError(f"q0 must have shape (7,) or ({n}, 7) for {n} targets, got {arr.shape}")
    crane.limits.check(arr, tol=LIMIT_TOL)
    return crane.limits.clip(arr)


def check_ik_tol(tol: Any) -> float:
    """An IK tolerance as a float; :class:`InvalidInputError` unless a positive finite number of metres."""
    if type(tol) is float and tol > 0.0 and tol != math.inf:
        return tol
    if not (is_real(tol) and math.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"tol must be a positive number of metres, got {tol!r}")
    return float(tol)


def check_max_iter(max_iter: Any) -> int:
    """An iteration limit as an int; :class:`InvalidInputError` unless a positive integer."""
    if isinstance(max_iter, bool) or not (isinstance(max_iter, (int, np.integer)) and max_iter > 0):
        raise InvalidInputError(f"max_iter must be a positive integer, got {max_iter!r}")
    return int(max_iter)
