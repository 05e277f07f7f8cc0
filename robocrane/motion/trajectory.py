"""Timed joint trajectories: the time-optimal timing of a joint path within the crane's speeds and accelerations.

:func:`time_parametrize` takes joint waypoints ``(N, 7)`` and returns a :class:`Trajectory` sampled at
``rate_hz`` (50 Hz by default), rest to rest. The steps (docs/motion.md has the derivation and the
measurements behind the choices):

1. The path ``q(s)`` follows the straight joint-space line between two waypoints and rounds each corner
   within the first and last ``blend`` share of the segments (0.25 by default): a shape-preserving piecewise
   cubic (scipy's PCHIP, one per joint) through the waypoints and the points that cut each segment into
   ``ceil(1 / blend)`` equal pieces, exactly linear between collinear points. Each joint moves monotonically
   between two waypoints and never leaves the range they span: no overshoot of a joint limit. The path
   parameter ``s`` [s] is the time each segment takes at its slowest joint's top speed.
2. toppra (time-optimal path parameterization by reachability analysis) finds the largest path speed
   ``sd(s)`` at grid points ``s_i`` within ``|q'(s) sd| <= v`` and ``|q'(s) sdd + q''(s) sd^2| <= a``;
   between grid points the path acceleration ``sdd`` is constant, so ``s(t)`` is piecewise quadratic.
   The grid holds every knot of the path, a point just before each (PCHIP's ``q''`` jumps there), at least
   ``GRID_PER_PIECE`` intervals between two knots and points at most ``grid_step`` [s] of path apart.
3. The grid only checks the limits at its points. The timing is then stretched uniformly by the least
   factor ``k >= 1`` that brings every sample within the limits (velocities scale by ``1/k``,
   accelerations by ``1/k^2``): every sample of the answer is within the limits to float rounding
   (relative 1e-12); the stretch is reported as :attr:`Trajectory.time_scale` (at most 1.015 on the lift paths
   of docs/motion.md).
4. With a ``check`` (the obstacles of a site: :meth:`robocrane.planning.LiftProblem.motion_failures`, the env's
   swept check between consecutive samples), the samples are checked; each corner whose rounded stretch a
   refused motion touches is rounded within half its share, and steps 1-3 run again, until no rounded corner
   is refused. A corner below ``MIN_BLEND_SHARE`` of ``blend`` is not rounded: the path stops at its waypoint
   (the stretches between stops are timed rest to rest, one after the other, each stop a sample), so there it
   is exactly the waypoints' joint-space lines. The rounding is local: a corner's share changes the path
   within that share of its two segments only.
5. Where toppra finds no timing for a stretch (its LP solver fails numerically on a short motion between long
   ones), that stretch stops at each of its corners instead; waypoints closer than ``MIN_SEGMENT_S`` of motion
   are one waypoint (docs/motion.md, "Where toppra finds no timing").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from robocrane._checks import FloatArray, check_real
from robocrane.errors import BackendUnavailableError, InvalidInputError, RobocraneError
from robocrane.motion.corners import (
    MIN_BLEND_SHARE,
    MotionCheck,
    refused_motions,
    subdivided,
    tightened,
    touched_corners,
)

if TYPE_CHECKING:  # pragma: no cover
    from robocrane.kinematics.crane import Crane

__all__ = ["BLEND", "GRID_STEP_S", "MIN_BLEND_SHARE", "MIN_SEGMENT_S", "MotionCheck", "RATE_HZ", "Trajectory",
           "time_parametrize"]

#: Default sample rate of a trajectory [Hz]: 50 Hz, the cycle of a crane's proportional-valve controller.
RATE_HZ = 50.0
#: Default share of each segment where the path may round a corner (docs/motion.md: the measured trade-off).
BLEND = 0.25
#: Largest spacing of toppra's grid along the path [s of path at top speed] (docs/motion.md: its measurement).
GRID_STEP_S = 0.1
#: Fewest grid intervals between two knots of the path.
GRID_PER_PIECE = 8
#: A sample may exceed a limit by this relative amount (float rounding of the time stretch).
LIMIT_TOLERANCE = 1e-12
#: Consecutive waypoints closer than this [s of motion at the joints' top speeds] are one waypoint: toppra finds no
#: timing for a motion shorter than about 1e-8 s (measured on straight motions; docs/motion.md).
MIN_SEGMENT_S = 1e-6
#: Rounds of stretching the timing until every output sample is within the limits.
MAX_ROUNDS = 20


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A joint trajectory sampled in time, rest to rest.

    Attributes:
        t: Sample times ``(n,)`` [s], from 0, strictly increasing.
        q: Joint values ``(n, 7)`` [rad, m].
        qd: Joint velocities ``(n, 7)`` [rad/s, m/s].
        qdd: Joint accelerations ``(n, 7)`` [rad/s^2, m/s^2].
        crane: The crane whose joints these are.
        time_scale: The uniform stretch applied after toppra to keep every sample within the limits (1: the
            largest of the stretches between two stops).
        corner_blends: Each inner waypoint's rounding share ``(N - 2,)`` of the distinct waypoints: ``blend``
            (its effective value ``1 / ceil(1 / blend)``) where untouched, less where a check tightened the
            corner, 0 where the crane stops at the waypoint (exactly the joint-space lines there).
        refused: The motions ``i - 1 -> i`` (sample indices) the check still refused, all on the waypoints' own
            joint-space lines, none within a rounded corner; empty without a check or when it passed.
    """

    t: FloatArray
    q: FloatArray
    qd: FloatArray
    qdd: FloatArray
    crane: Crane = field(repr=False)
    time_scale: float = 1.0
    corner_blends: FloatArray = field(default_factory=lambda: np.zeros(0))
    refused: Any = field(default_factory=lambda: np.zeros(0, dtype=np.int64))

    def __post_init__(self) -> None:
        from robocrane.kinematics.crane import Crane

        if not isinstance(self.crane, Crane):
            raise InvalidInputError(f"Trajectory.crane must be a Crane, got {self.crane!r}")
        t = np.array(self.t, dtype=np.float64)
        if t.ndim != 1 or len(t) < 2:
            raise InvalidInputError(f"a trajectory needs at least 2 samples in a 1-D t, got shape {t.shape}")
        if not np.all(np.isfinite(t)):
            raise InvalidInputError(f"t must be finite, got {float(t[~np.isfinite(t)][0])!r} at index "
                                    f"{int(np.flatnonzero(~np.isfinite(t))[0])}")
        step = np.flatnonzero(np.diff(t) <= 0)
        if step.size:
            i = int(step[0])
            raise InvalidInputError(f"t must increase strictly, got {float(t[i])!r} s then {float(t[i + 1])!r} s "
                                    f"(samples {i} and {i + 1})")
        object.__setattr__(self, "t", _frozen(t))
        for name in ("q", "qd", "qdd"):
            values = self.crane.check_q(getattr(self, name))
            if values.shape != (len(t), 7):
                raise InvalidInputError(f"{name} must have shape ({len(t)}, 7) like t, got {values.shape}")
            object.__setattr__(self, name, _frozen(values))
        self.crane.check_limits(self.q, tol=1e-9)
        object.__setattr__(self, "corner_blends", _frozen(np.asarray(self.corner_blends, dtype=np.float64)))
        refused = np.array(self.refused, dtype=np.int64)
        refused.setflags(write=False)
        object.__setattr__(self, "refused", refused)

    @property
    def duration(self) -> float:
        """The time from the first to the last sample [s]."""
        return float(self.t[-1] - self.t[0])

    def limit_ratios(self) -> tuple[FloatArray, FloatArray]:
        """Each joint's largest ``|qd| / velocity limit`` and ``|qdd| / acceleration limit`` over the samples."""
        v = np.max(np.abs(self.qd), axis=0) / self.crane.velocity_limits
        a = np.max(np.abs(self.qdd), axis=0) / self.crane.acceleration_limits
        return v, a


