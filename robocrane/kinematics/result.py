"""The one result type of every IK backend."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from robocrane._checks import FloatArray


@dataclass(frozen=True)
class IKResult:
    """The outcome of one inverse-kinematics solve.

    Attributes:
        q: Joint configuration [rad, m], shape ``(7,)``; always finite and within the joint limits
            (on failure: the best configuration found, or the start).
        success: True when the closed-form FK of ``q`` is within the tolerance of the target.
        position_error: Distance from FK(q) to the target [m], computed by robocrane's closed-form FK.
        method: Name of the backend that produced ``q``.
        iterations: Solver iterations (0 for the closed form).
        reason: Empty on success; otherwise a sentence saying why the target was not reached.
        target: The requested boom-tip position [m], shape ``(3,)``.
    """

    q: FloatArray
    success: bool
    position_error: float
    method: str
    iterations: int = 0
    reason: str = ""
    target: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        self.q.setflags(write=False)
        self.target.setflags(write=False)

    def __bool__(self) -> bool:
        return self.success


@dataclass(frozen=True)
class IKBatchResult:
    """Results of :meth:`Crane.ik_batch`, as arrays.

    Attributes:
        q: ``(N, 7)`` configurations.
        success: ``(N,)`` booleans.
        position_error: ``(N,)`` distances [m].
        reasons: ``N`` strings, empty where solved.
        method: Backend name.
    """

    q: FloatArray
    success: np.ndarray
    position_error: FloatArray
    reasons: tuple[str, ...]
    method: str

    def __len__(self) -> int:
        return int(self.success.shape[0])
