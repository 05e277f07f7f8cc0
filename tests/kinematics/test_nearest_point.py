"""Tests for robocrane/kinematics/nearest_point.py: the compiled nearest point of the boundary curves.

Against hand geometry (the COPMA 510's far arc: see tests/kinematics/test_envelope.py's docstring for the
plane), a hand-made arc and segment, dense samples of the curves, and the same code run uncompiled.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import closed_form, envelope, nearest_point
from robocrane.kinematics.workspace import curve_tables_of, nearest_many

L1, L3, DMAX = 3.0, 5.6, 13.6


@pytest.fixture(scope="module")
def lim() -> envelope.Planar:
    return envelope.Planar(robocrane.copma510().geometry)


def on_curves(curves: envelope.Curves, r: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`nearest_point.nearest_on_curves` of each point, with the distance (not its square)."""
    arcs, segs = nearest_point.curve_tables(curves)
    got = np.array([nearest_point.nearest_on_curves(arcs, segs, a, b) for a, b in zip(r, z, strict=True)])
    return got[:, 0], got[:, 1], np.sqrt(got[:, 2])


@pytest.mark.parametrize("t2_deg", [-70.0, -30.0, 0.0, 5.0])
def test_point_beyond_max_reach_projects_onto_the_far_arc(lim: envelope.Planar, t2_deg: float) -> None:
    t2 = math.radians(t2_deg)
    u = np.array([math.cos(t2), -math.sin(t2)])  # the in-line boom direction from O
    far = np.array([0.0, L1]) + 25.0 * u
    r, z, dist = on_curves(envelope.boundary_curves(lim), far[:1], far[1:])
    want = np.array([0.0, L1]) + (L3 + DMAX) * u
    np.testing.assert_allclose([r[0], z[0]], want, atol=1e-9)
    assert dist[0] == pytest.approx(25.0 - (L3 + DMAX), abs=1e-9)


def test_nearest_on_a_hand_made_arc_and_segment() -> None:
    # A quarter circle of radius 1 about the origin from +Z (0 deg) to +R (90 deg), and a segment (0,-3)-(2,-3).
    curves = envelope.Curves(np.array([[0.0, 0.0]]), np.array([1.0]), np.array([0.0]),
                             np.array([0.5 * math.pi]), np.array([[0.0, -3.0]]), np.array([[2.0, -3.0]]))
    r = np.array([2.0, -1.0, 1.0, -0.5, 1.0, 3.0])
    z = np.array([2.0, 1.0, -1.0, -1.0, -2.6, -3.5])
    got_r, got_z, dist = on_curves(curves, r, z)
    h = math.sqrt(0.5)
    want = np.array([
        [h, h],      # inside the sweep: radial projection
        [0.0, 1.0],  # at -45 deg: before the start, the start end
        [1.0, 0.0],  # at 135 deg: past the end, the far end
        [1.0, 0.0],  # at 206.6 deg: nearer the far end (1.80 m) than the start (2.06 m)
        [1.0, -3.0],  # above the segment: its foot
        [2.0, -3.0],  # past the segment's end: the end
    ])
    np.testing.assert_allclose(np.column_stack([got_r, got_z]), want, atol=1e-12)
    np.testing.assert_allclose(dist, np.hypot(want[:, 0] - r, want[:, 1] - z), atol=1e-12)
    assert dist[3] == pytest.approx(math.hypot(1.5, 1.0), abs=1e-12)


def test_empty_curves_give_infinite_distance() -> None:
    empty = envelope.Curves(np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros((0, 2)),
                            np.zeros((0, 2)))
    _, _, dist = on_curves(empty, np.array([1.0]), np.array([1.0]))
    assert dist[0] == math.inf


def sample(curves: envelope.Curves, n: int = 20000) -> np.ndarray:
    """Dense points of every arc and segment, ``(M, 2)``."""
    t = np.linspace(0.0, 1.0, n)
    pieces = [np.column_stack((c[0] + rad * np.sin(a + t * w), c[1] + rad * np.cos(a + t * w)))
              for c, rad, a, w in zip(curves.centers, curves.radii, curves.starts, curves.sweeps, strict=True)]
    pieces += [p0 + t[:, None] * (p1 - p0) for p0, p1 in zip(curves.seg_starts, curves.seg_ends, strict=True)]
    return np.vstack(pieces)


