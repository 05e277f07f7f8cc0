"""The boom tip's position, velocity and acceleration along a joint motion: equations 4-6 differentiated in time.

With ``D = d4 + d5 + d6 + d7``, ``phi = theta2 + theta3`` and the radial distance ``R = D sin(phi) + l3 cos(theta2)``,
equations 4-6 are ``p = (R cos(theta1), R sin(theta1), D cos(phi) - l3 sin(theta2) + l1)``. Differentiating
(dots are time derivatives; docs/motion.md writes the same):

    R'  = D' sin(phi) + D cos(phi) phi' - l3 sin(theta2) theta2'
    R'' = D'' sin(phi) + 2 D' cos(phi) phi' + D (cos(phi) phi'' - sin(phi) phi'^2)
          - l3 (cos(theta2) theta2'^2 + sin(theta2) theta2'')
    z'  = D' cos(phi) - D sin(phi) phi' - l3 cos(theta2) theta2'
    z'' = D'' cos(phi) - 2 D' sin(phi) phi' - D (sin(phi) phi'' + cos(phi) phi'^2)
          + l3 (sin(theta2) theta2'^2 - cos(theta2) theta2'')
    x'' = cos(theta1) (R'' - R theta1'^2) - sin(theta1) (R theta1'' + 2 R' theta1')
    y'' = sin(theta1) (R'' - R theta1'^2) + cos(theta1) (R theta1'' + 2 R' theta1')

(x' and y' likewise: ``cos(theta1) R' - sin(theta1) R theta1'`` and ``sin(theta1) R' + cos(theta1) R theta1'``.)
The tests check the velocity against the geometric Jacobian and the acceleration against finite differences.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["tip_motion"]


def tip_motion(crane: Crane, q: Any, qd: Any, qdd: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The boom tip's position [m], velocity [m/s] and acceleration [m/s^2] in the crane's base frame.

    Args:
        crane: The crane.
        q: Joint values ``(..., 7)`` [rad, m].
        qd: Joint velocities, the same shape [rad/s, m/s].
        qdd: Joint accelerations, the same shape [rad/s^2, m/s^2].

    Returns:
        ``(p, v, a)``, each ``(..., 3)``.

    Raises:
        InvalidInputError: On shapes that differ or are not ``(..., 7)``, or non-finite values.
    """
    q, qd, qdd = crane.check_q(q), crane.check_q(qd), crane.check_q(qdd)
    if not q.shape == qd.shape == qdd.shape:
        raise InvalidInputError(f"q, qd and qdd must have one shape, got {q.shape}, {qd.shape} and {qdd.shape}")
    l1, l3 = crane.l1, crane.l3
    t1, t2, t1d, t2d, t1dd, t2dd = q[..., 0], q[..., 1], qd[..., 0], qd[..., 1], qdd[..., 0], qdd[..., 1]
    phi, phid, phidd = q[..., 1] + q[..., 2], qd[..., 1] + qd[..., 2], qdd[..., 1] + qdd[..., 2]
    ext, extd, extdd = q[..., 3:].sum(axis=-1), qd[..., 3:].sum(axis=-1), qdd[..., 3:].sum(axis=-1)
    s1, c1, s2, c2, sp, cp = np.sin(t1), np.cos(t1), np.sin(t2), np.cos(t2), np.sin(phi), np.cos(phi)
    r = ext * sp + l3 * c2
    rd = extd * sp + ext * cp * phid - l3 * s2 * t2d
    rdd = (extdd * sp + 2.0 * extd * cp * phid + ext * (cp * phidd - sp * phid**2)
           - l3 * (c2 * t2d**2 + s2 * t2dd))
    z = ext * cp - l3 * s2 + l1
    zd = extd * cp - ext * sp * phid - l3 * c2 * t2d
    zdd = (extdd * cp - 2.0 * extd * sp * phid - ext * (sp * phidd + cp * phid**2)
           + l3 * (s2 * t2d**2 - c2 * t2dd))
    radial_acc = rdd - r * t1d**2          # along the boom's horizontal direction
    tangential_acc = r * t1dd + 2.0 * rd * t1d
    p = np.stack([c1 * r, s1 * r, z], axis=-1)
    v = np.stack([c1 * rd - s1 * r * t1d, s1 * rd + c1 * r * t1d, zd], axis=-1)
    a = np.stack([c1 * radial_acc - s1 * tangential_acc, s1 * radial_acc + c1 * tangential_acc, zdd], axis=-1)
    return p, v, a
