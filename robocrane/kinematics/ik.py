"""The IK interface: the backend protocol, the registry, and the dispatch behind ``Crane.ik``.

Every backend returns an :class:`IKResult`; the dispatch re-checks it with the closed-form FK and the
joint limits, whatever the backend says, so no backend can report a silent out-of-limit or
inaccurate success.
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from robocrane._checks import FloatArray, check_vector, is_real
from robocrane.errors import IKFailedError, InvalidInputError, UnknownBackendError
from robocrane.kinematics import fast
from robocrane.kinematics.planar import CACHE_ATTR, constants
from robocrane.kinematics.result import IKBatchResult, IKResult

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

#: Default success tolerance on the boom-tip position [m].
DEFAULT_TOL = 1e-6
#: Default iteration limit of the numeric backends.
DEFAULT_MAX_ITER = 200
#: Joint-limit tolerance when re-checking a backend's answer ([rad] or [m]); answers are clipped to the
#: limits when they overshoot by less than this (floating-point noise), and rejected otherwise.
LIMIT_TOL = 1e-9
_FLOAT64 = np.dtype(np.float64)


class IKBackend(Protocol):
    """What a backend implements. ``solve`` must not raise for an unreachable target: it returns a result."""

    name: str

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, *, tol: float, max_iter: int,
              **options: Any) -> IKResult:
        """Solve for a boom-tip ``target`` [m] starting from ``q0`` (within limits)."""
        ...


#: name -> "module:Class", imported on first use so pinocchio and placo load only when asked for.
BACKENDS: dict[str, str] = {
    "closed-form": "robocrane.kinematics.backends.closed_form:ClosedFormBackend",
    "qp": "robocrane.kinematics.backends.qp:QPBackend",
    "pinocchio": "robocrane.kinematics.backends.pinocchio:PinocchioBackend",
    "placo": "robocrane.kinematics.backends.placo:PlacoBackend",
}
_instances: dict[str, IKBackend] = {}


def get_backend(method: str) -> IKBackend:
    """The backend registered under ``method``.

    Raises:
        InvalidInputError: If ``method`` is not a string (listing the registered names).
        UnknownBackendError: Listing the registered names.
        BackendUnavailableError: If the backend's optional dependency is missing.
    """
    if not isinstance(method, str):
        raise InvalidInputError(f"the IK method must be a name (str), one of: {', '.join(BACKENDS)}; got {method!r}")
    if method not in BACKENDS:
        raise UnknownBackendError(f"unknown IK method {method!r}; choose one of: {', '.join(BACKENDS)}")
    if method not in _instances:
        module_name, class_name = BACKENDS[method].split(":")
        cls = getattr(importlib.import_module(module_name), class_name)
        _instances[method] = cls()
    return _instances[method]


def check_target(target: Any) -> FloatArray:
    """A boom-tip target as a finite float64 ``(3,)`` array [m]."""
    if isinstance(target, (list, tuple)) or (isinstance(target, np.ndarray) and target.shape == (3,)):
        # Fast path for the common single point: no numpy validation machinery.
        values = target.tolist() if isinstance(target, np.ndarray) else target
        if len(values) == 3 and all(type(v) is float or type(v) is int for v in values):
            try:
                x, y, z = (float(v) for v in values)
            except (TypeError, ValueError):
                pass  # let check_vector word the message
            else:
                if math.isfinite(x) and math.isfinite(y) and math.isfinite(z):
                    return np.array((x, y, z))
    arr = check_vector(target, 3, "target", hint="x, y, z in metres")
    if arr.ndim != 1:
        raise InvalidInputError(f"target must be one point (x, y, z), got shape {arr.shape}; use ik_batch")
    return arr


def start_configuration(crane: Crane, q0: Any) -> FloatArray:
    """``q0`` validated (home when None) and clipped into the limits: a start outside them is handled."""
    if q0 is None:
        return crane.home.copy()
    arr = crane.check_q(q0)
    if arr.ndim != 1:
        raise InvalidInputError(f"q0 must be one configuration of 7 values, got shape {arr.shape}")
    return crane.limits.clip(arr)


def finalize(crane: Crane, raw: IKResult, target: FloatArray, tol: float) -> IKResult:
    """Re-check a backend's answer by the closed-form FK and the joint limits."""
    reasons = []
    q = np.asarray(raw.q, dtype=np.float64)
    values = q.tolist() if q.shape == (7,) else []
    if len(values) != 7 or not math.isfinite(sum(values)):
        reasons.append(f"backend {raw.method} returned an invalid configuration")
        values = crane.home.tolist()
    # One pass: flag joints beyond the limits by more than LIMIT_TOL, and clip rounding noise (and, on
    # failure, gross violations) so that the returned q is always within the limits.
    inside = True
    clipped = []
    for v, lo, hi in zip(values, crane._lower, crane._upper, strict=True):
        if v < lo:
            inside = inside and v >= lo - LIMIT_TOL
            v = lo
        elif v > hi:
            inside = inside and v <= hi + LIMIT_TOL
            v = hi
        clipped.append(v)
    if not inside:
        violations = crane.limits.violations(np.array(values), tol=LIMIT_TOL)
        reasons.append(f"backend {raw.method} returned joints outside the limits: " + "; ".join(violations))
    values = clipped
    window = crane.spec.outer_boom_window
    if window is not None and raw.success and not reasons:  # a failure's q (often q0) is not an answer
        outside = outer_window_violation(values[1] + values[2], window, raw.method)
        if outside:
            reasons.append(outside)
    error = math.dist(crane.position(values).tolist(), target.tolist())
    success = bool(raw.success) and not reasons and error <= tol
    if not success and not reasons:
        reasons.append(raw.reason or f"the boom tip ends {error:.3g} m from the target (tolerance {tol:g} m)")
    return IKResult(q=np.array(values), success=success, position_error=error, method=raw.method,
                    iterations=raw.iterations, reason="" if success else " ".join(reasons),
                    target=target.copy())