def time_parametrize(crane: Crane, path_q: Any, *, rate_hz: float = RATE_HZ, blend: float = BLEND,
                     grid_step: float = GRID_STEP_S, check: MotionCheck | None = None) -> Trajectory:
    """The time-optimal rest-to-rest timing of the joint path through ``path_q`` within the crane's limits.

    Args:
        crane: The crane; its ``velocity_limits`` and ``acceleration_limits`` bound every joint.
        path_q: Joint waypoints ``(N, 7)`` [rad, m], N >= 2, within the joint limits; a waypoint less than
            :data:`MIN_SEGMENT_S` of motion from the one before is dropped (repeats included).
        rate_hz: Sample rate of the answer [Hz] (the last sample is the end of the motion, and each stop at a
            waypoint is a sample).
        blend: The share of each segment, at either end, where the path may leave the straight joint-space
            line between two waypoints to round the corner (in (0, 1]; 1: a cubic through the waypoints only).
        grid_step: Largest spacing of toppra's grid [s of path at top speed].
        check: The obstacles' verdict on the answer's samples (a site's swept check, e.g.
            :meth:`robocrane.planning.LiftProblem.motion_failures`): given the samples ``(n, 7)``, the indices
            ``i`` of the motions ``q[i - 1] -> q[i]`` it refuses. A refused motion within a rounded corner
            halves that corner's blend, down to a stop at the waypoint (module docstring, step 4); ``None``:
            no check.

    Returns:
        The :class:`Trajectory`, rest to rest, every sample within the limits (relative tolerance 1e-12); with
        a check, no rounded corner of it refused (:attr:`Trajectory.corner_blends`,
        :attr:`Trajectory.refused`).

    Raises:
        InvalidInputError: On NaN or infinite waypoints, fewer than 2 distinct waypoints, a waypoint outside
            the joint limits (:class:`~robocrane.errors.JointLimitError`), a non-positive rate or grid step,
            or a blend outside (0, 1]; when ``check`` answers anything but motion indices in [1, n).
        BackendUnavailableError: Without toppra (``pip install "robocrane[motion]"``).
        RobocraneError: Where toppra finds no timing even for the straight motion between two waypoints (none of
            the random paths of docs/motion.md).
    """
    from robocrane.kinematics.crane import Crane

    if not isinstance(crane, Crane):
        raise InvalidInputError(f"crane must be a robocrane.Crane, got {crane!r}")
    rate = _positive(rate_hz, "rate_hz", "Hz")
    step = _positive(grid_step, "grid_step", "s")
    share = check_real(blend, "blend")
    if not 0.0 < share <= 1.0:
        raise InvalidInputError(f"blend must be in (0, 1], the share of a segment where corners are rounded, "
                                f"got {blend!r}")
    way = _waypoints(crane, path_q)
    parts = math.ceil(1.0 / share - 1e-9)
    corners = np.full(len(way) - 2, 1.0 / parts)  # each inner waypoint's rounding share, both sides
    refused = np.zeros(0, dtype=np.int64)
    while True:
        try:
            t, q, qd, qdd, u, scale = _timed(crane, way, parts, corners, rate, step)
        except _Untimed as failed:  # a stretch toppra cannot time stops at its corners instead of rounding them
            if not failed.corners.size:  # (a stretch's inner corners are all rounded: stops end stretches)
                raise RobocraneError(f"toppra found no timing for the straight motion to waypoint {failed.end} "
                                     f"({failed.code})") from None
            corners = corners.copy()
            corners[failed.corners] = 0.0
            continue
        if check is None:
            break
        refused = refused_motions(check(q), len(q))
        touched = touched_corners(refused, u, corners)
        if not touched.size:
            break
        corners = tightened(corners, touched, parts)
    return Trajectory(t, q, qd, qdd, crane, time_scale=scale, corner_blends=corners, refused=refused)


