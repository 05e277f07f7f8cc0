"""The ``qp`` backend: differential IK, one quadratic program per iteration, solved by DAQP through qpsolvers.

Each iteration at configuration ``q`` solves, for the step ``dq`` (7 values, [rad] and [m]),

    minimize    1/2 |J dq - e|^2 + 1/2 lambda |dq|^2 + 1/2 w |N (q + dq - q0)|^2
    subject to  lb <= dq <= ub,

with ``e = target - p(q)`` the boom-tip error [m], ``J`` the analytic 3x7 position Jacobian of the
closed-form FK, ``lambda = damping_min + damping |e|^2`` (Levenberg-Marquardt damping that vanishes at
the solution, so the last iterations are Gauss-Newton steps and converge quadratically), and ``N = I -
J^+ J`` the projector onto the task's null space. Projecting the posture term toward ``q0`` into that
null space is what lets the iteration converge to the target *exactly*: at a fixed point ``J^T e`` (in
the row space of ``J``) must equal ``w N (q - q0)`` (in its null space), so both vanish, whereas an
unprojected posture term leaves a residual proportional to ``w |q - q0|``.

The joint limits live in the QP as bounds on the step, ``lower - q <= dq <= upper - q``, intersected with a
trust region ``|dq_i| <= radius``; the step is applied as it comes, never clamped afterwards (issue 3:
clamping after the step is the classic cause of joint flips near limits). A start outside the limits
keeps the QP feasible: where the trust region and the limit interval do not meet, the bound collapses
to the nearest end of the limit interval, so that joint steps back onto its limit. The radius is
adapted by :func:`robocrane.kinematics.backends._numeric.descend` (steps are kept only when they lower
the error), and the restarts are those of :func:`~robocrane.kinematics.backends._numeric.solve_with_restarts`.

Solver: DAQP, a dual active-set method written for small dense QPs. This QP has 7 variables and only box
constraints: an active-set method returns the exact optimum with the active bounds met exactly (with
its primal tolerance set to 1e-12), while proxsuite's proxqp, an augmented-Lagrangian method, stops at a
tolerance and costs several times more per call at this size (benchmarks/bench_ik.py measures both).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import BackendUnavailableError, InvalidInputError
from robocrane.kinematics.backends._numeric import (
    DEFAULT_RESTARTS,
    DEFAULT_SEED,
    LocalRun,
    descend,
    solve_with_restarts,
    split_options,
)
from robocrane.kinematics.result import IKResult

if TYPE_CHECKING:  # pragma: no cover
    import qpsolvers

    from robocrane.kinematics.crane import Crane

#: The QP solver used through qpsolvers (see the module docstring for why).
QP_SOLVER = "daqp"


@dataclass(frozen=True)
class QPSettings:
    """The tuning of the ``qp`` backend (each field is also a keyword option of ``Crane.ik``).

    Attributes:
        damping: Scale of the Levenberg-Marquardt damping ``lambda = damping_min + damping |e|^2`` [1/m^2].
        damping_min: Floor of ``lambda``; keeps the QP strictly convex at singular configurations.
        posture_weight: Weight ``w`` of the null-space posture term toward ``q0``.
        posture_fade_m: Below this error [m] the posture term is dropped. With a joint on a bound the
            null space of the free joints differs from that of ``J``, and the posture term could then
            hold the tip off the target; within this distance only Gauss-Newton steps remain.
        max_step: Trust region per joint and iteration [rad or m].
    """

    damping: float = 1e-2
    damping_min: float = 1e-9
    posture_weight: float = 1e-4
    posture_fade_m: float = 1e-3
    max_step: float = 0.5


DEFAULTS: dict[str, Any] = {**asdict(QPSettings()), "restarts": DEFAULT_RESTARTS, "seed": DEFAULT_SEED}
#: DAQP's primal feasibility tolerance: the default (1e-6) would let a step cross a limit by up to that.
_DAQP_SETTINGS = {"primal_tol": 1e-12}


def _qpsolvers() -> Any:
    try:
        import qpsolvers
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise BackendUnavailableError("the qp IK backend needs qpsolvers and daqp: pip install qpsolvers daqp") from exc
    if QP_SOLVER not in qpsolvers.available_solvers:  # pragma: no cover - a core dependency
        raise BackendUnavailableError(f"the qp IK backend needs the {QP_SOLVER} QP solver: pip install {QP_SOLVER}")
    return qpsolvers


def position_jacobian(crane: Crane, q: FloatArray) -> FloatArray:
    """Analytic 3x7 Jacobian of the boom-tip position of equations 4-6 [m/rad, m/m].

    With ``r = D sin(t2 + t3) + l3 cos(t2)`` the radial distance and ``D = d4 + ... + d7``:
    ``p = (cos(t1) r, sin(t1) r, D cos(t2 + t3) + l1 - l3 sin(t2))``; the four telescopes share one column.
    """
    t1, t2, t23 = q[0], q[1], q[1] + q[2]
    ext = float(q[3] + q[4] + q[5] + q[6])
    c1, s1, c23, s23 = math.cos(t1), math.sin(t1), math.cos(t23), math.sin(t23)
    radial = ext * s23 + crane.l3 * math.cos(t2)
    dr_dt2 = ext * c23 - crane.l3 * math.sin(t2)
    jac = np.empty((3, 7))
    jac[:, 0] = (-s1 * radial, c1 * radial, 0.0)
    jac[:, 1] = (c1 * dr_dt2, s1 * dr_dt2, -ext * s23 - crane.l3 * math.cos(t2))
    jac[:, 2] = (c1 * ext * c23, s1 * ext * c23, -ext * s23)
    jac[:, 3:] = np.array([[c1 * s23], [s1 * s23], [c23]])
    return jac


def null_space_projector(jac: FloatArray) -> FloatArray:
    """``N = I - J^T (J J^T + eps I)^-1 J``: the projector onto the null space of the 3x7 ``jac``.

    ``eps`` (1e-12 of the trace of ``J J^T``) only keeps the 3x3 solve defined at a singular configuration
    (boom tip on the slew axis), where ``N`` then also passes the lost task direction.
    """
    gram = jac @ jac.T
    gram[np.diag_indices(3)] += 1e-12 * float(np.trace(gram)) + 1e-300
    return np.eye(jac.shape[1]) - jac.T @ np.linalg.solve(gram, jac)


def step_bounds(crane: Crane, q: FloatArray, max_step: float) -> tuple[FloatArray, FloatArray]:
    """Bounds on the step: the joint limits ``lower - q <= dq <= upper - q`` within the trust region.

    Always ``lb <= ub``, also when ``q`` is outside the limits (then the joint is sent back to them).
    """
    to_lower = crane.limits.lower - q
    to_upper = crane.limits.upper - q
    # clip(+-max_step, to_lower, to_upper), written out: np.clip costs more than the QP at this size.
    lb = np.minimum(np.maximum(to_lower, -max_step), to_upper)
    ub = np.maximum(np.minimum(to_upper, max_step), to_lower)
    return lb, ub


def build_problem(crane: Crane, q: Any, target: Any, q0: Any = None, **options: Any) -> qpsolvers.Problem:
    """The QP of one iteration at configuration ``q``, as a ``qpsolvers.Problem`` for inspection.

    Args:
        crane: The crane.
        q: Current configuration [rad, m], shape ``(7,)``; may lie outside the limits.
        target: Boom-tip target (x, y, z) [m].
        q0: Posture reference [rad, m] (home when None).
        **options: Fields of :class:`QPSettings` (``damping``, ``damping_min``, ``posture_weight``,
            ``posture_fade_m``, ``max_step``); ``max_step`` is the trust-region radius of this QP.

    Returns:
        ``Problem(P, q, lb=..., ub=...)`` in qpsolvers' form ``min 1/2 x^T P x + q^T x`` over ``x = dq``;
        solve it with ``qpsolvers.solve_problem(problem, solver="daqp")``.

    Raises:
        InvalidInputError: On malformed ``q``, ``target``, ``q0`` or options.
    """
    from robocrane.kinematics.arguments import check_target

    qs = _qpsolvers()
    q_arr = _one_configuration(crane, q, "q")
    point = check_target(target)
    ref = crane.home.copy() if q0 is None else _one_configuration(crane, q0, "q0")
    fields = {name: value for name, value in DEFAULTS.items() if name not in ("restarts", "seed")}
    settings = QPSettings(**split_options("qp", options, fields))
    hessian, gradient, lb, ub, _, _ = qp_terms(crane, q_arr, point, ref, settings)
    return qs.Problem(hessian, gradient, lb=lb, ub=ub)


def _one_configuration(crane: Crane, q: Any, what: str) -> FloatArray:
    arr = crane.check_q(q)
    if arr.shape != (7,):
        raise InvalidInputError(f"{what} must be one configuration of 7 values, got shape {arr.shape}")
    return arr


def qp_terms(crane: Crane, q: FloatArray, target: FloatArray, q0: FloatArray,
             settings: QPSettings) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(P, c, lb, ub, J, e)``: the QP ``min 1/2 dq^T P dq + c^T dq, lb <= dq <= ub`` with its Jacobian and error."""
    error = target - crane.position(q)
    jac = position_jacobian(crane, q)
    sq_error = float(error @ error)
    lam = settings.damping_min + settings.damping * sq_error
    hessian = jac.T @ jac
    hessian[np.diag_indices(7)] += lam
    gradient = -jac.T @ error
    if settings.posture_weight > 0.0 and sq_error > settings.posture_fade_m**2:
        null = null_space_projector(jac)
        hessian += settings.posture_weight * null
        gradient += settings.posture_weight * (null @ (q - q0))
    lb, ub = step_bounds(crane, q, settings.max_step)
    return hessian, gradient, lb, ub, jac, error


