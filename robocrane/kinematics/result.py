"""The one result type of every IK backend."""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError

_PACK_Q = struct.Struct("7d").pack
_PACK_TARGET = struct.Struct("3d").pack
_array = np.frombuffer  # float64 by default; read-only over bytes
_set = object.__setattr__  # the frozen dataclass refuses its own __setattr__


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

    The constructor stores read-only float64 copies of ``q`` and ``target`` (array-likes accepted).

    Raises:
        InvalidInputError: When ``q`` or ``target`` is not numeric.
    """

    q: FloatArray
    success: bool
    position_error: float
    method: str
    iterations: int = 0
    reason: str = ""
    target: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        # Read-only float64 copies: the caller's arrays stay writable and unchanged.
        for name in ("q", "target"):
            value = getattr(self, name)
            try:
                arr = np.array(value, dtype=np.float64)
            except (TypeError, ValueError) as exc:
                raise InvalidInputError(f"IKResult {name} must be numeric, got {value!r}") from exc
            arr.setflags(write=False)
            _set(self, name, arr)

    def __bool__(self) -> bool:
        return self.success

    @classmethod
    def solved(cls, q: Sequence[float], target: Sequence[float], position_error: float, method: str) -> IKResult:
        """A successful result from plain floats: 7 joint values [rad, m] and the target (x, y, z) [m].

        The lean path of ``Crane.ik`` (:func:`robocrane.kinematics.ik.solve`): the same fields as the
        constructor gives (``iterations`` 0, ``reason`` empty), with ``q`` and ``target`` read-only
        float64 arrays viewing immutable bytes (their WRITEABLE flag cannot be set back), built
        without the dataclass machinery (a few hundred nanoseconds instead of about two microseconds);
        ``target`` is built on first access.
        """
        result = object.__new__(cls)
        _set(result, "__dict__", {"q": _array(_PACK_Q(*q)), "success": True, "position_error": position_error,
                                  "method": method, "iterations": 0, "reason": "", "_target": tuple(target)})
        return result

    def __getattr__(self, name: str) -> FloatArray:
        # Only for results of ``solved``: their ``target`` array is built on first access (most callers
        # read only ``q``), from the floats kept under ``_target``; every other missing name is an error.
        found = self.__dict__.get("_target") if name == "target" else None
        if found is None:
            raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")
        array: FloatArray = _array(_PACK_TARGET(*found))
        self.__dict__["target"] = array
        return array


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
