"""The rated capacity of a crane against its radius (the chart behind a loader crane's load-moment limiter).

The radius is the horizontal distance [m] from the slew axis to the boom tip,
``hypot(p_x, p_y)`` of :meth:`robocrane.Crane.position` (the load hangs below the tip, so it is also the
load's radius). The chart is one curve of points ``(radius, capacity)``: radius strictly increasing,
capacity [kg] non-increasing. Between points the capacity is interpolated linearly (piecewise linear
interpolation of a non-increasing sequence is non-increasing, so the interpolated chart never rates a
longer radius above a shorter one); below the first radius it is the first capacity; beyond the last
radius it is 0 (the crane is not rated there). Per-extension charts are not modelled: one curve.

>>> chart = LoadChart([4.0, 10.0, 19.2], [12500.0, 4750.0, 2100.0])
>>> float(chart.capacity(7.0)), float(chart.capacity(20.0))
(8625.0, 0.0)
>>> chart.max_radius(4750.0)
10.0
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_real, holds_bool, holds_text, non_real_type
from robocrane.errors import InvalidInputError

__all__ = ["LoadChart", "chart_violation"]


def chart_violation(radii: FloatArray, capacities: FloatArray) -> str:
    """The sentence for what makes ``radii`` [m] and ``capacities`` [kg] not a load chart; empty if they are one."""
    if radii.ndim != 1 or capacities.ndim != 1 or len(radii) != len(capacities):
        return (f"radius_m and capacity_kg must be lists of the same length, got {radii.size} radii and "
                f"{capacities.size} capacities")
    if len(radii) < 1:
        return "a load chart needs at least one (radius, capacity) point"
    for what, values in (("radius_m", radii), ("capacity_kg", capacities)):
        bad = np.flatnonzero(~np.isfinite(values) | (values < 0))
        if bad.size:
            return f"{what} must hold finite non-negative numbers, got {float(values[bad[0]])!r} at index {bad[0]}"
    if capacities[0] <= 0:
        return f"capacity_kg must start with a positive capacity, got {float(capacities[0])!r}"
    step = np.flatnonzero(np.diff(radii) <= 0)
    if step.size:
        i = int(step[0])
        return (f"radius_m must increase strictly, got {radii[i]:g} m then {radii[i + 1]:g} m "
                f"(indices {i} and {i + 1})")
    rise = np.flatnonzero(np.diff(capacities) > 0)
    if rise.size:
        i = int(rise[0])
        return (f"capacity_kg must not rise with the radius, got {capacities[i]:g} kg at {radii[i]:g} m then "
                f"{capacities[i + 1]:g} kg at {radii[i + 1]:g} m")
    return ""


class LoadChart:
    """Rated capacity [kg] against radius [m], interpolated monotonically.

    Args:
        radii: Radii [m] of the chart's points, strictly increasing, non-negative.
        capacities: Rated capacity [kg] at each radius, non-increasing, the first positive.

    Raises:
        InvalidInputError: On chart points that break the rules above (the sentence names the rule).
    """

    def __init__(self, radii: Any, capacities: Any) -> None:
        r, c = _reals(radii, "radius_m"), _reals(capacities, "capacity_kg")
        problem = chart_violation(r, c)
        if problem:
            raise InvalidInputError(f"load chart: {problem}")
        r.setflags(write=False)
        c.setflags(write=False)
        self._radii = r
        self._capacities = c

    @property
    def radii(self) -> FloatArray:
        """The chart's radii [m], ``(n,)``, strictly increasing (read-only)."""
        return self._radii

    @property
    def capacities(self) -> FloatArray:
        """The rated capacity [kg] at each radius, ``(n,)``, non-increasing (read-only)."""
        return self._capacities

    def capacity(self, radius: Any) -> Any:
        """The rated capacity [kg] at ``radius`` [m] (a scalar or an array of any shape).

        Linear between the chart's points, the first capacity below the first radius, 0 beyond the last.

        Raises:
            InvalidInputError: On a non-numeric, negative or NaN radius.
        """
        r = self._radii_of(radius)
        out = np.interp(r, self._radii, self._capacities)
        out = np.where(r > self._radii[-1], 0.0, out)
        return float(out) if np.ndim(out) == 0 else out

    def max_radius(self, mass_kg: Any) -> float:
        """The largest radius [m] at which the chart rates at least ``mass_kg`` [kg]; 0.0 if none does.

        Raises:
            InvalidInputError: On a negative or non-finite mass.
        """
        mass = _mass(mass_kg)
        r, c = self._radii, self._capacities
        if mass > c[0]:
            return 0.0
        if mass <= c[-1]:
            return float(r[-1])
        # c is non-increasing: the last point still rated for mass, then the linear piece that reaches it.
        i = int(np.flatnonzero(c >= mass)[-1])
        return float(r[i] + (c[i] - mass) * (r[i + 1] - r[i]) / (c[i] - c[i + 1]))

    def utilization(self, mass_kg: Any, radius: Any) -> Any:
        """``mass_kg / capacity(radius)``: 1.0 at the rated capacity, inf where the chart rates 0 kg.

        Raises:
            InvalidInputError: On a negative or non-finite mass or a bad radius.
        """
        mass = _mass(mass_kg)
        cap = np.asarray(self.capacity(radius), dtype=np.float64)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = np.where(cap > 0, mass / np.where(cap > 0, cap, 1.0), np.where(mass > 0, math.inf, 0.0))
        return float(out) if out.ndim == 0 else out

    def _radii_of(self, radius: Any) -> FloatArray:
        arr = _reals(radius, "radius")
        bad = np.isnan(arr) | (arr < 0)
        if np.any(bad):
            first = float(arr[bad].ravel()[0])
            raise InvalidInputError(f"radius must be a non-negative number of metres, got {first!r}")
        return arr

    def __repr__(self) -> str:
        moment = float(np.max(self._radii * self._capacities)) / 1000.0
        return (f"LoadChart({len(self._radii)} points, {self._radii[0]:g}..{self._radii[-1]:g} m, "
                f"{self._capacities[0]:g}..{self._capacities[-1]:g} kg, up to {moment:.3g} t m)")


def _reals(values: Any, what: str) -> FloatArray:
    """``values`` as a float64 array of their own shape; text, bools and complex numbers refused."""
    if holds_text(values) or holds_bool(values) or non_real_type(values) is not None:
        raise InvalidInputError(f"{what} must be real numbers, got {values!r}")
    try:
        return np.array(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be real numbers, got {values!r}") from exc


def _mass(mass_kg: Any) -> float:
    mass = check_real(mass_kg, "mass_kg")
    if not math.isfinite(mass) or mass < 0:
        raise InvalidInputError(f"mass_kg must be a finite non-negative number of kilograms, got {mass!r}")
    return mass
