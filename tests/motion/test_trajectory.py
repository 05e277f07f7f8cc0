"""time_parametrize: hand-computed trapezoids and triangles, every limit at every sample, refusals, and the corners
a check refuses rounded less."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError, JointLimitError
from robocrane.motion import Trajectory, time_parametrize
from robocrane.motion.trajectory import LIMIT_TOLERANCE

DEG = math.pi / 180.0


def _trapezoid(distance: float, v: float, a: float, t: np.ndarray) -> tuple[float, np.ndarray]:
    """The rest-to-rest minimum-time profile by hand: (duration, speed at t); a triangle when v is never reached."""
    t_acc = min(v / a, math.sqrt(distance / a))
    top = a * t_acc
    duration = 2.0 * t_acc + (distance - a * t_acc**2) / top
    return duration, np.clip(np.minimum.reduce([a * t, np.full_like(t, top), a * (duration - t)]), 0.0, None)


@pytest.mark.parametrize(("joint", "distance", "by_hand"), [
    (0, 90 * DEG, 9.5),                      # slew 90 deg at 12 deg/s, 6 deg/s^2: 2 s + 5.5 s + 2 s
    (0, 20 * DEG, 2 * math.sqrt(20 / 6)),    # a triangle: peak 10.95 deg/s at 1.826 s
    (1, -30 * DEG, 6.0),                     # luff 30 deg up at 6 deg/s, 6 deg/s^2: 1 s + 4 s + 1 s
    (4, 2.6, 11.4),                          # tele2 out at 0.25 m/s, 0.25 m/s^2: 1 s + 9.4 s + 1 s
])
def test_a_single_joint_move_is_the_hand_computed_trapezoid(crane: robocrane.Crane, joint: int,
                                                            distance: float, by_hand: float) -> None:
    start = crane.home.copy()
    end = start.copy()
    end[joint] += distance
    v, a = crane.velocity_limits[joint], crane.acceleration_limits[joint]
    # toppra solves on a grid: where the switch from accelerating to cruising falls between two grid points the
    # answer is a little slower there; the error shrinks with the grid (default 0.1 s of path, then 0.01 s)
    for grid_step, duration_tol, speed_tol in ((0.1, 5e-4, 2e-2), (0.01, 2e-5, 2e-3)):
        traj = time_parametrize(crane, [start, end], grid_step=grid_step)
        duration, speed = _trapezoid(abs(distance), v, a, traj.t)
        assert by_hand == pytest.approx(duration, rel=1e-12)
        assert duration <= traj.duration <= duration * (1 + duration_tol)
        np.testing.assert_allclose(np.abs(traj.qd[:, joint]), speed, rtol=0, atol=speed_tol * v)
        others = [k for k in range(7) if k != joint]
        assert np.all(traj.q[:, others] == start[others]) and np.all(traj.qd[:, others] == 0.0)
        np.testing.assert_allclose(traj.q[[0, -1]], [start, end], atol=1e-12)
        assert traj.time_scale == 1.0


def _check_limits(crane: robocrane.Crane, traj: Trajectory) -> None:
    tol = 1.0 + LIMIT_TOLERANCE
    assert np.all(np.abs(traj.qd) <= crane.velocity_limits * tol)
    assert np.all(np.abs(traj.qdd) <= crane.acceleration_limits * tol)
    assert np.all(traj.q >= crane.limits.lower) and np.all(traj.q <= crane.limits.upper)


def _check_rest_to_rest_through(traj: Trajectory, path: np.ndarray) -> None:
    np.testing.assert_allclose(traj.q[0], path[0], atol=1e-12)
    np.testing.assert_allclose(traj.q[-1], path[-1], atol=1e-12)
    assert np.all(traj.qd[[0, -1]] == 0.0) or np.abs(traj.qd[[0, -1]]).max() < 1e-9
    # the path passes through every waypoint: some sample lies within one sample's travel of it
    step = np.abs(np.diff(traj.q, axis=0)).max(axis=0)
    for waypoint in path:
        assert np.min(np.max(np.abs(traj.q - waypoint) - step, axis=1)) <= 1e-9


def _check_consistent(crane: robocrane.Crane, traj: Trajectory) -> None:
    """q is the integral of qd and qd of qdd: the trapezoid rule's error is below a dt^2 per sample."""
    dt = np.diff(traj.t)[:, None]
    a = crane.acceleration_limits
    assert np.all(np.abs(np.diff(traj.q, axis=0) - 0.5 * (traj.qd[1:] + traj.qd[:-1]) * dt) <= a * dt**2)
    assert np.all(np.abs(np.diff(traj.qd, axis=0)) <= a * dt * (1 + 1e-9))


