"""Machinery shared by the numeric IK backends (``qp``, ``pinocchio``, ``placo``).

Each backend supplies a :class:`StepModel`: its own FK error and its own way of computing a step
(one QP, one damped least-squares solve, one placo ``solve()``). :func:`descend` iterates it from one
start under a monotone trust region, and :func:`solve_with_restarts` runs that local solve from a fixed
sequence of starts, keeping the first converged answer, or the best one.

The starts depend only on ``(crane, target, q0, restarts, seed)``, so a solve is reproducible
(issue 3: "deterministic restarts are fine; say how they are seeded"):

1. ``q0``, the caller's configuration (clipped into the limits by the dispatcher): when it converges,
   the answer stays on ``q0``'s branch, which keeps paths of targets continuous.
2. ``q0`` slewed to face the target: the slew turned by the azimuth between the boom tip and the
   target, taking of the in-limit equivalents (+-360 deg) the one nearest ``q0``'s slew (skipped when
   ``q0`` already faces it, or no equivalent is within the limits).
3. ``restarts`` configurations drawn uniformly within the limits by ``np.random.default_rng(seed)``,
   a generator created afresh for every solve (``seed`` defaults to 0), each slewed to face the target
   in the same way.

Facing the target is the one structural fact the seeds use (the slew is a rotation about the base's
vertical axis); everything else is the backend's own iteration.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from robocrane._checks import FloatArray, is_real
from robocrane.errors import InvalidInputError
from robocrane.kinematics.result import IKResult

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.dh.limits import JointLimits
    from robocrane.kinematics.crane import Crane

#: Default number of random restarts after the two structured starts.
DEFAULT_RESTARTS = 8
#: Default seed of the per-solve restart generator.
DEFAULT_SEED = 0
#: Radial distances below this [m] leave the slew of a seed as it is (the azimuth is undefined there).
_AZIMUTH_EPS_M = 1e-9
#: A local run has stalled when its error has not dropped by 1% over this many iterations ...
STALL_WINDOW = 20
#: ... or when its trust region has shrunk below this [rad or m] ...
MIN_RADIUS = 1e-12
#: ... or when the linear model predicts a reduction of the squared error below this fraction of it.
STATIONARY = 1e-12


@dataclass(frozen=True)
class LocalRun:
    """The outcome of one local solve from one start.

    Attributes:
        q: Final configuration [rad, m], shape ``(7,)``.
        error_m: Boom-tip distance to the target at ``q`` [m], by the backend's own FK.
        iterations: Iterations spent.
        note: Why the run stopped short ("stalled at ...", "QP infeasible"), empty when converged.
    """

    q: FloatArray
    error_m: float
    iterations: int
    note: str = ""


LocalSolve = Callable[[FloatArray], LocalRun]


class StepModel(Protocol):
    """What a numeric backend provides to :func:`descend`."""

    def error(self, q: FloatArray) -> float:
        """Boom-tip distance to the target at ``q`` [m], by the backend's own FK."""
        ...

    def step(self, q: FloatArray, radius: float) -> tuple[FloatArray, float] | str:
        """A step ``dq`` with ``|dq_i| <= radius`` that keeps ``q + dq`` within the limits, and the squared
        error [m^2] the backend's linear model predicts after it; or a sentence when no step was found."""
        ...

    def relax(self) -> bool:
        """Called when a run stalls: loosen a secondary objective and return True to go on, else False."""
        ...


def descend(model: StepModel, start: FloatArray, limits: JointLimits, *, tol: float, max_iter: int,
            max_step: float) -> LocalRun:
    """Iterate ``model``'s steps from ``start`` under a monotone trust region of the joint steps.

    A step is taken only when it lowers the error, or when ``q`` lies outside ``limits`` (the step back
    into them is always taken). The trust region ``radius`` (a box on each joint's step,
    [rad] or [m]) doubles, up to ``max_step``, after a step that reached the box and achieved at least
    3/4 of the predicted reduction, and shrinks 4-fold after one that achieved less than 1/4 (or raised
    the error). This stops the oscillation of full Gauss-Newton steps cut off at a box or a limit.
    ``max_iter`` counts step computations, taken or not.
    """
    q = start.copy()
    error = model.error(q)
    radius, history = max_step, [error]
    for it in range(1, max_iter + 1):
        if error <= tol:
            return LocalRun(q, error, it - 1)
        proposal = model.step(q, radius)
        if isinstance(proposal, str):
            return LocalRun(q, error, it, proposal)
        step, predicted_sq = proposal
        trial = q + step
        trial_error = model.error(trial)
        predicted = error**2 - predicted_sq
        ratio = (error**2 - trial_error**2) / predicted if predicted > 0.0 else -1.0
        if ratio < 0.25:
            radius *= 0.25
        elif ratio > 0.75 and float(np.max(np.abs(step))) >= 0.99 * radius:
            radius = min(2.0 * radius, max_step)
        if trial_error < error or not limits.contains(q):
            q, error = trial, trial_error
        history.append(error)
        stationary = predicted <= STATIONARY * error**2  # no descent direction left within the limits
        if stationary or radius < MIN_RADIUS or (len(history) > STALL_WINDOW
                                                 and error > 0.99 * history[-1 - STALL_WINDOW]):
            if not model.relax():
                return LocalRun(q, error, it, f"stalled {error:.3g} m from the target")
            radius, history = max_step, [error]
    return LocalRun(q, error, max_iter, "" if error <= tol else f"stopped after max_iter = {max_iter} iterations")