def outer_window_violation(phi: float, window: tuple[float, float], method: str) -> str:
    """The sentence for an outer-boom angle ``phi`` = theta2 + theta3 [rad] outside ``window``; empty when inside.

    ``LIMIT_TOL`` of slack, as for the joint limits.
    """
    lo, hi = window
    if lo - LIMIT_TOL <= phi <= hi + LIMIT_TOL:
        return ""
    return (f"backend {method} returned the outer boom at {math.degrees(phi):.6g} deg from the vertical "
            f"(theta2 + theta3), outside the crane's outer-boom window [{math.degrees(lo):.6g}, "
            f"{math.degrees(hi):.6g}] deg; the numeric backends do not know the window, use method 'closed-form'")


def check_ik_tol(tol: Any) -> float:
    """An IK tolerance as a float; :class:`InvalidInputError` unless a positive finite number of metres."""
    if not (is_real(tol) and math.isfinite(tol) and tol > 0):
        raise InvalidInputError(f"tol must be a positive number of metres, got {tol!r}")
    return float(tol)


def solve(crane: Crane, target: Any, method: str = "closed-form", q0: Any = None, *, strict: bool = False,
          tol: float = DEFAULT_TOL, max_iter: int = DEFAULT_MAX_ITER, **options: Any) -> IKResult:
    """Validate, dispatch to ``method``, re-check: the general path of :meth:`Crane.ik`.

    ``Crane.ik`` tries :func:`solve_lean` first for the default closed form and comes here for
    everything else (other methods or options, unreachable targets, inputs the lean path does not take).
    """
    tol = check_ik_tol(tol)
    if isinstance(max_iter, bool) or not (isinstance(max_iter, (int, np.integer)) and max_iter > 0):
        raise InvalidInputError(f"max_iter must be a positive integer, got {max_iter!r}")
    max_iter = int(max_iter)
    backend = get_backend(method)
    point = check_target(target)
    start = start_configuration(crane, q0)
    raw = backend.solve(crane, point, start, tol=tol, max_iter=max_iter, **options)
    result = finalize(crane, raw, point, tol)
    if strict and not result.success:
        raise IKFailedError(result)
    return result


