"""Joint limits as arrays, with checks that name the offending joint."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_vector
from robocrane.errors import JointLimitError


def format_joint_value(value: float, kind: str) -> str:
    """A joint value for humans: degrees for revolute joints, metres for prismatic ones."""
    if kind == "revolute":
        return f"{math.degrees(value):.4g} deg"
    return f"{value:.4g} m"


@dataclass(frozen=True)
class JointLimits:
    """Lower and upper limits of the movable joints, in SI units ([rad] or [m]).

    Attributes:
        lower: Array of shape ``(n,)``.
        upper: Array of shape ``(n,)``.
        names: Joint names, in order.
        kinds: "revolute" or "prismatic" per joint.
    """

    lower: FloatArray
    upper: FloatArray
    names: tuple[str, ...]
    kinds: tuple[str, ...]

    def __post_init__(self) -> None:
        self.lower.setflags(write=False)
        self.upper.setflags(write=False)

    @property
    def size(self) -> int:
        """Number of joints."""
        return len(self.names)

    def contains(self, q: Any, *, tol: float = 0.0) -> np.ndarray:
        """Boolean array of shape ``q.shape[:-1]``: True where every joint is within limits (+ ``tol``)."""
        arr = np.asarray(q, dtype=np.float64)
        ok = (arr >= self.lower - tol) & (arr <= self.upper + tol)
        return np.asarray(np.all(ok, axis=-1))

    def violations(self, q: Any, *, tol: float = 0.0) -> list[str]:
        """Sentences naming each joint of one configuration that is out of limits, and by how much."""
        arr = check_vector(q, self.size, "q", hint=", ".join(self.names))
        out = []
        for i, value in enumerate(arr.reshape(-1, self.size)[0] if arr.ndim > 1 else arr):
            lo, hi, kind = self.lower[i], self.upper[i], self.kinds[i]
            if value < lo - tol:
                out.append(f"joint {self.names[i]} = {format_joint_value(value, kind)} is below its lower limit "
                           f"{format_joint_value(lo, kind)} by {format_joint_value(lo - value, kind)}")
            elif value > hi + tol:
                out.append(f"joint {self.names[i]} = {format_joint_value(value, kind)} is above its upper limit "
                           f"{format_joint_value(hi, kind)} by {format_joint_value(value - hi, kind)}")
        return out

    def check(self, q: Any, *, tol: float = 0.0) -> FloatArray:
        """Return ``q`` as float64 if every configuration is within limits, else raise.

        Raises:
            InvalidInputError: On wrong shapes or non-finite values.
            JointLimitError: Naming the first joint out of limits, its value and the limit.
        """
        arr = check_vector(q, self.size, "q", hint=", ".join(self.names))
        flat = arr.reshape(-1, self.size)
        bad = ~((flat >= self.lower - tol) & (flat <= self.upper + tol))
        if bad.any():
            row, col = (int(i) for i in np.argwhere(bad)[0])
            value = float(flat[row, col])
            message = self.violations(flat[row], tol=tol)[0]
            if flat.shape[0] > 1:
                message = f"configuration {row}: {message}"
            raise JointLimitError(message, joint=self.names[col], value=value,
                                  lower=float(self.lower[col]), upper=float(self.upper[col]))
        return arr

    def clip(self, q: Any) -> FloatArray:
        """``q`` clipped into the limits (for display and seeding, never for solver steps)."""
        return np.clip(np.asarray(q, dtype=np.float64), self.lower, self.upper)
