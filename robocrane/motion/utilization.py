"""The load chart along a path: the load's radius and its share of the rated capacity at each configuration."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["radius", "utilization"]


def radius(crane: Crane, q: Any) -> FloatArray:
    """The horizontal distance [m] from the slew axis to the boom tip, ``(..., 7) -> (...)``: the chart's radius.

    Raises:
        InvalidInputError: On a malformed ``q``.
    """
    p = crane.position(q)
    return np.hypot(p[..., 0], p[..., 1])


def utilization(crane: Crane, q: Any, mass_kg: float) -> FloatArray:
    """``mass_kg`` over the rated capacity at each configuration's radius, ``(..., 7) -> (...)``.

    1.0 is the rated capacity (the load-moment limiter's trip point); inf beyond the chart's last radius.
    The peak along a path is ``utilization(crane, trajectory.q, mass).max()``.

    Raises:
        InvalidInputError: On a malformed ``q`` or a negative or non-finite mass.
    """
    out: FloatArray = np.asarray(crane.load_chart.utilization(mass_kg, radius(crane, q)), dtype=np.float64)
    return out