def solve_lean(crane: Crane, target: Any, q0: Any) -> IKResult | None:
    """The default closed form (policy "nearest", sequential telescoping) on plain Python floats, re-checked.

    The same answer as the general path of :func:`solve` (tests compare them), for the common call
    ``crane.ik(target)`` or ``crane.ik(target, q0=q)`` with a float64 ``(3,)`` array or a list or tuple
    of 3 floats, and ``q0`` None or 7 plain numbers: the input is checked by plain float tests, the
    solver is :func:`robocrane.kinematics.fast.solve_nearest` on the cached constants, and its answer
    is re-checked exactly as :func:`finalize` does (the joint limits with ``LIMIT_TOL``, clipping the
    rounding; the outer-boom window; the closed-form FK of equations 4-6, ``Crane._position_scalar``,
    within ``DEFAULT_TOL``). Returns None for anything else (other inputs, an unreachable target, a failed
    re-check): the general path then validates, words the reason or raises, as before.
    """
    if type(target) is np.ndarray:
        if target.shape != (3,) or target.dtype is not _FLOAT64:
            return None
        x, y, z = target.tolist()
    elif (type(target) is list or type(target) is tuple) and len(target) == 3:
        x, y, z = target
        if not (type(x) is float and type(y) is float and type(z) is float):
            return None
    else:
        return None
    if not math.isfinite(x + y + z):
        return None
    k = crane.__dict__.get(CACHE_ATTR) or constants(crane)
    lower, upper = crane._lower, crane._upper
    if q0 is None:
        start = k.extra.get("home") or k.extra.setdefault("home", tuple(crane.home.tolist()))
    else:
        values = crane.chain.as_single(q0)
        if values is None:
            return None
        start = [lo if v < lo else (hi if v > hi else v) for v, lo, hi in zip(values, lower, upper, strict=True)]
    found = fast.solve_nearest(k, x, y, z, start)
    if found is None:
        return None
    # The re-check of finalize, for a success: every joint within its limits (clipping the rounding).
    q: Sequence[float] = found
    t1, t2, t3, d4, d5, d6, d7 = found
    lo1, lo2, lo3, lo4, lo5, lo6, lo7 = lower
    hi1, hi2, hi3, hi4, hi5, hi6, hi7 = upper
    if not (lo1 <= t1 <= hi1 and lo2 <= t2 <= hi2 and lo3 <= t3 <= hi3 and lo4 <= d4 <= hi4 and lo5 <= d5 <= hi5
            and lo6 <= d6 <= hi6 and lo7 <= d7 <= hi7):
        q = [_clip_or_nan(v, lo, hi) for v, lo, hi in zip(found, lower, upper, strict=True)]
        t1, t2, t3, d4, d5, d6, d7 = q  # a NaN (beyond LIMIT_TOL) fails the FK test below
    window = crane.spec.outer_boom_window
    if window is not None and not window[0] - LIMIT_TOL <= t2 + t3 <= window[1] + LIMIT_TOL:
        return None
    error = math.dist(crane._position_scalar(t1, t2, t3, d4 + d5 + d6 + d7), (x, y, z))
    if not error <= DEFAULT_TOL:
        return None
    return IKResult.solved(q, (x, y, z), error, "closed-form")


def _clip_or_nan(value: float, lo: float, hi: float) -> float:
    """``value`` clipped into ``[lo, hi]`` when it overshoots by at most ``LIMIT_TOL``; NaN beyond."""
    if value < lo:
        return lo if value >= lo - LIMIT_TOL else math.nan
    if value > hi:
        return hi if value <= hi + LIMIT_TOL else math.nan
    return value


def start_configurations(crane: Crane, q0: Any, n: int) -> FloatArray:
    """Starts for ``n`` targets, ``(n, 7)``: ``q0`` of shape (7,) (shared) or (n, 7), validated and clipped.

    Home when None. A shared start is a read-only broadcast view (no copy of n rows).
    """
    if q0 is None:
        return np.broadcast_to(crane.home, (n, 7))
    arr = crane.check_q(q0)
    if arr.ndim == 1:
        return np.broadcast_to(crane.limits.clip(arr), (n, 7))
    if arr.shape != (n, 7):
        raise InvalidInputError(f"q0 must have shape (7,) or ({n}, 7) for {n} targets, got {arr.shape}")
    return crane.limits.clip(arr)


