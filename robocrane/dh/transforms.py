"""Craig's (modified) Denavit-Hartenberg link transform, vectorized (paper equation 1)."""

from __future__ import annotations

import numpy as np

from robocrane._checks import FloatArray


def craig_transform(alpha: FloatArray | float, a: FloatArray | float,
                    theta: FloatArray | float, d: FloatArray | float) -> FloatArray:
    """The link transform ``T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d)`` (equation 1).

    Every argument broadcasts against the others, so a batch of joint values of shape ``S``
    gives transforms of shape ``S + (4, 4)``.

    Args:
        alpha: Link twist alpha_{i-1} [rad].
        a: Link length a_{i-1} [m].
        theta: Joint angle theta_i [rad].
        d: Link offset d_i [m].

    Returns:
        Homogeneous transforms of shape ``(..., 4, 4)`` (frame i expressed in frame i-1).
    """
    alpha, a, theta, d = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64) for x in (alpha, a, theta, d)))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    out = np.zeros(theta.shape + (4, 4))
    out[..., 0, 0] = ct
    out[..., 0, 1] = -st
    out[..., 0, 3] = a
    out[..., 1, 0] = st * ca
    out[..., 1, 1] = ct * ca
    out[..., 1, 2] = -sa
    out[..., 1, 3] = -sa * d
    out[..., 2, 0] = st * sa
    out[..., 2, 1] = ct * sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = ca * d
    out[..., 3, 3] = 1.0
    return out


def standard_transform(theta: FloatArray | float, d: FloatArray | float,
                       a: FloatArray | float, alpha: FloatArray | float) -> FloatArray:
    """The standard (distal) DH transform ``RotZ(theta) TransZ(d) TransX(a) RotX(alpha)``.

    Used to check :func:`robocrane.dh.convert.craig_from_standard`; robocrane itself works in Craig's convention.
    """
    theta, d, a, alpha = np.broadcast_arrays(*(np.asarray(x, dtype=np.float64) for x in (theta, d, a, alpha)))
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    out = np.zeros(theta.shape + (4, 4))
    out[..., 0, 0] = ct
    out[..., 0, 1] = -st * ca
    out[..., 0, 2] = st * sa
    out[..., 0, 3] = a * ct
    out[..., 1, 0] = st
    out[..., 1, 1] = ct * ca
    out[..., 1, 2] = -ct * sa
    out[..., 1, 3] = a * st
    out[..., 2, 1] = sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = d
    out[..., 3, 3] = 1.0
    return out


def rot_x(angle: float) -> FloatArray:
    """4x4 rotation about x by ``angle`` [rad]."""
    return craig_transform(angle, 0.0, 0.0, 0.0)


def rot_z(angle: float) -> FloatArray:
    """4x4 rotation about z by ``angle`` [rad]."""
    return craig_transform(0.0, 0.0, angle, 0.0)


def translation(x: float, y: float, z: float) -> FloatArray:
    """4x4 pure translation by (x, y, z) [m]."""
    out = np.eye(4)
    out[:3, 3] = (x, y, z)
    return out