class QPBackend:
    """Differential IK with one DAQP-solved QP per iteration; see the module docstring.

    Options (keywords of ``Crane.ik(..., method="qp")``): the fields of :class:`QPSettings`,
    ``restarts`` (seeded random restarts after ``q0``, default 8) and ``seed`` (of the restart generator,
    default 0); see :mod:`robocrane.kinematics.backends._numeric`. ``max_iter`` bounds each start.
    """

    name = "qp"

    def build_problem(self, crane: Crane, q: Any, target: Any, q0: Any = None, **options: Any) -> qpsolvers.Problem:
        """See :func:`build_problem`."""
        return build_problem(crane, q, target, q0, **options)

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, tol: float, max_iter: int,
              options: dict[str, Any]) -> IKResult:
        """Iterate QPs from ``q0`` (and the deterministic restarts) until the tip is within ``tol`` [m]."""
        opts = split_options(self.name, options, DEFAULTS)
        restarts, seed = opts.pop("restarts"), opts.pop("seed")
        settings = QPSettings(**opts)
        qs = _qpsolvers()

        def local(start: FloatArray) -> LocalRun:
            model = _QPStepModel(qs, crane, target, q0, settings)
            return descend(model, start, crane.limits, tol=tol, max_iter=max_iter, max_step=settings.max_step)

        return solve_with_restarts(crane, target, q0, local, method=self.name, tol=tol, restarts=restarts, seed=seed)


