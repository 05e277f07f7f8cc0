"""sin_cos (one tangent of the half angle) against math.sin and math.cos, to an absolute 1e-15."""

from __future__ import annotations

import math

import numpy as np

from robocrane.dh.trig import sin_cos, sin_cos_from_half


def test_matches_math_on_a_dense_grid() -> None:
    # Covers several turns, the points where tan(x / 2) blows up (x = +-pi, +-3 pi) and tiny angles.
    x = np.concatenate([np.linspace(-12.0, 12.0, 200_001), [math.pi, -math.pi, 3 * math.pi, 0.0, 1e-300, -5e-324],
                        np.nextafter(math.pi, [0.0, 4.0])])
    s, c = sin_cos(x)
    assert np.abs(s - [math.sin(v) for v in x]).max() < 1e-15
    assert np.abs(c - [math.cos(v) for v in x]).max() < 1e-15


def test_matches_math_on_large_angles() -> None:
    x = np.random.default_rng(1).uniform(-1e4, 1e4, 20_000)
    s, c = sin_cos(x)
    assert np.abs(s - [math.sin(v) for v in x]).max() < 1e-15
    assert np.abs(c - [math.cos(v) for v in x]).max() < 1e-15


def test_output_buffers_shapes_and_input_untouched() -> None:
    x = np.linspace(-4.0, 4.0, 30).reshape(2, 3, 5)
    before = x.copy()
    out_s, out_c = np.empty_like(x), np.empty_like(x)
    s, c = sin_cos(x, out_s, out_c)
    assert s is out_s and c is out_c and s.shape == (2, 3, 5)
    np.testing.assert_array_equal(x, before)
    np.testing.assert_allclose(s * s + c * c, 1.0, atol=1e-15)


def test_zero_dimensional() -> None:
    s, c = sin_cos(np.float64(0.5))
    assert abs(float(s) - math.sin(0.5)) < 1e-16 and abs(float(c) - math.cos(0.5)) < 1e-16


def test_from_half_overwrites_its_input_with_the_sines() -> None:
    x = np.linspace(-7.0, 7.0, 1001)
    half = x * 0.5
    cos_out = np.empty_like(x)
    s, c = sin_cos_from_half(half, out_cos=cos_out)
    assert s is half and c is cos_out
    assert np.abs(s - np.sin(x)).max() < 1e-15 and np.abs(c - np.cos(x)).max() < 1e-15
