"""The exact workspace (issue 3): agreement with the solver, nearest points, reasons and envelopes.

Independent references: a bounded numerical optimizer (scipy) and dense FK sampling for the distance
from a target to the workspace, and the reach limits worked by hand (l3 + Dmax, l3 cos 80 deg).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial import cKDTree

import robocrane
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics import workspace


@pytest.fixture(scope="module")
def box_points() -> np.ndarray:
    """Points in a box around the crane (about a quarter of them reachable)."""
    return np.random.default_rng(8).uniform([-22, -22, -16], [22, 22, 26], size=(20_000, 3))


@pytest.fixture(scope="module")
def cloud(crane: robocrane.Crane) -> np.ndarray:
    """300,000 reachable points: FK of uniform in-limit configurations (the dense reference)."""
    q = crane.random_configurations(300_000, np.random.default_rng(9))
    return crane.position(q)


def test_reachable_and_the_solver_never_disagree(crane: robocrane.Crane, box_points) -> None:
    inside = crane.reachable(box_points)
    assert 0.15 < inside.mean() < 0.5
    solved = crane.ik_batch(box_points)
    np.testing.assert_array_equal(inside, solved.success)
    assert np.abs(crane.chain.fk(solved.q[inside])[:, :3, 3] - box_points[inside]).max() < 1e-9
    out = np.empty(7)
    k = cf.unpack(crane.geometry)
    fast = np.array([cf.solve(k, *p, crane.home, cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, out)
                     for p in box_points[:4000].tolist()])
    np.testing.assert_array_equal(fast, inside[:4000])
    start = crane.random_configurations(1, np.random.default_rng(1))[0]
    np.testing.assert_array_equal(crane.ik_batch(box_points[:4000], q0=start).success, inside[:4000])


def _distance_by_optimizer(crane: robocrane.Crane, point: np.ndarray, rng: np.random.Generator) -> float:
    """Least distance from ``point`` to the boom tip over the box of joint limits, by multi-start L-BFGS-B.

    The tip depends on d4..d7 through their sum D only, so the variables are (t1, t2, t3, D); the cost
    and its gradient are equations 4-6 written out here.
    """
    d_min, d_max = crane.extension_range
    lo = np.append(crane.limits.lower[:3], d_min)
    hi = np.append(crane.limits.upper[:3], d_max)
    l1, l3 = crane.l1, crane.l3
    px, py, pz = point.tolist()

    def cost(v: np.ndarray) -> tuple[float, np.ndarray]:
        t1, t2, t3, ext = v.tolist()
        c1, s1, c2, s2 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2)
        cp, sp = math.cos(t2 + t3), math.sin(t2 + t3)
        radial, height = l3 * c2 + ext * sp, l1 - l3 * s2 + ext * cp
        ex, ey, ez = c1 * radial - px, s1 * radial - py, height - pz
        along = ex * c1 + ey * s1   # d/dR of the horizontal part
        grad = [2 * radial * (ey * c1 - ex * s1),
                2 * (along * (-l3 * s2 + ext * cp) + ez * (-l3 * c2 - ext * sp)),
                2 * (along * ext * cp - ez * ext * sp),
                2 * (along * sp + ez * cp)]
        return ex * ex + ey * ey + ez * ez, np.array(grad)

    best = math.inf
    azimuth = math.atan2(py, px)  # start from each slew facing the target or its opposite
    slews = [azimuth + n * math.pi for n in range(-3, 4) if lo[0] <= azimuth + n * math.pi <= hi[0]]
    slews += [lo[0], hi[0]]  # and from the slew limits, where the nearest point is when no side faces the target
    starts = rng.uniform(lo, hi, size=(6 * len(slews), 4))
    starts[:, 0] = np.repeat(slews, 6)
    for start in starts:
        found = minimize(cost, start, jac=True, method="L-BFGS-B", bounds=list(zip(lo, hi, strict=True)),
                         options={"ftol": 1e-15, "gtol": 1e-12})
        best = min(best, float(found.fun))
    return math.sqrt(best)


def test_unreachable_points_have_no_configuration_closer_than_the_nearest_point(crane: robocrane.Crane,
                                                                                 box_points, cloud) -> None:
    # D is one variable here (d5..d7 = 0, d4 up to the full 13.6 m): the tip depends on the sum only.
    rng = np.random.default_rng(2)
    outside = box_points[~crane.reachable(box_points)][:20]
    near, dist = workspace.nearest_many(crane, outside)
    for point, d in zip(outside, dist, strict=True):
        assert d > 0.0
        found = _distance_by_optimizer(crane, point, rng)
        assert found >= d - 1e-7                      # nothing within the limits comes closer
        assert found <= d + 1e-4                      # and the optimizer finds the same distance
    assert crane.reachable(near).all()
    far = box_points[~crane.reachable(box_points)]
    near_all, dist_all = workspace.nearest_many(crane, far)
    sampled = cKDTree(cloud).query(far)[0]  # the nearest of 300,000 reachable samples
    assert (sampled >= dist_all - 1e-9).all()
    assert crane.reachable(near_all).all()


@pytest.mark.parametrize("azimuth_deg", [100.0, 115.0, 150.0, -120.0, 30.0])
def test_nearest_points_with_a_narrow_slew_window(crane: robocrane.Crane, crane_variant, azimuth_deg: float) -> None:
    # Slew -60..90 deg: at azimuth 100 and 115 deg neither the azimuth nor its opposite is inside the window, so
    # the nearest point lies in a slew limit's plane; at 150 and -120 deg only the opposite, at 30 deg both.
    narrow = crane_variant(crane, slew=(-60.0, 90.0))
    rng = np.random.default_rng(int(azimuth_deg) % 97)
    a = math.radians(azimuth_deg)
    radial, height = rng.uniform(-24.0, 24.0, 8), rng.uniform(-14.0, 22.0, 8)
    points = np.column_stack([radial * math.cos(a), radial * math.sin(a), height])
    points = points[~narrow.reachable(points)]
    assert len(points) >= 4
    near, dist = workspace.nearest_many(narrow, points)
    assert narrow.reachable(near).all()
    np.testing.assert_allclose(np.linalg.norm(near - points, axis=1), dist, rtol=1e-12)
    for point, d in zip(points, dist, strict=True):
        found = _distance_by_optimizer(narrow, point, rng)
        assert d - 1e-7 <= found <= d + 1e-4


@pytest.mark.parametrize("window", [(-60.0, 90.0), (10.0, 40.0), (0.0, 180.0)])
def test_no_sampled_configuration_is_nearer_with_a_narrow_slew_window(crane: robocrane.Crane, crane_variant,
                                                                       box_points, window) -> None:
    narrow = crane_variant(crane, slew=window)
    samples = narrow.position(narrow.random_configurations(200_000, np.random.default_rng(4)))
    outside = box_points[~narrow.reachable(box_points)]
    near, dist = workspace.nearest_many(narrow, outside)
    assert narrow.reachable(near).all()
    assert (cKDTree(samples).query(outside)[0] >= dist - 1e-9).all()


@pytest.mark.parametrize("seed", range(6))
def test_random_joint_windows_agree_with_sampled_configurations(crane: robocrane.Crane, crane_variant,
                                                                 seed: int) -> None:
    # Cranes with random slew, luff and fold windows (some with an outer-boom window): every sampled
    # configuration's tip is reachable and solved, the solver and the workspace test agree on a box of points, and
    # no sample is nearer to an unreachable point than its nearest reachable point.
    rng = np.random.default_rng(100 + seed)
    s0, l0, f0 = rng.uniform(-200, 150), rng.uniform(-170, 0), rng.uniform(-170, 60)
    windowed = crane_variant(crane, slew=(s0, rng.uniform(s0 + 10, 200)), luff=(l0, rng.uniform(l0 + 5, 90)),
                             fold=(f0, rng.uniform(f0 + 5, 170)))
    lower, upper = windowed.limits.lower, windowed.limits.upper
    phi_lo, phi_hi = lower[1] + lower[2], upper[1] + upper[2]
    if seed % 2:  # an outer-boom window over the middle of the range theta2 + theta3 takes
        windowed = windowed.with_outer_boom_window(phi_lo + 0.3 * (phi_hi - phi_lo), phi_lo + 0.8 * (phi_hi - phi_lo))
    q = windowed.random_configurations(150_000, rng)
    if windowed.outer_boom_window is not None:
        lo, hi = windowed.outer_boom_window
        q = q[(q[:, 1] + q[:, 2] >= lo) & (q[:, 1] + q[:, 2] <= hi)]
    samples = windowed.position(q)
    solved = windowed.ik_batch(samples[:5000])
    assert windowed.reachable(samples[:5000]).all() and solved.success.all()
    assert solved.position_error.max() < 1e-9
    box = rng.uniform([-22, -22, -16], [22, 22, 26], size=(4000, 3))
    inside = windowed.reachable(box)
    np.testing.assert_array_equal(windowed.ik_batch(box).success, inside)
    near, dist = workspace.nearest_many(windowed, box[~inside])
    assert windowed.reachable(near).all()
    assert (cKDTree(samples).query(box[~inside])[0] >= dist - 1e-9).all()


def test_just_outside_fails_and_on_the_envelope_solves(crane: robocrane.Crane, box_points) -> None:
    # A point on the segment from the nearest point N out to the target has N as its nearest point,
    # so N + 1e-6 m along that segment is outside; N itself is on the envelope and must be solved.
    outside = box_points[~crane.reachable(box_points)][:2000]
    near, dist = workspace.nearest_many(crane, outside)
    step = (outside - near) / dist[:, None]
    assert not crane.reachable(near + 1e-6 * step).any()
    assert not crane.ik_batch(near + 1e-6 * step).success.any()
    on = crane.ik_batch(near)
    assert on.success.all() and on.position_error.max() < 1e-9


def test_targets_at_the_joint_limits_are_solved(crane: robocrane.Crane) -> None:
    rng = np.random.default_rng(6)
    q = crane.random_configurations(3000, rng)
    for j in range(1, 7):
        q[j::7, j] = crane.limits.lower[j] if j % 2 else crane.limits.upper[j]
    targets = crane.chain.fk(q)[:, :3, 3]
    assert crane.reachable(targets).all()
    result = crane.ik_batch(targets)
    assert result.success.all() and result.position_error.max() < 1e-9


def test_reach_limits_by_hand(crane: robocrane.Crane) -> None:
    low, high = workspace.reach_limits(crane)
    assert high == pytest.approx(5.6 + 13.6, abs=1e-12)                  # outer boom in line: fold 90 deg
    assert low == pytest.approx(5.6 * math.cos(math.radians(80)), abs=1e-12)  # fold -80 deg, foot of the boom
    assert crane.reachable([high - 1e-6, 0.0, 3.0]) and not crane.reachable([high + 1e-6, 0.0, 3.0])
    assert crane.ik([high + 1e-6, 0.0, 3.0]).reason.startswith("the target is beyond the maximum reach by 1e-06 m")


def test_unreachable_reason_messages(crane: robocrane.Crane) -> None:
    assert workspace.unreachable_reason(crane, [8.0, 0.0, 6.0]) == ""
    assert workspace.unreachable_reason(crane, [25.0, 0.0, 3.0]) == (
        "the target is beyond the maximum reach by 5.8 m (the boom tip reaches at most 19.2 m from the "
        "inner-boom pivot at (0, 0, 3) m); the nearest reachable point is (19.2000, 0.0000, 3.0000) m (crane frame), "
            "5.8 m away")
    assert workspace.unreachable_reason(crane, [0.0, 0.0, 3.5]).startswith(
        "the target is below the minimum reach by 0.4724 m (the boom tip stays at least 0.9724 m from")
    blocked = workspace.unreachable_reason(crane, [12.0, 0.0, -3.0])
    assert blocked.startswith("the target is blocked by joint limits: the closest the boom tip gets is with joint "
                              "luff at its upper limit (10 deg) and joint fold at its upper limit (100 deg)")


def test_nearest_reachable_of_a_reachable_point_is_itself(crane: robocrane.Crane) -> None:
    point = np.array([8.0, 2.0, 6.0])
    np.testing.assert_array_equal(crane.nearest_reachable(point), point)
    np.testing.assert_allclose(crane.nearest_reachable([25.0, 0.0, 3.0]), [19.2, 0.0, 3.0], atol=1e-12)


@pytest.mark.parametrize("t", [50.0, 1e3, 1e6, 1e12, 1e14, 1e16, 1e20, 1e100, 1e200, 1e308])
def test_nearest_reachable_of_far_points_is_on_the_reach_sphere(crane: robocrane.Crane, t: float) -> None:
    # Far along (1, 1, 1) the nearest reachable point lies on the sphere of greatest reach around the pivot
    # (0, 0, l1), l3 + Dmax = 19.2 m (by hand; that part of the sphere is reached with the fold at 90 deg):
    # the pivot plus 19.2 m along the target's direction from it. Past 1e14 m the search alone lost it.
    pivot = np.array([0.0, 0.0, crane.l1])
    target = np.array([t, t, t])
    rel = target - pivot
    unit = rel / math.hypot(*(rel / t)) / t  # (no overflow of the squares)
    expected = pivot + 19.2 * unit
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no overflow warnings, whatever the size
        near = crane.nearest_reachable(target)
        _, dist = workspace.nearest_many(crane, target[None, :])
        result = crane.ik(target)
    np.testing.assert_allclose(near, expected, rtol=0, atol=1e-9)
    assert dist[0] == pytest.approx(math.hypot(*(rel / t)) * t - 19.2, rel=1e-12)
    assert not result.success and result.reason.startswith("the target is beyond the maximum reach")
    assert math.isfinite(result.position_error)


def test_reachable_shapes_and_bad_input(crane: robocrane.Crane) -> None:
    assert crane.reachable([8.0, 0.0, 6.0]).shape == ()
    grid = np.zeros((4, 5, 3))
    grid[..., 2] = 10.0
    assert crane.reachable(grid).shape == (4, 5)
    with pytest.raises(robocrane.InvalidInputError, match="points has 2 values but 3 are expected"):
        crane.reachable([1.0, 2.0])
    with pytest.raises(robocrane.InvalidInputError, match="non-finite"):
        crane.reachable([np.nan, 0.0, 1.0])
    with pytest.raises(robocrane.InvalidInputError):
        crane.nearest_reachable([1.0, 2.0])


def test_reachable_rz_is_the_plane_of_both_sides(crane: robocrane.Crane) -> None:
    r, z = np.meshgrid(np.linspace(0.0, 20.0, 81), np.linspace(-6.0, 23.0, 59))
    either = workspace.reachable_rz(crane, r, z) | workspace.reachable_rz(crane, -r, z)
    points = np.stack((r, np.zeros_like(r), z), axis=-1)
    np.testing.assert_array_equal(either, crane.reachable(points))


def test_envelope_polygon_matches_the_exact_test_on_a_grid(crane: robocrane.Crane) -> None:
    from matplotlib.path import Path

    loops = workspace.envelope_rz(crane)
    assert len(loops) == 1 and np.allclose(loops[0][0], loops[0][-1])
    vertices = loops[0]
    on = workspace.reachable_rz(crane, vertices[:, 0], vertices[:, 1])
    assert on.all()                                                    # the envelope lies in the workspace
    r, z = np.meshgrid(np.linspace(-14.0, 21.0, 351), np.linspace(-8.0, 25.0, 331))
    exact = workspace.reachable_rz(crane, r, z).ravel()
    grid = np.stack((r.ravel(), z.ravel()), axis=1)
    inside = Path(vertices).contains_points(grid)
    edge = cKDTree(vertices).query(grid)[0] < 0.1  # vertices are at most 0.05 m apart along the boundary
    assert edge.mean() < 0.05
    np.testing.assert_array_equal(inside[~edge], exact[~edge])
