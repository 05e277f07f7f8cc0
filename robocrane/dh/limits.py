"""Joint limits as arrays, with checks that name the offending joint."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from robocrane._checks import FloatArray, as_real_array, check_tol, check_vector
from robocrane.errors import InvalidInputError, JointLimitError

#: The joint kinds that have limits (fixed links have no variable).
LIMITED_KINDS = ("revolute", "prismatic")


def format_joint_value(value: float, kind: str) -> str:
    """A joint value for humans: degrees for revolute joints, metres for prismatic ones."""
    if kind == "revolute":
        return f"{math.degrees(value):.4g} deg"
    return f"{value:.4g} m"


@dataclass(frozen=True)
class JointLimits:
    """Lower and upper limits of the movable joints, in SI units ([rad] or [m]).

    The constructor copies ``lower`` and ``upper`` into read-only float64 arrays (the caller's arrays are
    left as they are) and checks that everything has one entry per joint, that no limit is NaN and
    that ``lower <= upper`` (infinite limits are allowed: an unbounded joint).

    One rule judges limits, in :meth:`contains`, :meth:`violations` and :meth:`check` alike: a joint
    value ``v`` is within its limits when ``lower - tol <= v <= upper + tol``, both ends included, with
    ``tol`` in the joint's own unit ([rad] for revolute, [m] for prismatic joints). ``tol`` defaults
    to 0: the limits are exact, and a value one rounding step (ulp) past a limit is out. NaN is out.

    Attributes:
        lower: Array of shape ``(n,)``.
        upper: Array of shape ``(n,)``.
        names: Joint names, in order.
        kinds: "revolute" or "prismatic" per joint.

    Raises:
        InvalidInputError: On non-numeric or NaN limits, mismatched lengths, non-text names or an unknown kind.
    """

    lower: FloatArray
    upper: FloatArray
    names: tuple[str, ...]
    kinds: tuple[str, ...]

    def __post_init__(self) -> None:
        names, kinds = self.names, self.kinds
        if isinstance(names, str) or not isinstance(names, (tuple, list)) \
                or not all(isinstance(n, str) and n for n in names):
            raise InvalidInputError(f"JointLimits names must be a tuple of non-empty strings, got {names!r}")
        if isinstance(kinds, str) or not isinstance(kinds, (tuple, list)) or not all(k in LIMITED_KINDS for k in kinds):
            raise InvalidInputError(f"JointLimits kinds must be a tuple of {' or '.join(LIMITED_KINDS)}, got {kinds!r}")
        n = len(names)
        if len(kinds) != n:
            raise InvalidInputError(f"JointLimits has {n} names but {len(kinds)} kinds")
        bounds = []
        for what in ("lower", "upper"):
            arr = as_real_array(getattr(self, what), n, f"JointLimits {what}", hint=", ".join(names)).copy() \
                if n else np.zeros(0)
            if arr.ndim != 1 or np.isnan(arr).any():
                raise InvalidInputError(f"JointLimits {what} must be {n} numbers (not NaN), got {arr.tolist()}")
            arr.setflags(write=False)
            bounds.append(arr)
        bad = np.flatnonzero(bounds[0] > bounds[1])
        if bad.size:
            i = int(bad[0])
            raise InvalidInputError(f"joint {names[i]}: lower limit {bounds[0][i]} exceeds upper limit {bounds[1][i]}")
        object.__setattr__(self, "lower", bounds[0])
        object.__setattr__(self, "upper", bounds[1])
        object.__setattr__(self, "names", tuple(names))
        object.__setattr__(self, "kinds", tuple(kinds))

    @property
    def size(self) -> int:
        """Number of joints."""
        return len(self.names)

    def contains(self, q: Any, *, tol: float = 0.0) -> np.ndarray:
        """Boolean array of shape ``q.shape[:-1]``: True where every joint is within limits.

        Within means ``lower - tol <= q <= upper + tol`` (the class's one rule; NaN is outside).

        Raises:
            InvalidInputError: On a non-numeric ``q``, a wrong last axis, or a ``tol`` that is not a finite number >= 0.
        """
        if type(tol) is not float or not 0.0 <= tol < math.inf:
            tol = check_tol(tol)
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape[-1:] == (self.size,):
            arr = q
        else:
            arr = as_real_array(q, self.size, "q", hint=", ".join(self.names))
        return np.asarray(~np.any(self._outside(arr, tol), axis=-1))

    def violations(self, q: Any, *, tol: float = 0.0) -> list[str]:
        """Sentences naming each joint of one configuration ``(n,)`` that is out of limits, and by how much.

        Raises:
            InvalidInputError: On a malformed ``q`` (a batch of configurations included) or a ``tol`` that
                is not a finite number >= 0.
        """
        tol = check_tol(tol)
        arr = check_vector(q, self.size, "q", hint=", ".join(self.names))
        if arr.ndim != 1:
            raise InvalidInputError(f"violations judges one configuration of shape ({self.size},), got shape "
                                    f"{arr.shape}; call it once per row")
        out = []
        for i in np.flatnonzero(self._outside(arr, tol)):
            value, lo, hi, kind = arr[i], self.lower[i], self.upper[i], self.kinds[i]
            if value < lo:
                out.append(f"joint {self.names[i]} = {format_joint_value(value, kind)} is below its lower limit "
                           f"{format_joint_value(lo, kind)} by {format_joint_value(lo - value, kind)}")
            else:
                out.append(f"joint {self.names[i]} = {format_joint_value(value, kind)} is above its upper limit "
                           f"{format_joint_value(hi, kind)} by {format_joint_value(value - hi, kind)}")
        return out

    def check(self, q: Any, *, tol: float = 0.0) -> FloatArray:
        """Return ``q`` as float64 if every configuration is within limits (``lower - tol <= q <= upper + tol``).

        Raises:
            InvalidInputError: On wrong shapes or non-finite values, or a ``tol`` that is not a finite number >= 0.
            JointLimitError: Naming the first joint out of limits, its value and the limit.
        """
        tol = check_tol(tol)
        arr = check_vector(q, self.size, "q", hint=", ".join(self.names))
        flat = arr.reshape(-1, self.size)
        bad = self._outside(flat, tol)
        if bad.any():
            row, col = (int(i) for i in np.argwhere(bad)[0])
            value = float(flat[row, col])
            message = self.violations(flat[row], tol=tol)[0]
            if flat.shape[0] > 1:
                message = f"configuration {row}: {message}"
            raise JointLimitError(message, joint=self.names[col], value=value,
                                  lower=float(self.lower[col]), upper=float(self.upper[col]))
        return arr

    def _outside(self, arr: FloatArray, tol: float) -> npt.NDArray[np.bool_]:
        """The one limit rule, per entry: True where ``arr`` is not in ``[lower - tol, upper + tol]`` (NaN too)."""
        return ~((arr >= self.lower - tol) & (arr <= self.upper + tol))

    def clip(self, q: Any) -> FloatArray:
        """``q`` clipped into the limits (for display and seeding, never for solver steps)."""
        return np.clip(np.asarray(q, dtype=np.float64), self.lower, self.upper)