class _QPStepModel:
    """One QP per step (see :func:`build_problem`); a stall drops the posture term (see :class:`QPSettings`)."""

    def __init__(self, qs: Any, crane: Crane, target: FloatArray, q0: FloatArray, settings: QPSettings) -> None:
        self.qs, self.crane, self.target, self.q0, self.settings = qs, crane, target, q0, settings

    def error(self, q: FloatArray) -> float:
        return float(np.linalg.norm(self.target - self.crane.position(q)))

    def step(self, q: FloatArray, radius: float) -> tuple[FloatArray, float] | str:
        terms = qp_terms(self.crane, q, self.target, self.q0, replace(self.settings, max_step=radius))
        hessian, gradient, lb, ub, jac, error = terms
        solution = self.qs.solve_problem(self.qs.Problem(hessian, gradient, lb=lb, ub=ub), solver=QP_SOLVER,
                                         **_DAQP_SETTINGS)
        if not solution.found or solution.x is None:
            return f"the {QP_SOLVER} QP solver found no step"
        step = np.asarray(solution.x, dtype=np.float64)
        model = error - jac @ step
        return step, float(model @ model)

    def relax(self) -> bool:
        if self.settings.posture_weight == 0.0:
            return False
        self.settings = replace(self.settings, posture_weight=0.0)
        return True
