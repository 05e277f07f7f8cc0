"""Equation 1 (Craig's link transform) and the standard DH transform against products of elementary matrices."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.dh.transforms import craig_transform, rot_x, rot_z, standard_transform, translation


def _rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _tx(a: float) -> np.ndarray:
    out = np.eye(4)
    out[0, 3] = a
    return out


def _tz(d: float) -> np.ndarray:
    out = np.eye(4)
    out[2, 3] = d
    return out


PARAMS = [(0.0, 0.0, 0.0, 0.0), (-math.pi / 2, 0.0, 0.3, 0.0), (math.pi / 2, 5.6, -1.2, 3.2),
          (0.7, -0.425, 2.9, 0.089159), (-2.5, 1.0, -3.1, -0.4)]


@pytest.mark.parametrize(("alpha", "a", "theta", "d"), PARAMS)
def test_craig_transform_is_rotx_transx_rotz_transz(alpha: float, a: float, theta: float, d: float) -> None:
    expected = _rx(alpha) @ _tx(a) @ _rz(theta) @ _tz(d)
    np.testing.assert_allclose(craig_transform(alpha, a, theta, d), expected, atol=1e-15)


@pytest.mark.parametrize(("alpha", "a", "theta", "d"), PARAMS)
def test_standard_transform_is_rotz_transz_transx_rotx(alpha: float, a: float, theta: float, d: float) -> None:
    expected = _rz(theta) @ _tz(d) @ _tx(a) @ _rx(alpha)
    np.testing.assert_allclose(standard_transform(theta, d, a, alpha), expected, atol=1e-15)


def test_equation_1_entries_as_printed() -> None:
    # The matrix of equation 1, typed from the paper entry by entry.
    alpha, a, theta, d = 0.4, 1.5, -0.9, 2.5
    ca, sa, ct, st = math.cos(alpha), math.sin(alpha), math.cos(theta), math.sin(theta)
    printed = np.array([[ct, -st, 0.0, a],
                        [st * ca, ct * ca, -sa, -sa * d],
                        [st * sa, ct * sa, ca, ca * d],
                        [0.0, 0.0, 0.0, 1.0]])
    np.testing.assert_allclose(craig_transform(alpha, a, theta, d), printed, atol=1e-15)


def test_craig_transform_broadcasts_over_batches() -> None:
    theta = np.linspace(-3.0, 3.0, 12).reshape(3, 4)
    d = np.linspace(0.0, 2.0, 4)
    out = craig_transform(0.3, 0.2, theta, d)
    assert out.shape == (3, 4, 4, 4)
    for i in range(3):
        for j in range(4):
            np.testing.assert_allclose(out[i, j], _rx(0.3) @ _tx(0.2) @ _rz(theta[i, j]) @ _tz(d[j]), atol=1e-15)


def test_helpers() -> None:
    np.testing.assert_allclose(rot_x(0.3), _rx(0.3), atol=1e-16)
    np.testing.assert_allclose(rot_z(-1.3), _rz(-1.3), atol=1e-16)
    np.testing.assert_array_equal(translation(1.0, -2.0, 3.0)[:3, 3], [1.0, -2.0, 3.0])
