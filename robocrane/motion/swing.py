"""The load's swing: a spherical pendulum hung from the moving boom tip, integrated with scipy's solve_ivp.

The load is a point mass on a massless rope of length ``L`` from the boom tip. In the frame that moves with
the tip (it translates, never turns), the load's offset ``x = p_load - p_tip`` feels gravity and the tip's
acceleration as one effective field ``g_eff(t) = g - a_tip(t)`` (``g = (0, 0, -9.81)`` m/s^2), plus the
rope's pull along ``x``:

    x'' = g_eff + lambda x,   lambda = -(x . g_eff + |x'|^2) / |x|^2

``lambda`` keeps the length constant: differentiating ``|x|^2 = L^2`` twice gives ``x . x'' + |x'|^2 = 0``.
(``-m lambda L`` is the rope tension.) The swing angle is the rope's angle from the downward vertical,
``atan2(hypot(x_x, x_y), -x_z)``. docs/motion.md writes the derivation and the checks: the small-angle closed
form under a constant tip acceleration, and energy conservation under a still tip.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray, check_real
from robocrane.errors import InvalidInputError
from robocrane.motion.tip import tip_motion
from robocrane.motion.trajectory import Trajectory

__all__ = ["GRAVITY", "Swing", "integrate_pendulum", "swing"]

#: Standard gravity [m/s^2].
GRAVITY = 9.81
#: solve_ivp's relative tolerance; the absolute one is this times the rope length.
RTOL = 1e-8


@dataclass(frozen=True, eq=False)
class Swing:
    """The load's swing along a trajectory and after it.

    Attributes:
        t: Times ``(m,)`` [s]: the trajectory's samples, then the settling time after the motion.
        angle: The rope's angle from the downward vertical at each time [rad].
        peak: The largest angle while the crane moves (``t <= duration``) [rad].
        residual: The largest angle after the motion ends, over ``settle`` seconds (no damping: the load
            goes on swinging at about this amplitude) [rad].
        rope_length: The pendulum length, boom tip to the load's centre of mass [m].
        duration: When the motion ends [s].
        length_drift: The largest ``| |x| - L |`` of the integration [m] (the constraint's numerical drift).
    """

    t: FloatArray
    angle: FloatArray
    peak: float
    residual: float
    rope_length: float
    duration: float
    length_drift: float


def swing(trajectory: Trajectory, rope_length: float, *, settle: float | None = None) -> Swing:
    """The load's swing under the boom tip along ``trajectory``, starting at rest straight below the tip.

    Args:
        trajectory: A timed trajectory (:func:`~robocrane.motion.time_parametrize`).
        rope_length: Boom tip to the load's centre of mass [m].
        settle: How long to follow the load after the motion ends [s] (default: one small-angle period,
            ``2 pi sqrt(L / g)``).

    Raises:
        InvalidInputError: On a non-positive or non-finite rope length or settle time, or not a Trajectory.
    """
    if not isinstance(trajectory, Trajectory):
        raise InvalidInputError(f"swing takes a robocrane.motion.Trajectory, got {trajectory!r}")
    length = _positive(rope_length, "rope_length")
    period = 2.0 * math.pi * math.sqrt(length / GRAVITY)
    after = period if settle is None else _positive(settle, "settle")
    t = trajectory.t
    _, _, acc = tip_motion(trajectory.crane, trajectory.q, trajectory.qd, trajectory.qdd)
    count = max(2, math.ceil(after / float(np.median(np.diff(t)))))  # the settling samples: the trajectory's rate
    extra = t[-1] + np.arange(1, count + 1) * (after / count)
    t_eval = np.concatenate([t, extra])
    offset, _ = integrate_pendulum(t, acc, length, t_eval)
    angle = np.arctan2(np.hypot(offset[:, 0], offset[:, 1]), -offset[:, 2])
    moving = t_eval <= t[-1]
    drift = float(np.max(np.abs(np.linalg.norm(offset, axis=1) - length)))
    return Swing(_frozen(t_eval), _frozen(angle), float(angle[moving].max()), float(angle[~moving].max()), length,
                 float(t[-1]), drift)


def integrate_pendulum(t: Any, tip_acceleration: Any, rope_length: float, t_eval: Any, *,
                       offset: Any = None, velocity: Any = None) -> tuple[FloatArray, FloatArray]:
    """The load's offset from the tip and its velocity at ``t_eval`` under a tip accelerating as sampled.

    The tip's acceleration is linear between the samples ``(t, tip_acceleration)`` and zero after the last
    one (the tip is still); the integration starts at ``t_eval[0]``.

    Args:
        t: Sample times ``(n,)`` [s], strictly increasing.
        tip_acceleration: The tip's acceleration ``(n, 3)`` [m/s^2] in the base frame (z up).
        rope_length: The pendulum length [m].
        t_eval: Output times ``(m,)`` [s], strictly increasing, ``t_eval[0] >= t[0]``.
        offset: The load minus the tip at ``t_eval[0]`` ``(3,)`` [m] (default: ``L`` straight down); its
            length must be ``rope_length``.
        velocity: The load's velocity relative to the tip at ``t_eval[0]`` ``(3,)`` [m/s], perpendicular
            to ``offset`` (default: at rest).

    Returns:
        ``(offset, velocity)``, each ``(m, 3)``.

    Raises:
        InvalidInputError: On bad shapes, non-finite values, times that do not increase, or an initial
            state off the sphere of radius ``rope_length``.
    """
    from scipy.integrate import solve_ivp

    length = _positive(rope_length, "rope_length")
    ts, acc, t_out = _series(t, tip_acceleration, t_eval)
    x0 = np.array([0.0, 0.0, -length]) if offset is None else _vector(offset, "offset")
    w0 = np.zeros(3) if velocity is None else _vector(velocity, "velocity")
    if abs(float(np.linalg.norm(x0)) - length) > 1e-9 * length:
        raise InvalidInputError(f"offset must have the rope's length {length!r} m, got {float(np.linalg.norm(x0))!r}")
    if abs(float(x0 @ w0)) > 1e-9 * length * max(1.0, float(np.linalg.norm(w0))):
        raise InvalidInputError("velocity must be perpendicular to offset (the rope's length does not change)")
    times, ax, ay, az = ts.tolist(), *(acc[:, k].tolist() for k in range(3))
    last = len(times) - 1

    def field(time: float, y: FloatArray) -> list[float]:
        # Python floats: for 3-vectors they are several times faster than numpy's small-array calls.
        i = bisect.bisect_right(times, time) - 1
        if i < 0:
            a = (ax[0], ay[0], az[0])
        elif i >= last:
            a = (ax[last], ay[last], az[last]) if time <= times[last] else (0.0, 0.0, 0.0)
        else:
            w = (time - times[i]) / (times[i + 1] - times[i])
            a = (ax[i] + w * (ax[i + 1] - ax[i]), ay[i] + w * (ay[i + 1] - ay[i]), az[i] + w * (az[i + 1] - az[i]))
        gx, gy, gz = -a[0], -a[1], -GRAVITY - a[2]   # g_eff = g - a_tip
        x, yy, z, u, v, w3 = y.tolist()
        lam = -(x * gx + yy * gy + z * gz + u * u + v * v + w3 * w3) / (x * x + yy * yy + z * z)
        return [u, v, w3, gx + lam * x, gy + lam * yy, gz + lam * z]

    # The steps adapt to RTOL; a step stays below a twentieth of the small-angle period, so that no push that
    # could swing the load (one lasting a fair share of the period) falls between two stages unseen.
    step = 0.1 * math.pi * math.sqrt(length / GRAVITY)
    answer = solve_ivp(field, (float(t_out[0]), float(t_out[-1])), np.concatenate([x0, w0]), method="RK45",
                       t_eval=t_out, rtol=RTOL, atol=RTOL * length, max_step=step)
    if not answer.success:  # pragma: no cover - a smooth field on a bounded state
        from robocrane.errors import RobocraneError

        raise RobocraneError(f"the swing integration failed: {answer.message}")
    return answer.y[:3].T.copy(), answer.y[3:].T.copy()


def _series(t: Any, acc: Any, t_eval: Any) -> tuple[FloatArray, FloatArray, FloatArray]:
    ts = _times(t, "t")
    a = np.asarray(acc, dtype=np.float64)
    if a.shape != (len(ts), 3) or not np.all(np.isfinite(a)):
        raise InvalidInputError(f"tip_acceleration must be finite with shape ({len(ts)}, 3), got {a.shape}")
    out = _times(t_eval, "t_eval")
    if out[0] < ts[0]:
        raise InvalidInputError(f"t_eval starts at {out[0]!r} s, before the first sample at {ts[0]!r} s")
    return ts, a, out


def _times(values: Any, what: str) -> FloatArray:
    arr = np.asarray(values, dtype=np.float64)
    if arr.ndim != 1 or arr.size < 1 or not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} must be a finite 1-D array of times, got shape {arr.shape}")
    if np.any(np.diff(arr) <= 0):
        raise InvalidInputError(f"{what} must increase strictly")
    return arr


def _vector(value: Any, what: str) -> FloatArray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} must be 3 finite numbers [m or m/s], got {value!r}")
    return arr


def _positive(value: Any, what: str) -> float:
    number = check_real(value, what)
    if number <= 0:
        raise InvalidInputError(f"{what} must be a positive number of {'s' if what == 'settle' else 'm'}, "
                                f"got {value!r}")
    return number


def _frozen(values: FloatArray) -> FloatArray:
    out = np.array(values, dtype=np.float64)
    out.setflags(write=False)
    return out