def finalize_batch(crane: Crane, raw: IKBatchResult, points: FloatArray, tol: float) -> IKBatchResult:
    """Vectorized :func:`finalize`: re-check every row by the closed-form FK and the joint limits."""
    q = np.asarray(raw.q, dtype=np.float64).reshape(-1, 7)
    finite = np.all(np.isfinite(q), axis=1)
    if not finite.all():
        q = np.where(finite[:, None], q, crane.home)
    lower, upper = crane.limits.lower, crane.limits.upper
    low, high = (q.min(axis=0), q.max(axis=0)) if len(q) else (lower, upper)
    if np.all(low >= lower - LIMIT_TOL) and np.all(high <= upper + LIMIT_TOL):
        inside = np.ones(len(q), dtype=bool)  # every row within the limits (column extremes say so)
    else:
        inside = crane.limits.contains(q, tol=LIMIT_TOL)
    if np.any(low < lower) or np.any(high > upper):  # rounding (or, on failure, gross) overshoots: clip them
        q = crane.limits.clip(q)
    diff = crane.position(q)
    diff -= points
    error = np.sqrt(np.einsum("ij,ij->i", diff, diff))
    window = crane.spec.outer_boom_window
    in_window = np.ones(len(q), dtype=bool)
    if window is not None:
        phi = q[:, 1] + q[:, 2]
        in_window = (phi >= window[0] - LIMIT_TOL) & (phi <= window[1] + LIMIT_TOL)
        in_window |= ~np.asarray(raw.success, dtype=bool)  # a failure's q (often q0) is not an answer
    success = np.asarray(raw.success, dtype=bool) & finite & inside & in_window & (error <= tol)
    reasons = [""] * len(success)
    for i in np.flatnonzero(~success).tolist():
        if not finite[i]:
            reasons[i] = f"backend {raw.method} returned an invalid configuration"
        elif not inside[i]:
            reasons[i] = (f"backend {raw.method} returned joints outside the limits: "
                          + "; ".join(crane.limits.violations(raw.q[i], tol=LIMIT_TOL)))
        elif not in_window[i] and window is not None:
            reasons[i] = outer_window_violation(float(q[i, 1] + q[i, 2]), window, raw.method)
        else:
            reasons[i] = raw.reasons[i] or f"the boom tip ends {error[i]:.3g} m from the target (tolerance {tol:g} m)"
    return IKBatchResult(q=q, success=success, position_error=error, reasons=tuple(reasons), method=raw.method)


def solve_batch(crane: Crane, targets: Any, method: str = "closed-form", q0: Any = None, *,
                tol: float = DEFAULT_TOL, **options: Any) -> IKBatchResult:
    """Solve many targets; the closed form is vectorized, other backends loop. See :meth:`Crane.ik_batch`.

    ``q0`` is one start for every target (shape (7,)) or one per target (shape (N, 7)).
    """
    tol = check_ik_tol(tol)
    points = check_vector(targets, 3, "targets", hint="an (N, 3) array of x, y, z in metres")
    if points.ndim != 2:
        raise InvalidInputError(f"targets must have shape (N, 3), got {points.shape}")
    starts = start_configurations(crane, q0, points.shape[0])
    backend = get_backend(method)
    batch = getattr(backend, "solve_batch", None)
    if batch is not None:
        return finalize_batch(crane, batch(crane, points, starts, tol=tol, **options), points, tol)
    results = [solve(crane, p, method, start, tol=tol, **options) for p, start in zip(points, starts, strict=True)]
    return IKBatchResult(
        q=np.array([r.q for r in results]).reshape(-1, 7),
        success=np.array([r.success for r in results], dtype=bool),
        position_error=np.array([r.position_error for r in results]),
        reasons=tuple(r.reason for r in results),
        method=method,
    )