def split_options(method: str, options: dict[str, Any], defaults: dict[str, Any]) -> dict[str, Any]:
    """``defaults`` updated by ``options``, or :class:`InvalidInputError` on an unknown option name.

    Numeric options must be finite non-negative numbers (``max_step`` positive); ``restarts`` and ``seed``
    non-negative integers.
    """
    unknown = sorted(set(options) - set(defaults))
    if unknown:
        raise InvalidInputError(f"unknown option(s) {', '.join(map(repr, unknown))} for IK method {method!r}; "
                                f"it takes: {', '.join(sorted(defaults))}")
    merged = {**defaults, **options}
    for name in ("restarts", "seed"):
        value = merged.get(name)
        if name in merged and not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= 0):
            raise InvalidInputError(f"{name} must be a non-negative integer, got {value!r}")
    for name, value in merged.items():
        if name in ("restarts", "seed") or isinstance(defaults[name], (str, bool)):
            continue
        if not (is_real(value) and math.isfinite(value) and value >= 0):
            raise InvalidInputError(f"option {name!r} of IK method {method!r} must be a non-negative number, "
                                    f"got {value!r}")
        if name == "max_step" and value == 0:
            raise InvalidInputError(f"option 'max_step' of IK method {method!r} must be positive [rad or m], got 0")
    for name in ("restarts", "seed"):
        if name in merged:
            merged[name] = int(merged[name])
    return merged


def face_target(crane: Crane, q: FloatArray, target: FloatArray) -> FloatArray | None:
    """``q`` with the slew turned so the boom tip's azimuth equals the target's, or None.

    Of the slew angles that do so (+-360 deg apart), the in-limit one nearest ``q``'s slew is taken;
    None when none lies within the slew limits or an azimuth is undefined (on the slew axis).
    """
    tip = crane.position(q)
    if math.hypot(tip[0], tip[1]) < _AZIMUTH_EPS_M or math.hypot(target[0], target[1]) < _AZIMUTH_EPS_M:
        return None
    turn = math.atan2(target[1], target[0]) - math.atan2(tip[1], tip[0])
    lower, upper = float(crane.limits.lower[0]), float(crane.limits.upper[0])
    slews = [q[0] + turn + k * 2.0 * math.pi for k in (-2, -1, 0, 1, 2)]
    legal = [s for s in slews if lower <= s <= upper]
    if not legal:
        return None
    out = q.copy()
    out[0] = min(legal, key=lambda s: abs(s - q[0]))
    return out


def start_configurations(crane: Crane, target: FloatArray, q0: FloatArray, restarts: int,
                         seed: int) -> Iterator[tuple[str, FloatArray]]:
    """The starts of a solve, in order, each labelled: see the module docstring."""
    yield "q0", q0
    facing = face_target(crane, q0, target)
    if facing is not None and abs(facing[0] - q0[0]) > 1e-12:
        yield "q0 facing the target", facing
    rng = np.random.default_rng(seed)
    for k in range(restarts):
        q = crane.random_configurations(1, rng)[0]
        turned = face_target(crane, q, target)
        yield f"random start {k + 1}", q if turned is None else turned


def solve_with_restarts(crane: Crane, target: FloatArray, q0: FloatArray, local: LocalSolve, *, method: str,
                        tol: float, restarts: int, seed: int) -> IKResult:
    """Run ``local`` from each start until one converges (error <= ``tol``); else return the best run.

    The result's ``iterations`` counts every iteration of every start. On failure its ``reason`` names
    the starts tried and the closest approach, since a numeric solver cannot prove a target unreachable.
    """
    best = LocalRun(q0.copy(), math.inf, 0)
    total = 0
    labels: list[str] = []
    for label, start in start_configurations(crane, target, q0, restarts, seed):
        run = local(start)
        labels.append(label)
        total += run.iterations
        if run.error_m < best.error_m:
            best = run
        if run.error_m <= tol:
            return IKResult(q=run.q.copy(), success=True, position_error=run.error_m, method=method,
                            iterations=total, target=target.copy())
    randoms = sum(label.startswith("random") for label in labels)
    tried = ", ".join(label for label in labels if not label.startswith("random"))
    if randoms:
        tried += f" and {randoms} random starts (seed {seed})"
    reason = (f"{method} did not converge from {len(labels)} starts ({tried}): the boom tip came no closer "
              f"than {best.error_m:.4g} m to the target (tolerance {tol:g} m)")
    if best.note:
        reason += f"; that run {best.note}"
    return IKResult(q=best.q.copy(), success=False, position_error=best.error_m, method=method,
                    iterations=total, reason=reason, target=target.copy())