def _timed(crane: Crane, way: FloatArray, parts: int, corners: FloatArray, rate: float,
           step: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, float]:
    """The timing of the waypoints ``way`` with the corners' shares ``corners``: one rest-to-rest motion per stretch
    between two stops (a corner of share 0 is a stop), joined; and each sample's position along the waypoints."""
    stops = [0, *(int(i) + 1 for i in np.flatnonzero(corners == 0.0)), len(way) - 1]
    shares = np.concatenate([[0.0], corners, [0.0]])
    pieces = []
    for a, b in zip(stops[:-1], stops[1:], strict=True):
        try:
            pieces.append(_timed_stretch(crane, way[a:b + 1], parts, shares[a:b + 1], rate, step))
        except _Untimed as failed:
            raise _Untimed(failed.code, np.arange(a, b - 1), b) from None  # the stretch's inner corners
    t: list[FloatArray] = []
    q: list[FloatArray] = []
    qd: list[FloatArray] = []
    qdd: list[FloatArray] = []
    u: list[FloatArray] = []
    end, scale = 0.0, 1.0
    for a, (pt, pq, pqd, pqdd, pu, piece_scale) in zip(stops[:-1], pieces, strict=True):
        first = 0 if a == 0 else 1  # a stop is the previous stretch's last sample
        t.append(pt[first:] + end)
        q.append(pq[first:])
        qd.append(pqd[first:])
        qdd.append(pqdd[first:])
        u.append(pu[first:] + a)
        end, scale = float(t[-1][-1]), max(scale, piece_scale)
    return (np.concatenate(t), np.concatenate(q), np.concatenate(qd), np.concatenate(qdd), np.concatenate(u), scale)


