"""One row of a DH table in Craig's (modified) convention."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from robocrane._checks import check_real
from robocrane.errors import InvalidInputError

JointKind = Literal["revolute", "prismatic", "fixed"]
JOINT_KINDS: tuple[str, ...] = ("revolute", "prismatic", "fixed")


@dataclass(frozen=True)
class DHLink:
    """One link in Craig's convention: ``T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)`` (equation 1).

    The joint variable adds to ``theta`` for a revolute joint and to ``d`` for a prismatic one, so the
    table values are offsets (the pose at q = 0). A fixed link has no variable.

    Attributes:
        alpha: Link twist alpha_{i-1} [rad], about the previous x axis.
        a: Link length a_{i-1} [m], along the previous x axis.
        theta: Joint angle offset theta_i [rad].
        d: Link offset d_i [m].
        joint: "revolute", "prismatic" or "fixed".
        lower: Lower joint limit [rad] or [m] (-inf when unbounded).
        upper: Upper joint limit [rad] or [m] (+inf when unbounded).
        name: Joint name used in messages, tables and the exported URDF (a string; empty: named by the chain).

    Numbers may be Python or numpy reals (``np.float32``, ``np.int64``); they are stored as Python floats.

    Raises:
        InvalidInputError: On an unknown joint kind, a non-string name, a DH parameter that is not a finite
            real number, or limits that are not numbers, NaN, or with lower above upper.
    """

    alpha: float
    a: float
    theta: float
    d: float
    joint: JointKind = "revolute"
    lower: float = -math.inf
    upper: float = math.inf
    name: str = ""

    def __post_init__(self) -> None:
        if self.joint not in JOINT_KINDS:
            raise InvalidInputError(f"joint must be one of {', '.join(JOINT_KINDS)}, got {self.joint!r}")
        if not isinstance(self.name, str):
            raise InvalidInputError(f"the name of a DH link must be a string, got {self.name!r}")
        for field in ("alpha", "a", "theta", "d"):
            value = check_real(getattr(self, field), f"DH parameter {field} of link {self.name or '?'}")
            object.__setattr__(self, field, value)
        limits = []
        for field in ("lower", "upper"):
            value = getattr(self, field)
            try:
                limits.append(float(value))
            except (TypeError, ValueError):
                raise InvalidInputError(f"joint {self.name or '?'}: the {field} limit must be a number [rad or m], "
                                        f"got {value!r}") from None
        lower, upper = limits
        if math.isnan(lower) or math.isnan(upper) or lower > upper:
            raise InvalidInputError(
                f"joint {self.name or '?'} has limits [{self.lower}, {self.upper}]: lower must not exceed upper"
            )
        object.__setattr__(self, "lower", lower)
        object.__setattr__(self, "upper", upper)

    @property
    def is_movable(self) -> bool:
        """True for revolute and prismatic links."""
        return self.joint != "fixed"

    @property
    def unit(self) -> str:
        """The unit of the joint variable: "rad", "m", or "" for a fixed link."""
        return {"revolute": "rad", "prismatic": "m", "fixed": ""}[self.joint]
