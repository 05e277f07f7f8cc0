"""The IK interface: the backend protocol, the registry, and the dispatch behind ``Crane.ik``.

Every answer is re-checked by the closed-form FK, the joint limits and the outer-boom window
(:func:`robocrane.kinematics.closed_form.recheck`), whatever the backend says, so no backend can report
a silent out-of-limit or inaccurate success. The closed-form backend re-checks inside its own compiled
call (``rechecked = True``); the dispatcher re-checks every other backend's answer (:func:`finalize`).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from robocrane._checks import FloatArray, check_vector
from robocrane.errors import IKFailedError, InvalidInputError, UnknownBackendError
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics.arguments import (
    check_ik_tol,
    check_max_iter,
    check_target,
    start_configuration,
    start_configurations,
)
from robocrane.kinematics.backends import BACKENDS
from robocrane.kinematics.explain import verdict_reason
from robocrane.kinematics.result import IKBatchResult, IKResult

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["BACKENDS", "DEFAULT_MAX_ITER", "DEFAULT_TOL", "IKBackend", "LIMIT_TOL", "finalize", "finalize_batch",
           "get_backend", "solve", "solve_batch"]

#: Default success tolerance on the boom-tip position [m].
DEFAULT_TOL = 1e-6
#: Default iteration limit of the numeric backends.
DEFAULT_MAX_ITER = 200
#: Joint-limit tolerance when re-checking a backend's answer ([rad] or [m]); answers are clipped to the
#: limits when they overshoot by less than this (floating-point noise), and rejected otherwise.
LIMIT_TOL = cf.LIMIT_TOL


class IKBackend(Protocol):
    """What a backend implements. ``solve`` must not raise for an unreachable target: it returns a result."""

    name: str

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, tol: float, max_iter: int,
              options: dict[str, Any]) -> IKResult:
        """Solve for a boom-tip ``target`` [m] starting from ``q0`` (within limits); ``options``: the backend's own.

        ``target`` is the dispatcher's read-only float64 copy (:func:`check_target`): a result may keep it.

        Positional, the options as a dict: a call with ``**options`` costs half a microsecond (issue 13).
        """
        ...


_instances: dict[str, IKBackend] = {}


def get_backend(method: str) -> IKBackend:
    """The backend registered under ``method``.

    Raises:
        InvalidInputError: If ``method`` is not a string (listing the registered names).
        UnknownBackendError: Listing the registered names.
        BackendUnavailableError: If the backend's optional dependency is missing.
    """
    found = _instances.get(method) if type(method) is str else None
    if found is not None:
        return found
    if not isinstance(method, str):
        raise InvalidInputError(f"the IK method must be a name (str), one of: {', '.join(BACKENDS)}; got {method!r}")
    if method not in BACKENDS:
        raise UnknownBackendError(f"unknown IK method {method!r}; choose one of: {', '.join(BACKENDS)}")
    module_name, class_name = BACKENDS[method].split(":")
    cls = getattr(importlib.import_module(module_name), class_name)
    _instances[method] = cls()
    return _instances[method]


def finalize(crane: Crane, raw: IKResult, target: FloatArray, tol: float) -> IKResult:
    """Re-check a backend's answer by the closed-form FK, the joint limits and the outer-boom window."""
    q = np.asarray(raw.q, dtype=np.float64)
    if q.shape != (7,):
        q = np.full(7, np.nan)
    out = np.empty((1, 7))
    verdicts, errors = np.empty(1, dtype=np.int64), np.empty(1)
    cf.recheck_many(crane.geometry, target[None, :], q[None, :], out, verdicts, errors)
    out, verdict, error = out[0], int(verdicts[0]), float(errors[0])
    if verdict & cf.NOT_FINITE:  # an invalid answer: report the start instead
        out = crane.limits.clip(crane.home)
        error = float(np.linalg.norm(crane.position(out) - target))
    if verdict & cf.OUT_OF_WINDOW and not raw.success:
        verdict &= ~cf.OUT_OF_WINDOW  # a failure's q (often q0) is not an answer
    success = bool(raw.success) and verdict == 0 and error <= tol
    reason = ""
    if not success:
        reason = verdict_reason(crane, verdict, q, error, tol, raw.method) if verdict else ""
        reason = reason or raw.reason or f"the boom tip ends {error:.3g} m from the target (tolerance {tol:g} m)"
    return IKResult(q=out, success=success, position_error=error, method=raw.method, iterations=raw.iterations,
                    reason=reason, target=target)


