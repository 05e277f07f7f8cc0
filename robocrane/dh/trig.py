"""Sine and cosine of many angles at once, through one tangent of the half angle.

numpy evaluates ``np.sin`` and ``np.cos`` in float64 one element at a time (about 10 ns each on the
reference machine), while ``np.tan`` has a SIMD path (about 1.5 ns). With ``t = tan(x / 2)``,

    sin x = 2 t / (1 + t^2),    cos x = 2 / (1 + t^2) - 1,

so one tangent and five cheap operations give both. ``x / 2`` is exact in binary floating point, the
tangent is accurate to a few ulp, and the rational formulas lose nothing: the absolute error is below
1e-15 for every angle (``tests/dh/test_trig.py`` checks it against ``math.sin`` and ``math.cos``). Near
``x = pi`` the tangent grows large and ``2 / (1 + t^2)`` goes smoothly to 0, so no branch is needed.
"""

from __future__ import annotations

import numpy as np

from robocrane._checks import FloatArray


def sin_cos(angle: FloatArray, out_sin: FloatArray | None = None,
            out_cos: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """Sine and cosine of ``angle`` [rad], elementwise, to an absolute error below 1e-15.

    Args:
        angle: Angles [rad], any shape, float64. Not modified.
        out_sin: Optional output array for the sines (same shape as ``angle``).
        out_cos: Optional output array for the cosines; it may not alias ``angle``.

    Returns:
        ``(sin(angle), cos(angle))``.
    """
    angle = np.asarray(angle, dtype=np.float64)
    if angle.ndim == 0:
        return np.asarray(np.sin(angle)), np.asarray(np.cos(angle))
    return sin_cos_from_half(np.multiply(angle, 0.5, out=out_sin), out_cos=out_cos)


def sin_cos_from_half(half_angle: FloatArray, out_cos: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
    """Sine and cosine of ``2 * half_angle``, overwriting ``half_angle`` with the sines.

    For callers that can produce the half angles in the pass that reads them (halving is exact).

    Args:
        half_angle: Half angles [rad], a float64 array of at least one dimension; becomes the sines.
        out_cos: Optional output array for the cosines; it may not alias ``half_angle``.

    Returns:
        ``(sin(2 h), cos(2 h))``, the first being ``half_angle`` itself.
    """
    half_tan = np.tan(half_angle, out=half_angle)      # t = tan(x / 2)
    weight = np.multiply(half_tan, half_tan, out=out_cos)
    weight += 1.0
    np.divide(2.0, weight, out=weight)                  # 2 / (1 + t^2) = 1 + cos x
    sin = np.multiply(half_tan, weight, out=half_tan)   # 2 t / (1 + t^2)
    cos = np.subtract(weight, 1.0, out=weight)
    return sin, cos