def test_nearest_on_the_copma_curves_matches_dense_samples(lim: envelope.Planar) -> None:
    curves = envelope.boundary_curves(lim)
    dense = sample(curves)
    rng = np.random.default_rng(5)
    r, z = rng.uniform(-25.0, 25.0, 300), rng.uniform(-20.0, 25.0, 300)
    got_r, got_z, dist = on_curves(curves, r, z)
    brute = np.hypot(dense[None, :, 0] - r[:, None], dense[None, :, 1] - z[:, None]).min(axis=1)
    # the samples are at most 19.2 m * 2 pi / 20000 = 6 mm apart: the brute force overestimates by less than 3 mm
    assert np.all(dist <= brute + 1e-12)
    assert np.all(brute - dist < 3e-3)
    np.testing.assert_allclose(np.hypot(got_r - r, got_z - z), dist, atol=1e-12)


def test_a_sweep_over_half_a_turn_holds_all_but_its_complement() -> None:
    # an arc of 270 deg from v-angle 0 (+Z) through +R: it misses the quarter between -90 deg and 0 (the -R, +Z one)
    curves = envelope.Curves(np.array([[0.0, 0.0]]), np.array([1.0]), np.array([0.0]), np.array([1.5 * math.pi]),
                             np.zeros((0, 2)), np.zeros((0, 2)))
    r = np.array([1.0, 0.0, -1.0, -1.0])
    z = np.array([0.0, -1.0, -0.1, 1.0])
    got_r, got_z, _ = on_curves(curves, r, z)
    want = np.array([[1.0, 0.0], [0.0, -1.0], [-1.0, -0.1 / math.hypot(1.0, 0.1)], [0.0, 1.0]])
    want[2, 0] = -1.0 / math.hypot(1.0, 0.1)
    np.testing.assert_allclose(np.column_stack([got_r, got_z]), want, atol=1e-12)


def test_compiled_nearest_equals_the_uncompiled_code() -> None:
    crane = robocrane.copma510().with_outer_boom_window(0.2, 2.5)
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    k = crane.geometry
    uncompiled = getattr(nearest_point.nearest, "py_func", nearest_point.nearest)
    rng = np.random.default_rng(8)
    for x, y, z in rng.uniform(-30.0, 30.0, (200, 3)).tolist() + [[0.0, 0.0, 40.0], [3e15, -1e14, 2e15]]:
        assert nearest_point.nearest(k, arcs, segs, x, y, z) == pytest.approx(uncompiled(k, arcs, segs, x, y, z),
                                                                                abs=1e-12, rel=1e-15)


def test_batched_nearest_equals_the_scalar_call() -> None:
    crane = robocrane.copma510()
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    points = np.random.default_rng(9).uniform(-30.0, 30.0, (100, 3))
    out, dist = np.empty((100, 3)), np.empty(100)
    nearest_point.nearest_many(crane.geometry, arcs, segs, points, out, dist)
    for i, (x, y, z) in enumerate(points.tolist()):
        assert (*out[i].tolist(), dist[i]) == nearest_point.nearest(crane.geometry, arcs, segs, x, y, z)


def unreachable_points(crane: robocrane.Crane, n: int, seed: int) -> np.ndarray:
    """``n`` points 23-35 m from the origin in random directions (at least 20 m from the COPMA 510's pivot at
    (0, 0, 3), beyond its 19.2 m reach, so outside the workspace), then three inside it that a fixed extension of
    8 m cannot reach."""
    rng = np.random.default_rng(seed)
    far = rng.normal(size=(n, 3))
    far *= (23.0 + 12.0 * rng.random(n))[:, None] / np.linalg.norm(far, axis=1)[:, None]
    return np.vstack([far, [[8.0, 3.0, 6.0], [4.0, -2.0, 9.0], [9.0, 1.0, 2.0]]])