def test_the_example_lift_respects_every_limit_at_every_sample(crane: robocrane.Crane,
                                                                lift_path: np.ndarray) -> None:
    traj = time_parametrize(crane, lift_path)
    _check_limits(crane, traj)
    _check_rest_to_rest_through(traj, lift_path)
    _check_consistent(crane, traj)
    v_ratio, a_ratio = traj.limit_ratios()
    assert max(v_ratio.max(), a_ratio.max()) > 0.99  # time-optimal: some joint runs at its limit
    np.testing.assert_allclose(np.diff(traj.t)[:-1], 1.0 / 50.0, rtol=1e-9)  # 50 Hz, the last step shorter
    assert 0 < traj.t[-1] - traj.t[-2] <= 1.0 / 50.0 + 1e-12


def test_random_paths_respect_every_limit(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    for _ in range(5):
        path = crane.random_configurations(6, rng)
        traj = time_parametrize(crane, path, rate_hz=20.0)
        _check_limits(crane, traj)
        _check_rest_to_rest_through(traj, path)
        _check_consistent(crane, traj)
        # no joint can beat its own rest-to-rest trapezoid over its largest excursion from the start
        lower = max(_trapezoid(float(np.max(np.abs(path[:, j] - path[0, j]))), crane.velocity_limits[j],
                               crane.acceleration_limits[j], np.zeros(1))[0] for j in range(7))
        assert traj.duration >= lower * (1 - 1e-9)
        assert 1.0 <= traj.time_scale < 1.05


def test_repeated_waypoints_are_dropped(crane: robocrane.Crane) -> None:
    end = crane.home.copy()
    end[0] += 90 * DEG
    traj = time_parametrize(crane, [crane.home, crane.home, end, end])
    assert traj.duration == time_parametrize(crane, [crane.home, end]).duration == pytest.approx(9.5, rel=1e-4)


def test_waypoints_closer_than_the_least_motion_are_one(crane: robocrane.Crane) -> None:
    # toppra finds no timing for a motion of 1e-12 s; such a waypoint is left out, the ends kept exactly
    end = crane.home.copy()
    end[0] += 90 * DEG
    near_home, near_end = crane.home.copy(), end.copy()
    near_home[0] += 1e-13
    near_end[0] -= 1e-13
    want = time_parametrize(crane, [crane.home, end])
    for path in ([crane.home, near_home, end], [crane.home, near_end, end], [crane.home, near_home, near_end, end]):
        traj = time_parametrize(crane, path)
        assert traj.duration == want.duration
        np.testing.assert_array_equal(traj.q, want.q)
    with pytest.raises(InvalidInputError, match="got 1 .of 2 rows; waypoints less than 1e-06 s of motion"):
        time_parametrize(crane, [crane.home, near_home])


#: Waypoints of a path toppra's solver finds no timing for with its corners rounded (the short motion 1 -> 2
#: between long ones: 0.15 s of 48 s at the top speeds), found by timing random paths.
UNTIMED_ROUNDED = [
    [-3.2756572437395293, -1.102373334152861, 0.11674593986008852, 4.741750881974398, 2.1287224265223372,
     0.5092143172674121, 2.2112988729547287],
    [1.5022027145392474, -0.7006821544376706, 0.8541036973768732, 5.0953862240638665, 2.539845439498649,
     2.3307234563140775, 1.8880804242560045],
    [1.53376754988944, -0.7025684158100733, 0.8507973377044693, 5.128101465510148, 2.5750652087309533,
     2.310447354639598, 1.88187023256442],
    [-0.8622060011820367, -0.7977303672757152, 0.8514497213096928, 5.244342258076492, 0.5722963725315566,
     2.394164773171566, 0.3645168443591443],
    [-0.5785220390500352, -0.3757820281989621, -0.45949519044408105, 4.499422497761028, 1.1020565853885844,
     1.3217882771882683, 1.2340753351050704],
]


def test_a_stretch_toppra_cannot_time_stops_at_its_corners(crane: robocrane.Crane) -> None:
    path = np.array(UNTIMED_ROUNDED)
    traj = time_parametrize(crane, path)
    assert traj.corner_blends.tolist() == [0.0, 0.0, 0.0]
    for waypoint in path:  # a sample at each waypoint, at rest
        at = int(np.argmin(np.abs(traj.q - waypoint).max(axis=1)))
        assert np.abs(traj.q[at] - waypoint).max() < 1e-12 and np.abs(traj.qd[at]).max() < 1e-12
    assert _off_lines(traj.q, path).max() < 1e-12  # exactly the waypoints' joint lines
    _check_limits(crane, traj)
    _check_rest_to_rest_through(traj, path)
    _check_consistent(crane, traj)


def test_the_trajectory_is_read_only(crane: robocrane.Crane) -> None:
    end = crane.home.copy()
    end[3] += 1.0
    traj = time_parametrize(crane, [crane.home, end])
    for name in ("t", "q", "qd", "qdd"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(traj, name)[0] = 1.0


@pytest.mark.parametrize(("path", "message"), [
    ([[0.0, -0.7, 0.7, 3.2, 0, 0, 0]], "path_q needs at least 2 distinct waypoints to move through, got 1 (of 1 rows;"),
    ([[0.0, -0.7, 0.7, 3.2, 0, 0, 0]] * 3, "path_q needs at least 2 distinct waypoints to move through, got 1 (of 3 "
                                           "rows; waypoints less than 1e-06 s of motion"),
    ([[0.0, -0.7, 0.7, 3.2, 0, 0, 0], [math.nan, -0.7, 0.7, 3.2, 0, 0, 0]],
     "q contains a non-finite value (nan) at index (1, 0)"),
    ([[0.0, -0.7, 0.7, 3.2, 0, 0]] * 2, "q has 6 values but 7 are expected"),
    ([0.0, -0.7, 0.7, 3.2, 0, 0, 0], "path_q must be an (N, 7) array of waypoints, got shape (7,)"),
])
def test_bad_paths_are_one_clear_error(crane: robocrane.Crane, path: list, message: str) -> None:
    with pytest.raises(InvalidInputError) as err:
        time_parametrize(crane, path)
    assert str(err.value).startswith(message)


def test_a_waypoint_outside_the_limits_names_the_joint(crane: robocrane.Crane) -> None:
    bad = crane.home.copy()
    bad[4] = 3.0  # tele2 beyond 2.6 m
    with pytest.raises(JointLimitError) as err:
        time_parametrize(crane, [crane.home, bad])
    assert err.value.joint == "tele2" and err.value.value == 3.0


@pytest.mark.parametrize(("option", "value", "message"), [
    ("blend", 0.0, "blend must be in (0, 1], the share of a segment where corners are rounded, got 0.0"),
    ("blend", 1.5, "blend must be in (0, 1], the share of a segment where corners are rounded, got 1.5"),
    ("rate_hz", 0.0, "rate_hz must be a positive number of Hz, got 0.0"),
    ("rate_hz", math.nan, "rate_hz must be finite, a real number (Python or numpy), got nan"),
    ("grid_step", -0.1, "grid_step must be a positive number of s, got -0.1"),
])
def test_bad_options(crane: robocrane.Crane, option: str, value: float, message: str) -> None:
    end = crane.home.copy()
    end[0] = 1.0
    with pytest.raises(InvalidInputError) as err:
        time_parametrize(crane, [crane.home, end], **{option: value})
    assert str(err.value) == message


def test_zero_limits_are_refused_before_any_timing(crane: robocrane.Crane) -> None:
    # A crane cannot hold a zero limit (its file is refused, ModelFileError; a spec, InvalidInputError), so
    # time_parametrize never divides by one.
    with pytest.raises(InvalidInputError, match="velocity limits must be 7 positive finite numbers"):
        robocrane.Crane(dataclasses.replace(crane.spec, velocity=np.zeros(7)))
    with pytest.raises(InvalidInputError, match="crane must be a robocrane.Crane"):
        time_parametrize("copma510", [crane.home, crane.home])  # type: ignore[arg-type]


@pytest.mark.parametrize(("t", "message"), [
    ([0.0, 1.0, 1.0], "t must increase strictly, got 1.0 s then 1.0 s (samples 1 and 2)"),
    ([0.0, math.nan, 2.0], "t must be finite, got nan at index 1"),
    ([0.0], "a trajectory needs at least 2 samples in a 1-D t, got shape (1,)"),
])
def test_a_trajectory_checks_its_samples(crane: robocrane.Crane, t: list, message: str) -> None:
    q = np.repeat(crane.home[None], len(t), axis=0)
    with pytest.raises(InvalidInputError) as err:
        Trajectory(np.array(t), q, q * 0, q * 0, crane)
    assert str(err.value) == message


def test_the_path_leaves_the_joint_lines_only_near_the_corners(crane: robocrane.Crane) -> None:
    # Three waypoints, a corner in the middle: every sample between the first and the last `blend` share of a
    # segment lies on the straight joint-space line between its waypoints.
    a = crane.home.copy()
    b = a.copy()
    b[0] += 60 * DEG
    b[4] += 1.0
    c = b.copy()
    c[1] -= 20 * DEG
    c[4] -= 0.5
    for blend in (0.125, 0.25):
        traj = time_parametrize(crane, [a, b, c], blend=blend)
        for start, end in ((a, b), (b, c)):
            change = end - start
            moving = change != 0
            share = (traj.q[:, moving] - start[moving]) / change[moving]  # 0 at start, 1 at end, per joint
            inside = np.all((share > blend) & (share < 1 - blend), axis=1)
            assert inside.sum() > 10
            np.testing.assert_allclose(share[inside], share[inside][:, :1].repeat(moving.sum(), axis=1), atol=1e-9)
        _check_limits(crane, traj)
    # rounding the corner over the whole segment is faster, over a quarter of it closer to the lines
    durations = [time_parametrize(crane, [a, b, c], blend=x).duration for x in (1.0, 0.25)]
    assert durations[0] < durations[1]


def _corner_path(crane: robocrane.Crane) -> np.ndarray:
    """Four waypoints, two corners through which the slew goes on (a joint that stops or turns back at a
    waypoint has PCHIP's zero slope there and keeps the corner on the lines)."""
    a = crane.home.copy()
    b = a.copy()
    b[0] += 60 * DEG
    b[4] += 1.0
    c = b.copy()
    c[0] += 30 * DEG
    c[1] -= 20 * DEG
    d = c.copy()
    d[0] += 40 * DEG
    d[4] += 1.0
    return np.stack([a, b, c, d])


def _off_lines(q: np.ndarray, path: np.ndarray) -> np.ndarray:
    """Each sample's joint-space distance [rad, m] to the nearest point of the waypoints' lines, by hand:
    the projection onto each segment, clipped to it."""
    best = np.full(len(q), np.inf)
    for start, end in zip(path[:-1], path[1:], strict=True):
        change = end - start
        s = np.clip((q - start) @ change / (change @ change), 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(q - (start + s[:, None] * change), axis=1))
    return best


def test_a_check_that_refuses_nothing_changes_nothing(crane: robocrane.Crane) -> None:
    path = _corner_path(crane)
    calls = []

    def accept(q: np.ndarray) -> list[int]:
        calls.append(len(q))
        return []

    free = time_parametrize(crane, path)
    checked = time_parametrize(crane, path, check=accept)
    assert calls == [len(free.t)]  # the returned samples are the ones checked
    assert np.array_equal(free.q, checked.q) and np.array_equal(free.t, checked.t)
    assert checked.corner_blends.tolist() == [0.25, 0.25] and checked.refused.size == 0


def test_a_refused_corner_is_rounded_less_and_only_that_corner(crane: robocrane.Crane) -> None:
    # The check refuses every motion ending farther than `tol` from the joint lines, as an obstacle just
    # inside the first corner would; the rounding's distance from the lines is proportional to the corner's
    # share (the piece is the same cubic Hermite, scaled), so each halving halves it.
    path = _corner_path(crane)
    free = time_parametrize(crane, path)
    off = _off_lines(free.q, path)
    near_b = np.linalg.norm(free.q - path[1], axis=1) < np.linalg.norm(free.q - path[2], axis=1)
    deepest_b = off[near_b].max()
    tol = deepest_b / 3.0  # two halvings bring corner b within: 1/4 of its rounding, below 1/3

    def refuse_b(q: np.ndarray) -> np.ndarray:
        closer = np.linalg.norm(q - path[1], axis=1) < np.linalg.norm(q - path[2], axis=1)
        return np.flatnonzero(closer & (_off_lines(q, path) > tol))

    traj = time_parametrize(crane, path, check=refuse_b)
    assert traj.corner_blends.tolist() == [0.0625, 0.25]
    assert traj.refused.size == 0 and refuse_b(traj.q).size == 0
    after = _off_lines(traj.q, path)
    closer = np.linalg.norm(traj.q - path[1], axis=1) < np.linalg.norm(traj.q - path[2], axis=1)
    assert after[closer].max() == pytest.approx(deepest_b / 4.0, rel=0.05)
    assert after[~closer].max() == pytest.approx(off[~near_b].max(), rel=1e-3)  # corner c untouched (resampled)
    assert traj.duration > free.duration  # a tighter corner is slower
    _check_limits(crane, traj)
    _check_consistent(crane, traj)


def test_a_corner_refused_to_the_end_stops_at_its_waypoint(crane: robocrane.Crane) -> None:
    # A check that refuses every motion near waypoint c, whatever the rounding: the corner's share halves to
    # MIN_BLEND_SHARE of blend, then the path stops there, exactly on the joint lines; what is still refused
    # lies on the lines and is reported.
    path = _corner_path(crane)

    def refuse_c(q: np.ndarray) -> np.ndarray:
        return np.flatnonzero(np.linalg.norm(q - path[2], axis=1) < 0.02)

    traj = time_parametrize(crane, path, check=refuse_c)
    assert traj.corner_blends.tolist() == [0.25, 0.0]
    stop = np.flatnonzero(np.all(traj.q == path[2], axis=1))
    assert stop.size == 1 and np.abs(traj.qd[stop]).max() < 1e-12  # a sample at the waypoint, at rest
    assert np.array_equal(traj.refused, refuse_c(traj.q)) and traj.refused.size > 0
    later = traj.q[stop[0]:]
    assert _off_lines(later, path[2:]).max() < 1e-12  # from the stop on: the line c -> d
    np.testing.assert_array_less(np.diff(traj.t), 1.0 / 50.0 + 1e-12)
    _check_limits(crane, traj)
    _check_rest_to_rest_through(traj, path)


@pytest.mark.parametrize("answer", [[0], [10**6], [1.5], [[1, 2]], ["a"]])
def test_a_check_answering_anything_but_motion_indices_is_refused(crane: robocrane.Crane, answer: list) -> None:
    with pytest.raises(InvalidInputError, match=r"check must return the indices i in \[1, "):
        time_parametrize(crane, _corner_path(crane), check=lambda q: answer)
