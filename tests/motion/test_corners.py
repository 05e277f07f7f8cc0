"""The corners of a timed path: which corner a refused motion touches, the halving sequence, the path's points."""

from __future__ import annotations

import numpy as np

from robocrane.motion.corners import subdivided, tightened, touched_corners


def test_a_refused_motion_touches_the_corners_whose_rounded_stretch_it_overlaps() -> None:
    corners = np.array([0.25, 0.0625, 0.0])  # waypoints 1, 2, 3 of 5; waypoint 3 is a stop
    u = np.array([0.0, 0.5, 0.7, 0.9, 1.1, 1.5, 1.95, 2.05, 2.9, 3.0, 3.2, 4.0])
    assert touched_corners(np.array([2]), u, corners).tolist() == []         # 0.5 -> 0.7: on segment 0's line
    assert touched_corners(np.array([3, 4]), u, corners).tolist() == [0]     # within 0.25 of waypoint 1
    assert touched_corners(np.array([7]), u, corners).tolist() == [1]        # 1.95 -> 2.05, within 1/16 of 2
    assert touched_corners(np.array([6]), u, corners).tolist() == [1]        # 1.5 -> 1.95 ends within 1/16 of 2
    assert touched_corners(np.array([9, 10]), u, corners).tolist() == []     # at the stop: exactly the lines
    assert touched_corners(np.array([], dtype=np.int64), u, corners).tolist() == []


def test_a_corner_halves_down_to_a_stop() -> None:
    shares, seen = np.array([0.25, 0.25]), []
    for _ in range(7):
        shares = tightened(shares, np.array([0]), 4)
        seen.append(float(shares[0]))
    assert seen == [0.125, 0.0625, 0.03125, 0.015625, 0.0, 0.0, 0.0] and shares[1] == 0.25


def test_the_points_cut_a_tightened_corner_at_its_share() -> None:
    q = np.array([[0.0] * 7, [1.0] * 7, [1.0, 3.0, 1.0, 1.0, 1.0, 1.0, 1.0]])
    points, at = subdivided(q, 4, np.array([0.0, 0.0625, 0.0]))
    assert at.tolist() == [0, 5, 10]
    np.testing.assert_allclose(points[:5, 0], [0.0, 0.25, 0.5, 0.75, 0.9375])  # 1/16 before waypoint 1
    np.testing.assert_allclose(points[5:10, 1], [1.0, 1.125, 1.5, 2.0, 2.5])   # 1/16 after it (of 2 rad)
    np.testing.assert_array_equal(points[-1], q[-1])
