"""The ``pinocchio`` backend: closed-loop IK (CLIK) on the ``pinocchio.Model`` of the crane, with its joint limits.

Pinocchio's configuration vector equals robocrane's ``q`` (see :meth:`Crane.to_pinocchio`), and the boom
tip is its frame ``"boom_tip"``. Each iteration runs Pinocchio's forward kinematics and frame Jacobian
(``computeFrameJacobian`` in ``LOCAL_WORLD_ALIGNED``, whose first three rows map joint rates to the
tip's linear velocity in the base frame) and takes the damped least-squares step of the CLIK loop,

    dq_F = J_F^T (J_F J_F^T + lambda I)^-1 e,    lambda = damping_min + damping |e|^2,

over the *free* joints ``F``; the model's position limits (``lowerPositionLimit``/``upperPositionLimit``)
enter as an active set: a joint on a limit whose step would push it outward is frozen and the step is
recomputed without it. The step is then scaled as a whole (its direction kept) to the trust region
and to the first limit it would cross, so no joint is clamped after the step. The model and its data
are built once per crane and cached.
"""

from __future__ import annotations

import weakref
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import BackendUnavailableError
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
    from robocrane.kinematics.crane import Crane

#: The frame of the boom tip in the exported model.
TIP_FRAME = "boom_tip"
DEFAULTS: dict[str, Any] = {
    "damping": 1e-2,       # [1/m^2]: lambda grows with |e|^2 far from the target
    "damping_min": 1e-9,   # floor of lambda at the solution
    "max_step": 0.5,       # trust region per joint and iteration ([rad] or [m])
    "restarts": DEFAULT_RESTARTS,
    "seed": DEFAULT_SEED,
}
#: A joint closer than this to a limit ([rad] or [m]) counts as on it.
_ON_LIMIT = 1e-12


class _PinocchioModel:
    """The crane's ``pinocchio.Model``, its ``Data``, the tip frame id and the limits as arrays."""

    def __init__(self, crane: Crane) -> None:
        self.pin = _import_pinocchio()
        self.model = crane.to_pinocchio()
        self.data = self.model.createData()
        self.frame_id = self.model.getFrameId(TIP_FRAME)
        self.lower = np.array(self.model.lowerPositionLimit, dtype=np.float64)
        self.upper = np.array(self.model.upperPositionLimit, dtype=np.float64)

    def position(self, q: FloatArray) -> FloatArray:
        """Boom-tip position [m] by Pinocchio's forward kinematics."""
        self.pin.forwardKinematics(self.model, self.data, q)
        return np.array(self.pin.updateFramePlacement(self.model, self.data, self.frame_id).translation)

    def jacobian(self, q: FloatArray) -> FloatArray:
        """3x7 linear part of the tip frame's Jacobian in the base-aligned frame."""
        full = self.pin.computeFrameJacobian(self.model, self.data, q, self.frame_id,
                                             self.pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        return np.array(full[:3])


_models: weakref.WeakKeyDictionary[Crane, _PinocchioModel] = weakref.WeakKeyDictionary()


def _import_pinocchio() -> Any:
    try:
        import pinocchio
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise BackendUnavailableError("the pinocchio IK backend needs Pinocchio: pip install pin") from exc
    return pinocchio


def pinocchio_model(crane: Crane) -> _PinocchioModel:
    """The cached Pinocchio model of ``crane`` (built on first use)."""
    if crane not in _models:
        _models[crane] = _PinocchioModel(crane)
    return _models[crane]


def dls_step(jac: FloatArray, error: FloatArray, q: FloatArray, lower: FloatArray, upper: FloatArray,
             lam: float) -> FloatArray:
    """Damped least-squares step over the joints not held by a limit (the active set described above).

    Returns ``dq`` (zero on frozen joints), before scaling to the trust region and limits.
    """
    free = np.ones(q.shape[0], dtype=bool)
    dq = np.zeros(q.shape[0])
    for _ in range(q.shape[0]):
        jf = jac[:, free]
        gram = jf @ jf.T
        gram[np.diag_indices(gram.shape[0])] += lam
        dq[:] = 0.0
        dq[free] = jf.T @ np.linalg.solve(gram, error)
        outward = free & (((q <= lower + _ON_LIMIT) & (dq < 0.0)) | ((q >= upper - _ON_LIMIT) & (dq > 0.0)))
        if not outward.any():
            break
        free &= ~outward
        if not free.any():
            dq[:] = 0.0
            break
    return dq


def scale_into_limits(q: FloatArray, dq: FloatArray, lower: FloatArray, upper: FloatArray,
                      radius: float) -> FloatArray:
    """``dq`` scaled as a whole so that ``|dq_i| <= radius`` and ``q + dq`` stays within the limits."""
    largest = float(np.max(np.abs(dq)))
    scale = 1.0 if largest <= radius else radius / largest
    with np.errstate(divide="ignore", invalid="ignore"):
        room = np.where(dq > 0.0, (upper - q) / dq, np.where(dq < 0.0, (lower - q) / dq, np.inf))
    scale = min(scale, float(np.min(np.maximum(room, 0.0))))
    return dq * scale


class _CLIKStepModel:
    def __init__(self, cached: _PinocchioModel, target: FloatArray, damping: float, damping_min: float) -> None:
        self.cached, self.target, self.damping, self.damping_min = cached, target, damping, damping_min

    def error(self, q: FloatArray) -> float:
        return float(np.linalg.norm(self.target - self.cached.position(q)))

    def step(self, q: FloatArray, radius: float) -> tuple[FloatArray, float] | str:
        error = self.target - self.cached.position(q)
        jac = self.cached.jacobian(q)
        lam = self.damping_min + self.damping * float(error @ error)
        raw = dls_step(jac, error, q, self.cached.lower, self.cached.upper, lam)
        step = scale_into_limits(q, raw, self.cached.lower, self.cached.upper, radius)
        predicted = error - jac @ step
        return step, float(predicted @ predicted)

    def relax(self) -> bool:
        return False


class PinocchioBackend:
    """CLIK on Pinocchio with limit-aware damped least-squares steps; see the module docstring.

    Options: ``damping``, ``damping_min``, ``max_step`` (as in the ``qp`` backend), ``restarts`` (seeded
    random restarts after ``q0``, default 8) and ``seed`` (default 0). ``max_iter`` bounds each start.
    """

    name = "pinocchio"

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, tol: float, max_iter: int,
              options: dict[str, Any]) -> IKResult:
        """Iterate CLIK steps from ``q0`` (and the deterministic restarts) until within ``tol`` [m]."""
        opts = split_options(self.name, options, DEFAULTS)
        cached = pinocchio_model(crane)

        def local(start: FloatArray) -> LocalRun:
            model = _CLIKStepModel(cached, target, opts["damping"], opts["damping_min"])
            return descend(model, start, crane.limits, tol=tol, max_iter=max_iter, max_step=opts["max_step"])

        return solve_with_restarts(crane, target, q0, local, method=self.name, tol=tol,
                                   restarts=opts["restarts"], seed=opts["seed"])
