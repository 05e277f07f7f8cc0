"""LoadChart: interpolation against hand-computed values, the ends, max_radius, utilization, refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane import LoadChart
from robocrane.errors import InvalidInputError

RADII = [4.0, 10.0, 16.0]
CAPS = [12000.0, 4800.0, 3000.0]


@pytest.fixture()
def chart() -> LoadChart:
    return LoadChart(RADII, CAPS)


def test_capacity_between_and_at_the_points(chart: LoadChart) -> None:
    # by hand: 7 m is half-way from 4 to 10 m -> (12000 + 4800) / 2; 12 m is a third of 10..16 m
    assert chart.capacity(7.0) == 8400.0
    assert chart.capacity(12.0) == pytest.approx(4800.0 - 1800.0 / 3.0, rel=1e-15)
    assert [chart.capacity(r) for r in RADII] == CAPS
    assert isinstance(chart.capacity(7.0), float)


def test_capacity_below_the_first_and_beyond_the_last_radius(chart: LoadChart) -> None:
    assert chart.capacity(0.0) == 12000.0 and chart.capacity(2.5) == 12000.0
    assert chart.capacity(16.0) == 3000.0
    assert chart.capacity(16.0 + 1e-9) == 0.0 and chart.capacity(100.0) == 0.0


def test_capacity_keeps_the_shape_of_an_array(chart: LoadChart) -> None:
    radii = np.array([[0.0, 7.0], [16.0, 20.0]])
    out = chart.capacity(radii)
    assert out.shape == (2, 2)
    np.testing.assert_array_equal(out, [[12000.0, 8400.0], [3000.0, 0.0]])


def test_capacity_is_non_increasing_everywhere(crane: robocrane.Crane) -> None:
    r = np.linspace(0.0, 25.0, 100_001)
    cap = crane.load_chart.capacity(r)
    assert np.all(np.diff(cap) <= 0.0)


def test_max_radius(chart: LoadChart) -> None:
    assert chart.max_radius(12000.0) == 4.0
    assert chart.max_radius(12000.1) == 0.0             # even the first point is below
    assert chart.max_radius(4800.0) == 10.0
    assert chart.max_radius(8400.0) == pytest.approx(7.0, rel=1e-15)
    assert chart.max_radius(3000.0) == 16.0 and chart.max_radius(100.0) == 16.0  # rated nowhere beyond 16 m
    for mass in (3000.0, 3900.0, 4800.0, 8400.0, 11000.0):
        r = chart.max_radius(mass)
        assert chart.capacity(r) == pytest.approx(mass, rel=1e-12)


def test_max_radius_on_a_flat_stretch() -> None:
    flat = LoadChart([2.0, 5.0, 9.0], [5000.0, 5000.0, 2000.0])
    assert flat.max_radius(5000.0) == 5.0
    assert LoadChart([3.0], [1000.0]).max_radius(999.0) == 3.0


def test_utilization(chart: LoadChart) -> None:
    assert chart.utilization(4200.0, 7.0) == 0.5
    np.testing.assert_array_equal(chart.utilization(3000.0, [4.0, 16.0, 17.0]), [0.25, 1.0, math.inf])
    assert chart.utilization(0.0, 30.0) == 0.0


def test_arrays_are_read_only_float64(chart: LoadChart) -> None:
    assert chart.radii.dtype == np.float64 and chart.capacities.dtype == np.float64
    with pytest.raises(ValueError, match="read-only"):
        chart.capacities[0] = 1.0
    radii = np.array(RADII)
    own = LoadChart(radii, CAPS)
    radii[0] = 0.0  # the chart keeps its own copy
    assert own.radii[0] == 4.0


@pytest.mark.parametrize(("radii", "caps", "message"), [
    ([4.0, 4.0], [2.0, 1.0], "load chart: radius_m must increase strictly, got 4 m then 4 m (indices 0 and 1)"),
    ([5.0, 4.0], [2.0, 1.0], "load chart: radius_m must increase strictly, got 5 m then 4 m (indices 0 and 1)"),
    ([4.0, 5.0], [1.0, 2.0], "load chart: capacity_kg must not rise with the radius, got 1 kg at 4 m then 2 kg at 5 m"),
    ([4.0, 5.0], [0.0, 0.0], "load chart: capacity_kg must start with a positive capacity, got 0.0"),
    ([4.0, math.nan], [2.0, 1.0], "load chart: radius_m must hold finite non-negative numbers, got nan at index 1"),
    ([4.0, 5.0], [2.0, -1.0], "load chart: capacity_kg must hold finite non-negative numbers, got -1.0 at index 1"),
    ([4.0, 5.0], [math.inf, 1.0], "load chart: capacity_kg must hold finite non-negative numbers, got inf at index 0"),
    ([4.0, 5.0], [2.0], "load chart: radius_m and capacity_kg must be lists of the same length, got 2 radii and 1 "
                        "capacities"),
    ([], [], "load chart: a load chart needs at least one (radius, capacity) point"),
    (["4"], [1.0], "radius_m must be real numbers, got ['4']"),
    ([True], [1.0], "radius_m must be real numbers, got [True]"),
])
def test_bad_charts_are_refused(radii: list, caps: list, message: str) -> None:
    with pytest.raises(InvalidInputError) as err:
        LoadChart(radii, caps)
    assert str(err.value) == message


@pytest.mark.parametrize(("call", "message"), [
    (lambda c: c.capacity(-1.0), "radius must be a non-negative number of metres, got -1.0"),
    (lambda c: c.capacity([1.0, math.nan]), "radius must be a non-negative number of metres, got nan"),
    (lambda c: c.capacity("far"), "radius must be real numbers, got 'far'"),
    (lambda c: c.max_radius(-5.0), "mass_kg must be a finite non-negative number of kilograms, got -5.0"),
    (lambda c: c.max_radius(math.inf), "mass_kg must be finite, a real number (Python or numpy), got inf"),
    (lambda c: c.utilization(math.nan, 5.0), "mass_kg must be finite, a real number (Python or numpy), got nan"),
])
def test_bad_queries_are_refused(chart: LoadChart, call, message: str) -> None:
    with pytest.raises(InvalidInputError) as err:
        call(chart)
    assert str(err.value) == message


def test_repr(crane: robocrane.Crane) -> None:
    assert repr(crane.load_chart) == "LoadChart(9 points, 4..19.2 m, 12500..2100 kg, up to 50 t m)"