@pytest.mark.parametrize("policy, value, knuckle", [(0, 0.0, 0), (2, 8.0, 1), (3, 0.3, 0), (1, 0.0, 0)])
def test_nearest_answer_reaches_the_nearest_point_or_keeps_the_start(policy: int, value: float,
                                                                     knuckle: int) -> None:
    crane = robocrane.copma510()
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    k, q0 = crane.geometry, crane.random_configurations(1, np.random.default_rng(5))[0]
    points = unreachable_points(crane, 200, 6)
    want_near, want_dist = nearest_many(crane, points)  # the workspace's own search, reachable points included
    if policy == 0:  # policy "nearest" fails exactly on unreachable targets: it is given no others
        points = points[:-3]
    for i, (x, y, z) in enumerate(points.tolist()):
        out = np.full(7, np.nan)
        nx, ny, nz, dist, verdict, error = nearest_point.nearest_answer(k, arcs, segs, x, y, z, q0, policy, value,
                                                                        knuckle, 0, out)
        assert (nx, ny, nz, dist) == (*want_near[i].tolist(), want_dist[i])
        tip = crane.chain.fk(out)[:3, 3]  # the DH chain's FK, not the closed form's
        assert verdict == 0 and bool(crane.limits.contains(out))
        assert error == pytest.approx(float(np.linalg.norm(tip - points[i])), abs=1e-9)
        if dist > 0.0:  # outside the workspace: at its nearest point, by the policy or by "nearest"
            np.testing.assert_allclose(tip, [nx, ny, nz], atol=1e-9)
        else:  # inside, but not with this fixed extension or luff: the start
            np.testing.assert_array_equal(out, q0)


def test_compiled_nearest_answer_equals_the_uncompiled_code() -> None:
    crane = robocrane.copma510().with_outer_boom_window(0.2, 2.5)
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    k, q0 = crane.geometry, crane.random_configurations(1, np.random.default_rng(7))[0]
    uncompiled = getattr(nearest_point.nearest_answer, "py_func", nearest_point.nearest_answer)
    for i, (x, y, z) in enumerate(unreachable_points(crane, 100, 8).tolist()):
        for policy, value in ((0, 0.0), (2, 9.0))[int(i >= 100):]:
            got, want = np.empty(7), np.empty(7)
            a = nearest_point.nearest_answer(k, arcs, segs, x, y, z, q0, policy, value, 0, 1, got)
            b = uncompiled(k, arcs, segs, x, y, z, q0, policy, value, 0, 1, want)
            assert a == pytest.approx(b, abs=1e-12, rel=1e-15)
            np.testing.assert_allclose(got, want, atol=1e-12, rtol=0.0)


def test_answer_many_equals_the_scalar_calls() -> None:
    crane = robocrane.copma510()
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    rng = np.random.default_rng(10)
    inside = crane.position(crane.random_configurations(50, rng))
    points = np.vstack([inside, unreachable_points(crane, 50, 11)[:-3]])
    q0 = crane.random_configurations(len(points), rng)
    n = len(points)
    q, near = np.empty((n, 7)), np.empty((n, 3))
    solved, verdict, error, dist = np.empty(n, dtype=np.bool_), np.empty(n, dtype=np.int64), np.empty(n), np.empty(n)
    nearest_point.answer_many(crane.geometry, arcs, segs, points, q0, 0, 0.0, 0, 0, q, solved, verdict, error, near,
                              dist)
    assert solved[:50].all() and not solved[50:].any()
    for i, (x, y, z) in enumerate(points.tolist()):
        out = np.empty(7)
        if solved[i]:
            want = closed_form.checked(crane.geometry, x, y, z, q0[i], 0, 0.0, 0, 0, out)
            assert (True, verdict[i], error[i]) == want and (*near[i], dist[i]) == (x, y, z, 0.0)
        else:
            *point, v, e = nearest_point.nearest_answer(crane.geometry, arcs, segs, x, y, z, q0[i], 0, 0.0, 0, 0, out)
            assert (*near[i], dist[i], verdict[i], error[i]) == (*point, v, e)
        np.testing.assert_array_equal(q[i], out)


def test_nearest_unreachable_equals_nearest_on_unreachable_points() -> None:
    crane = robocrane.copma510()
    arcs, segs = curve_tables_of(crane.geometry.tobytes())
    for x, y, z in unreachable_points(crane, 100, 12)[:100].tolist():
        assert nearest_point.nearest_unreachable(crane.geometry, arcs, segs, x, y, z) == \
            nearest_point.nearest(crane.geometry, arcs, segs, x, y, z)
