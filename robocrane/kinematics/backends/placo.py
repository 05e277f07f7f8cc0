"""The ``placo`` backend: placo's ``KinematicsSolver`` with a position task on the boom tip, stepped to convergence.

placo loads a robot from a URDF on disk, so the crane's URDF (:meth:`Crane.to_urdf`) is written once per
crane into a temporary directory that lives as long as the cached solver. The solver has the fixed base
masked, a soft position task on ``"boom_tip"`` and placo's joint-limit constraints enabled (``q + dq``
within the URDF limits, inside placo's own QP). One ``solve()`` is one step: placo's soft tasks never
report failure, so convergence is checked here, on placo's FK of the tip after ``update_kinematics()``.

The step size is bounded by placo's velocity-limit constraints, ``|dq_i| <= dt * v_max`` with every
``v_max = 1``, so that ``solver.dt`` is the trust-region radius [rad or m] of
:func:`robocrane.kinematics.backends._numeric.descend`. A step is computed with ``solve(False)``, tried
on the robot state, and kept only when it lowers the error; placo's integration of the step is a sum
for revolute and prismatic joints, so ``q + dq`` is exactly what ``solve(True)`` would have applied.
"""

from __future__ import annotations

import tempfile
import weakref
from pathlib import Path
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

#: The frame of the boom tip in the exported URDF.
TIP_FRAME = "boom_tip"
#: Size of placo's floating-base block in q (position + quaternion) and in dq (6 velocities).
_FBASE_Q, _FBASE_V = 7, 6
DEFAULTS: dict[str, Any] = {
    "max_step": 0.5,   # trust region per joint and iteration ([rad] or [m]), as solver.dt
    "restarts": DEFAULT_RESTARTS,
    "seed": DEFAULT_SEED,
}


def _import_placo() -> Any:
    try:
        import placo
    except ImportError as exc:  # pragma: no cover - a core dependency
        raise BackendUnavailableError("the placo IK backend needs placo: pip install placo") from exc
    return placo


class _PlacoSolver:
    """A placo robot loaded from the crane's URDF, its kinematics solver and the boom-tip position task."""

    def __init__(self, crane: Crane) -> None:
        placo = _import_placo()
        self._tmpdir = tempfile.TemporaryDirectory(prefix=f"robocrane-{crane.name}-")
        urdf = crane.to_urdf(Path(self._tmpdir.name) / f"{crane.name}.urdf")
        self.robot = placo.RobotWrapper(str(urdf), placo.Flags.ignore_collisions)
        self.joint_names = tuple(crane.joint_names)
        for name in self.joint_names:
            self.robot.set_velocity_limit(name, 1.0)
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.mask_fbase(True)
        self.solver.enable_joint_limits(True)
        self.solver.enable_velocity_limits(True)
        self.task = self.solver.add_position_task(TIP_FRAME, np.zeros(3))
        self.task.configure("boom_tip_position", "soft", 1.0)

    def set_q(self, q: FloatArray) -> None:
        """Put ``q`` into placo's state (after the floating base) and update its kinematics."""
        self.robot.state.q[_FBASE_Q:] = q
        self.robot.update_kinematics()

    def tip(self) -> FloatArray:
        """Boom-tip position [m] by placo's FK of the current state."""
        return np.array(self.robot.get_T_world_frame(TIP_FRAME)[:3, 3])


_solvers: weakref.WeakKeyDictionary[Crane, _PlacoSolver] = weakref.WeakKeyDictionary()


def placo_solver(crane: Crane) -> _PlacoSolver:
    """The cached placo solver of ``crane`` (its URDF written on first use)."""
    if crane not in _solvers:
        _solvers[crane] = _PlacoSolver(crane)
    return _solvers[crane]


class _PlacoStepModel:
    def __init__(self, cached: _PlacoSolver, target: FloatArray) -> None:
        self.cached, self.target = cached, target

    def error(self, q: FloatArray) -> float:
        self.cached.set_q(q)
        return float(np.linalg.norm(self.target - self.cached.tip()))

    def step(self, q: FloatArray, radius: float) -> tuple[FloatArray, float] | str:
        self.cached.set_q(q)
        self.cached.solver.dt = radius
        try:
            dq_full = self.cached.solver.solve(False)
        except RuntimeError as exc:  # placo raises on an infeasible or failed QP
            return f"placo's QP failed: {exc}"
        step = np.array(dq_full[_FBASE_V:], dtype=np.float64)
        # The task's A and b (updated by solve) are placo's linear model: A dq = b is the wanted step.
        residual = np.asarray(self.cached.task.b) - np.asarray(self.cached.task.A) @ dq_full
        return step, float(residual @ residual)

    def relax(self) -> bool:
        return False


class PlacoBackend:
    """placo's kinematics solver stepped to convergence; see the module docstring.

    Options: ``max_step`` (trust region [rad or m], default 0.5), ``restarts`` (seeded random restarts
    after ``q0``, default 8) and ``seed`` (default 0). ``max_iter`` bounds the steps of each start.
    """

    name = "placo"

    def solve(self, crane: Crane, target: FloatArray, q0: FloatArray, tol: float, max_iter: int,
              options: dict[str, Any]) -> IKResult:
        """Step placo's solver from ``q0`` (and the deterministic restarts) until within ``tol`` [m]."""
        opts = split_options(self.name, options, DEFAULTS)
        cached = placo_solver(crane)
        cached.task.target_world = np.asarray(target, dtype=np.float64)

        def local(start: FloatArray) -> LocalRun:
            return descend(_PlacoStepModel(cached, target), start, crane.limits, tol=tol, max_iter=max_iter,
                           max_step=opts["max_step"])

        return solve_with_restarts(crane, target, q0, local, method=self.name, tol=tol,
                                   restarts=opts["restarts"], seed=opts["seed"])
