"""Conversion from standard (distal) DH tables to Craig's (modified) convention."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from robocrane._checks import FloatArray, check_real, check_transform
from robocrane.dh.chain import DHChain
from robocrane.dh.link import DHLink, JointKind
from robocrane.dh.transforms import craig_transform
from robocrane.errors import InvalidInputError


@dataclass(frozen=True)
class StandardDHRow:
    """One row of a standard (distal) DH table: ``RotZ(theta) TransZ(d) TransX(a) RotX(alpha)``.

    Attributes mirror :class:`~robocrane.dh.link.DHLink`; ``theta`` and ``d`` are offsets of the joint variable.

    Raises:
        InvalidInputError: When ``theta``, ``d``, ``a`` or ``alpha`` is not a finite real number (Python or
            numpy); the joint kind, limits and name are checked by the :class:`DHLink` built from the row.
    """

    theta: float
    d: float
    a: float
    alpha: float
    joint: JointKind = "revolute"
    lower: float = -math.inf
    upper: float = math.inf
    name: str = ""

    def __post_init__(self) -> None:
        for field in ("theta", "d", "a", "alpha"):
            value = check_real(getattr(self, field), f"standard DH parameter {field} of row {self.name or '?'}")
            object.__setattr__(self, field, value)


def craig_from_standard(rows: Sequence[StandardDHRow], *, base: FloatArray | None = None,
                        tool: FloatArray | None = None, name: str = "robot",
                        end_frame: str = "tool") -> DHChain:
    """Re-express a standard DH table as a Craig chain with the same forward kinematics.

    The product ``prod_i RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)`` is regrouped as
    ``[RotZ(theta_1) TransZ(d_1)] [TransX(a_1) RotX(alpha_1) RotZ(theta_2) TransZ(d_2)] ...
    [TransX(a_n) RotX(alpha_n)]``. Since ``TransX(a) RotX(alpha) = RotX(alpha) TransX(a)`` (both act
    along x), each bracket is a Craig row with ``alpha_{i-1} = alpha_{i-1}^std`` and
    ``a_{i-1} = a_{i-1}^std`` (zero for the first row); the last ``TransX(a_n) RotX(alpha_n)`` is
    folded into the tool transform.

    Args:
        rows: The standard DH rows, base outwards.
        base: World-to-frame-0 transform of the standard table (identity by default).
        tool: Extra tool transform after the last standard frame (identity by default).
        name: Chain name.
        end_frame: Name of the tool frame.

    Returns:
        A :class:`DHChain` whose ``fk`` equals the standard table's product.

    Raises:
        InvalidInputError: When ``rows`` is not a sequence of :class:`StandardDHRow`, ``tool`` or ``base`` is
            not a rigid 4x4 transform, or a row or name is invalid (see :class:`DHChain`).
    """
    if isinstance(rows, (str, bytes)) or not isinstance(rows, Iterable):
        raise InvalidInputError(f"rows must be a sequence of StandardDHRow, got {rows!r}")
    links = []
    prev_alpha, prev_a = 0.0, 0.0
    for i, row in enumerate(rows):
        if not isinstance(row, StandardDHRow):
            raise InvalidInputError(f"row {i} must be a StandardDHRow, got {row!r}")
        links.append(DHLink(prev_alpha, prev_a, row.theta, row.d, row.joint, row.lower, row.upper, name=row.name))
        prev_alpha, prev_a = row.alpha, row.a
    last = np.asarray(craig_transform(prev_alpha, prev_a, 0.0, 0.0))
    tool_total = last if tool is None else last @ check_transform(tool, "tool")
    return DHChain(links, base=base, tool=tool_total, name=name, end_frame=end_frame)