def _timed_stretch(crane: Crane, way: FloatArray, parts: int, shares: FloatArray, rate: float,
                   step: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, float]:
    """Steps 1 to 3 of the module docstring for waypoints ``way`` from rest to rest, its inner corners rounded
    within ``shares[1:-1]``: samples ``t, q, qd, qdd``, each sample's position along ``way`` and the stretch."""
    q, at = subdivided(way, parts, shares)
    v, a = crane.velocity_limits, crane.acceleration_limits
    knots = np.concatenate([[0.0], np.cumsum(np.max(np.abs(np.diff(q, axis=0)) / v, axis=1))])
    from scipy.interpolate import PchipInterpolator

    path = PchipInterpolator(knots, q, axis=0)
    grid = _grid(knots, step)
    speed = _toppra_speeds(path, knots, grid, v, a)
    law = _TimeLaw(grid, speed)
    # The least stretch that keeps a dense set of instants (the grid's times and 4 instants per output sample)
    # within the limits, then raised until the output samples themselves are: usually at once.
    dense = np.union1d(law.times, _sample_times(law.duration, 4.0 * rate))
    scale = _worst_ratio(law.evaluate(path, dense)[2:], v, a)
    scale = scale if scale > 1.0 + LIMIT_TOLERANCE else 1.0  # within the limits but for rounding: no stretch
    for _ in range(MAX_ROUNDS):
        t = _sample_times(law.duration * scale, rate)
        s_t, q_t, qd_t, qdd_t = law.evaluate(path, t / scale)
        qd_t /= scale
        qdd_t /= scale * scale
        worst = _worst_ratio((qd_t, qdd_t), v, a)
        if worst <= 1.0 + LIMIT_TOLERANCE:
            break
        scale *= worst * (1.0 + 1e-9)
    else:  # pragma: no cover - each round raises the stretch by at least the excess it found
        raise RobocraneError(f"the timing exceeds the limits by {worst - 1.0:.3g} after {MAX_ROUNDS} stretches")
    q_t = np.clip(q_t, crane.limits.lower, crane.limits.upper)  # PCHIP keeps within; this removes rounding
    ends = knots[at]  # the waypoints' path parameters: s is linear in the share of each segment
    return t, q_t, qd_t, qdd_t, np.interp(s_t, ends, np.arange(len(ends), dtype=np.float64)), scale


def _worst_ratio(motion: tuple[FloatArray, FloatArray], v: FloatArray, a: FloatArray) -> float:
    """The stretch that brings ``(qd, qdd)`` within the limits: ``max(|qd| / v, sqrt(|qdd| / a))``."""
    qd, qdd = motion
    return max(float(np.max(np.abs(qd) / v)), math.sqrt(float(np.max(np.abs(qdd) / a))))


class _TimeLaw:
    """``s(t)`` piecewise quadratic: the path speed ``speed[i]`` at ``grid[i]``, constant path acceleration between."""

    def __init__(self, grid: FloatArray, speed: FloatArray) -> None:
        ds = np.diff(grid)
        self.grid, self.speed = grid, speed
        self.accel = (speed[1:] ** 2 - speed[:-1] ** 2) / (2.0 * ds)
        self.times = np.concatenate([[0.0], np.cumsum(2.0 * ds / (speed[:-1] + speed[1:]))])
        self.duration = float(self.times[-1])

    def evaluate(self, path: Any, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """s, q, qd and qdd at times ``t`` (chain rule: qd = q' sd, qdd = q' sdd + q'' sd^2)."""
        i = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.accel) - 1)
        dt = t - self.times[i]
        sdd = self.accel[i]
        sd = np.maximum(self.speed[i] + sdd * dt, 0.0)
        s = np.minimum(self.grid[i] + self.speed[i] * dt + 0.5 * sdd * dt * dt, self.grid[-1])
        d1, d2 = path(s, 1), path(s, 2)
        return s, path(s), d1 * sd[:, None], d1 * sdd[:, None] + d2 * (sd * sd)[:, None]