def solve(crane: Crane, target: Any, method: str, q0: Any, strict: bool, options: dict[str, Any]) -> IKResult:
    """Validate, dispatch to ``method``, re-check: :meth:`Crane.ik` (``options`` are its keyword options).

    The arguments come positionally, the options as the dict ``Crane.ik`` received: a call with ``**options``
    costs more than half a microsecond at each of the two levels, a tenth of a closed-form solve (issue 13).
    """
    tol, max_iter = DEFAULT_TOL, DEFAULT_MAX_ITER
    if options:
        options = dict(options)
        tol = check_ik_tol(options.pop("tol", DEFAULT_TOL))
        max_iter = check_max_iter(options.pop("max_iter", DEFAULT_MAX_ITER))
    backend = get_backend(method)
    point = check_target(target)
    start = start_configuration(crane, q0)
    raw = backend.solve(crane, point, start, tol, max_iter, options)
    result = raw if getattr(backend, "rechecked", False) else finalize(crane, raw, point, tol)
    if strict and not result.success:
        raise IKFailedError(result)
    return result


def finalize_batch(crane: Crane, raw: IKBatchResult, points: FloatArray, tol: float) -> IKBatchResult:
    """:func:`finalize` of every row, compiled."""
    n = points.shape[0]
    q = np.asarray(raw.q, dtype=np.float64).reshape(-1, 7)
    out = np.empty((n, 7))
    verdict = np.empty(n, dtype=np.int64)
    error = np.empty(n)
    cf.recheck_many(crane.geometry, np.ascontiguousarray(points), q, out, verdict, error)
    raw_ok = np.asarray(raw.success, dtype=bool)
    verdict = np.where(raw_ok, verdict, verdict & ~cf.OUT_OF_WINDOW)
    invalid = (verdict & cf.NOT_FINITE) != 0
    if invalid.any():
        out[invalid] = crane.limits.clip(crane.home)
        error[invalid] = np.linalg.norm(crane.position(out[invalid]) - points[invalid], axis=1)
    success = raw_ok & (verdict == 0) & (error <= tol)
    reasons = [""] * n
    for i in np.flatnonzero(~success).tolist():
        text = verdict_reason(crane, int(verdict[i]), q[i], float(error[i]), tol, raw.method) if verdict[i] else ""
        reasons[i] = (text or raw.reasons[i]
                      or f"the boom tip ends {error[i]:.3g} m from the target (tolerance {tol:g} m)")
    return IKBatchResult(q=out, success=success, position_error=error, reasons=tuple(reasons), method=raw.method)


def solve_batch(crane: Crane, targets: Any, method: str = "closed-form", q0: Any = None, *,
                tol: float = DEFAULT_TOL, **options: Any) -> IKBatchResult:
    """Solve many targets; the closed form is compiled, other backends loop. See :meth:`Crane.ik_batch`.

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
        result: IKBatchResult = batch(crane, points, starts, tol=tol, **options)
        return result if getattr(backend, "rechecked", False) else finalize_batch(crane, result, points, tol)
    options = {**options, "tol": tol}
    results = [solve(crane, p, method, start, False, options) for p, start in zip(points, starts, strict=True)]
    return IKBatchResult(
        q=np.array([r.q for r in results]).reshape(-1, 7),
        success=np.array([r.success for r in results], dtype=bool),
        position_error=np.array([r.position_error for r in results]),
        reasons=tuple(r.reason for r in results),
        method=method,
    )