def _toppra_speeds(path: Any, knots: FloatArray, grid: FloatArray, v: FloatArray, a: FloatArray) -> FloatArray:
    """toppra's largest path speed at each grid point, starting and ending at rest."""
    try:
        import toppra.algorithm
        import toppra.constraint
    except ImportError as exc:
        raise BackendUnavailableError('time_parametrize needs toppra: pip install "robocrane[motion]"') from exc
    import logging

    logging.getLogger("toppra").setLevel(logging.ERROR)  # toppra logs every solve at INFO/WARNING
    geometric = _PathForToppra(path, knots)
    constraints = [
        toppra.constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
        toppra.constraint.JointAccelerationConstraint(
            np.stack([-a, a], axis=1), discretization_scheme=toppra.constraint.DiscretizationType.Interpolation),
    ]
    solver = toppra.algorithm.TOPPRA(constraints, geometric, gridpoints=grid, solver_wrapper="seidel")
    solver.compute_parameterization(0.0, 0.0)
    speed = solver.problem_data.sd_vec
    if speed is None or not np.all(np.isfinite(speed)):  # numerically: velocity and acceleration bounds always admit
        raise _Untimed(str(solver.problem_data.return_code))  # a stop, but seidel's LPs fail on uneven pieces
    return np.maximum(np.asarray(speed, dtype=np.float64), 0.0)


class _Untimed(Exception):
    """toppra found no timing for a stretch: its return ``code``, and (raised by :func:`_timed`) the indices of the
    stretch's inner corners and its last waypoint ``end``."""

    def __init__(self, code: str, corners: Any = None, end: int = 0) -> None:
        super().__init__(code)
        self.code, self.corners, self.end = code, corners, end


class _PathForToppra:
    """The scipy path in the form toppra reads a geometric path: ``path(s, order)``, ``dof``, ``path_interval``."""

    def __init__(self, path: Any, knots: FloatArray) -> None:
        self._derivatives = (path, path.derivative(1), path.derivative(2))
        self.dof = 7
        self.path_interval = np.array([knots[0], knots[-1]])

    def __call__(self, s: Any, order: int = 0) -> Any:
        return self._derivatives[order](s)


def _grid(knots: FloatArray, step: float) -> FloatArray:
    """Every knot, a point just before each inner knot, and points at most ``step`` apart, GRID_PER_PIECE at least
    between two knots (the corners' pieces are short and curved)."""
    pieces = [np.linspace(knots[i], knots[i + 1],
                          max(GRID_PER_PIECE, math.ceil((knots[i + 1] - knots[i]) / step)) + 1)[:-1]
              for i in range(len(knots) - 1)]
    seg = np.diff(knots)
    before = knots[1:-1] - 1e-4 * np.minimum(seg[:-1], seg[1:])  # q'' of PCHIP jumps at a knot: check both sides
    return np.unique(np.concatenate([*pieces, before, knots[-1:]]))


def _sample_times(duration: float, rate: float) -> FloatArray:
    n = max(1, math.ceil(duration * rate - 1e-9))
    return np.concatenate([np.arange(n, dtype=np.float64) / rate, [duration]])


def _waypoints(crane: Crane, path_q: Any) -> FloatArray:
    """The waypoints to time: a waypoint less than :data:`MIN_SEGMENT_S` of motion from the last one kept is left
    out (the last waypoint replaces the one before it instead, so the path still ends exactly there)."""
    q = crane.check_q(path_q)
    if q.ndim != 2:
        raise InvalidInputError(f"path_q must be an (N, 7) array of waypoints, got shape {q.shape}")
    crane.check_limits(q)
    v = crane.velocity_limits
    keep = [0]
    for i in range(1, len(q)):
        if np.max(np.abs(q[i] - q[keep[-1]]) / v) >= MIN_SEGMENT_S:
            keep.append(i)
        elif i == len(q) - 1 and len(keep) > 1:
            keep[-1] = i
    if len(keep) < 2:
        raise InvalidInputError(f"path_q needs at least 2 distinct waypoints to move through, got 1 (of {len(q)} "
                                f"rows; waypoints less than {MIN_SEGMENT_S:g} s of motion at the joints' top speeds "
                                f"apart count as one)")
    return q[keep]


def _positive(value: Any, what: str, unit: str) -> float:
    number = check_real(value, what)
    if number <= 0:
        raise InvalidInputError(f"{what} must be a positive number of {unit}, got {value!r}")
    return number


def _frozen(values: FloatArray) -> FloatArray:
    out = np.array(values, dtype=np.float64)
    out.setflags(write=False)
    return out
