"""The closed-form IK backend (issue 3): exactness against independent FK, policies, branches, bad input.

References are independent of the solver: targets are the generic DH-chain FK of sampled in-limit
configurations, and the policies are checked against the law of cosines worked by hand.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import robocrane
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics.result import IKBranch

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def sampled(crane: robocrane.Crane) -> tuple[np.ndarray, np.ndarray]:
    """10,000 in-limit configurations and their boom tips by the generic DH chain (equation 2)."""
    q = crane.random_configurations(10_000, np.random.default_rng(3))
    return q, crane.chain.fk(q)[:, :3, 3]


def _chain_tip(crane: robocrane.Crane, q: np.ndarray) -> np.ndarray:
    return crane.chain.fk(q)[..., :3, 3]


def solve_point(crane: robocrane.Crane, x: float, y: float, z: float,
                q0: tuple[float, ...]) -> tuple[float, ...] | None:
    """The scalar kernel, policy "nearest" with sequential telescoping: 7 values or None."""
    out = np.empty(7)
    if not cf.solve(cf.unpack(crane.geometry), x, y, z, np.array(q0), cf.NEAREST, 0.0, cf.ANY, cf.SEQUENTIAL, out):
        return None
    return tuple(out.tolist())


def telescope(crane: robocrane.Crane, ext: float, mode: int = cf.SEQUENTIAL) -> tuple[float, ...]:
    q = np.zeros(7)
    cf.telescope(cf.unpack(crane.geometry), ext, mode, q)
    return tuple(q[3:].tolist())


def test_fk_of_ik_is_the_target_for_10000_sampled_targets(crane: robocrane.Crane, sampled) -> None:
    q_ref, targets = sampled
    batch = crane.ik_batch(targets)
    assert batch.success.all()
    assert np.abs(_chain_tip(crane, batch.q) - targets).max() <= 1e-9
    assert crane.limits.contains(batch.q).all()
    singles = np.array([crane.ik(p).q for p in targets])
    assert np.abs(_chain_tip(crane, singles) - targets).max() <= 1e-9
    assert crane.limits.contains(singles).all()
    home = tuple(crane.home.tolist())
    points = np.array([solve_point(crane, *p, home) for p in targets.tolist()])
    assert np.abs(_chain_tip(crane, points) - targets).max() <= 1e-9


def test_batch_single_and_fast_paths_agree(crane: robocrane.Crane) -> None:
    rng = np.random.default_rng(11)
    points = rng.uniform([-21, -21, -12], [21, 21, 24], size=(400, 3))
    q0 = crane.random_configurations(1, rng)[0]
    for options in ({}, {"policy": "min-extension"}, {"extension": 7.5}, {"extension": 7.5, "knuckle": "down"},
                    {"luff": -30 * DEG}, {"telescoping": "synchronous"}):
        batch = crane.ik_batch(points, q0=q0, **options)
        loop = [crane.ik(p, q0=q0, **options) for p in points]
        np.testing.assert_array_equal(batch.success, [r.success for r in loop])
        np.testing.assert_allclose(batch.q, np.array([r.q for r in loop]), atol=1e-12, rtol=0)
        np.testing.assert_allclose(batch.position_error, [r.position_error for r in loop], atol=1e-12)
        assert batch.reasons == tuple(r.reason for r in loop)
        assert 0 < batch.success.sum() < len(points), options
    start = tuple(q0.tolist())
    fast_q = [solve_point(crane, *p, start) for p in points.tolist()]
    batch = crane.ik_batch(points, q0=q0)
    assert [f is not None for f in fast_q] == batch.success.tolist()
    np.testing.assert_allclose(np.array([f for f in fast_q if f is not None]), batch.q[batch.success], atol=1e-12)


def test_solve_batch_takes_one_start_per_row(crane: robocrane.Crane, sampled) -> None:
    from robocrane.kinematics.backends.closed_form import ClosedFormBackend

    q_ref, targets = sampled
    result = ClosedFormBackend().solve_batch(crane, targets[:200], q_ref[:200], tol=1e-6)
    np.testing.assert_allclose(result.q[:, :3], q_ref[:200, :3], atol=1e-9)  # each start reaches its own target
    np.testing.assert_allclose(result.q[:, 3:].sum(axis=1), q_ref[:200, 3:].sum(axis=1), atol=1e-9)


def test_extension_policy_matches_the_law_of_cosines_by_hand(crane: robocrane.Crane) -> None:
    # Target R = 10 m, Z = 10 m: p = (10, 7) from the pivot, rho = sqrt(149), elevation atan2(7, 10).
    # With D = 8 m: cos(beta) = (rho^2 + l3^2 - D^2) / (2 rho l3); knuckle elevation = elevation -+ beta.
    rho, elevation = math.sqrt(149.0), math.atan2(7.0, 10.0)
    beta = math.acos((149.0 + 5.6**2 - 64.0) / (2 * rho * 5.6))
    down, up = -(elevation - beta), -(elevation + beta)          # luff = -elevation of the inner boom
    assert math.degrees(down) == pytest.approx(-3.3, abs=0.1) and math.degrees(up) == pytest.approx(-66.7, abs=0.1)
    knuckle = (5.6 * math.cos(down), 3.0 - 5.6 * math.sin(down))
    fold = math.atan2(10.0 - knuckle[0], 10.0 - knuckle[1]) - down  # the up knuckle would need 143 deg of fold
    result = crane.ik([10.0, 0.0, 10.0], extension=8.0)
    assert result.success
    np.testing.assert_allclose(result.q, [0.0, down, fold, 5.8, 2.2, 0.0, 0.0], atol=1e-12)
    assert not crane.ik([10.0, 0.0, 10.0], extension=8.0, knuckle="up").success
    branches = {(b.side, b.knuckle): b for b in crane.ik_all([10.0, 0.0, 10.0], extension=8.0)}
    assert branches["front", "up"].q[1] == pytest.approx(up, abs=1e-12)
    assert branches["front", "up"].reachable and not branches["front", "up"].within_limits
    assert branches["front", "down"].success


def test_extension_and_luff_policies_recover_the_sampled_configuration(crane: robocrane.Crane, sampled) -> None:
    q_ref, targets = sampled
    for q, target in zip(q_ref[:300], targets[:300], strict=True):
        by_d = crane.ik(target, q0=q, extension=float(q[3:].sum()))  # q0 = q: its own knuckle is nearest
        by_luff = crane.ik(target, q0=q, luff=float(q[1]))
        for result in (by_d, by_luff):
            assert result.success
            np.testing.assert_allclose(result.q[:3], q[:3], atol=1e-9)
            assert result.q[3:].sum() == pytest.approx(q[3:].sum(), abs=1e-9)


def test_telescoping_policies_by_hand(crane: robocrane.Crane) -> None:
    assert telescope(crane, 3.2) == (3.2, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(telescope(crane, 7.0), (5.8, 1.2, 0.0, 0.0), atol=1e-15)
    np.testing.assert_allclose(telescope(crane, 13.6), (5.8, 2.6, 2.6, 2.6), atol=1e-15)
    share = (7.0 - 3.2) / 10.4  # synchronous: every section at the same fraction of its 2.6 m stroke
    np.testing.assert_allclose(telescope(crane, 7.0, cf.SYNCHRONOUS), (3.2 + 2.6 * share,) + (2.6 * share,) * 3)
    result = crane.ik([10.0, 0.0, 10.0], extension=8.0, telescoping="synchronous")
    np.testing.assert_allclose(result.q[3:], (3.2 + 2.6 * 4.8 / 10.4,) + (2.6 * 4.8 / 10.4,) * 3, atol=1e-12)


def test_nearest_policy_keeps_the_current_luff_when_it_reaches(crane: robocrane.Crane, sampled) -> None:
    q_ref, targets = sampled
    for q, target in zip(q_ref[:200], targets[:200], strict=True):
        result = crane.ik(target, q0=q)
        np.testing.assert_allclose(result.q[:3], q[:3], atol=1e-9)  # q0 itself reaches: nothing moves


def test_min_extension_is_no_longer_than_any_sampled_solution(crane: robocrane.Crane, sampled) -> None:
    q_ref, targets = sampled
    shortest = crane.ik_batch(targets[:2000], q0=crane.home, policy="min-extension")
    assert shortest.success.all()
    same_side = np.abs(np.vectorize(cf.wrap)(shortest.q[:, 0] - q_ref[:2000, 0])) < 1e-9  # the side is chosen first
    assert same_side.sum() > 1000
    assert (shortest.q[same_side, 3:].sum(axis=1) <= q_ref[:2000][same_side, 3:].sum(axis=1) + 1e-9).all()


def test_slew_candidate_nearest_the_start_wins(crane: robocrane.Crane) -> None:
    target = [10.0 * math.cos(170 * DEG), 10.0 * math.sin(170 * DEG), 8.0]
    start = crane.home.copy()
    assert crane.ik(target, q0=start).q[0] == pytest.approx(170 * DEG, abs=1e-12)
    start[0] = -190 * DEG
    assert crane.ik(target, q0=start).q[0] == pytest.approx(-190 * DEG, abs=1e-12)


def test_over_the_top_beats_a_half_turn_just_behind_the_slew_axis(crane: robocrane.Crane) -> None:
    result = crane.ik([-0.5, 0.0, 12.0])  # from home (slew 0): lean back rather than slew 180 deg
    assert result.success and result.q[0] == pytest.approx(0.0, abs=1e-12)
    assert crane.l3 * math.cos(result.q[1]) + result.q[3:].sum() * math.sin(result.q[1] + result.q[2]) < 0.0


@pytest.mark.parametrize(("start", "end"), [((-10.0, 3.0, 6.0), (-10.0, -3.0, 6.0)), ((5.0, 0.0, 11.0),
                                                                                       (-5.0, 0.0, 11.0))])
def test_straight_paths_move_every_joint_continuously(crane: robocrane.Crane, start, end) -> None:
    # Across azimuth 180 deg, and over the slew axis: q0 = the previous solution at every step.
    path = np.linspace(start, end, 401)
    q = crane.ik(path[0]).q
    steps = []
    for target in path[1:]:
        result = crane.ik(target, q0=q)
        assert result.success and result.position_error < 1e-9
        steps.append(np.abs(result.q - q))
        q = result.q
    assert np.max(steps, axis=0)[:3].max() < 3 * DEG and np.max(steps, axis=0)[3:].max() < 0.1


def test_unreachable_targets_fail_with_a_reason_and_reach_the_nearest_point(crane: robocrane.Crane) -> None:
    start = crane.random_configurations(1, np.random.default_rng(4))[0]
    far = crane.ik([25.0, 0.0, 3.0], q0=start)
    assert not far.success
    assert far.reason.startswith("the target is beyond the maximum reach by 5.8 m (the boom tip reaches at most 19.2 m")
    assert far.reason.endswith("(19.2000, 0.0000, 3.0000) m (crane frame), 5.8 m away; the returned configuration "
                               "reaches that point")
    # by hand: the reach sphere about the pivot (0, 0, 3) has radius 19.2 m, so the nearest point is (19.2, 0, 3)
    np.testing.assert_allclose(crane.chain.fk(far.q)[:3, 3], [19.2, 0.0, 3.0], atol=1e-9)
    assert far.position_error == pytest.approx(5.8, abs=1e-9)
    assert bool(crane.limits.contains(far.q))
    batch = crane.ik_batch([[25.0, 0.0, 3.0], [8.0, 0.0, 6.0]], q0=start)
    np.testing.assert_array_equal(batch.success, [False, True])
    np.testing.assert_allclose(batch.q[0], far.q, atol=1e-12)
    assert batch.position_error[0] == pytest.approx(5.8, abs=1e-9) and batch.reasons[0] == far.reason
    inside = crane.ik([8.0, 3.0, 6.0], q0=start, extension=8.0, knuckle="up")  # inside the workspace: the start
    assert not inside.success and np.array_equal(inside.q, crane.limits.clip(start))
    near = crane.ik([0.0, 0.0, 3.5])
    assert near.reason.startswith("the target is below the minimum reach by 0.4724 m")
    blocked = crane.ik([12.0, 0.0, -3.0])
    assert "blocked by joint limits" in blocked.reason and "joint fold at its upper limit (100 deg)" in blocked.reason
    with pytest.raises(robocrane.IKFailedError, match="beyond the maximum reach"):
        crane.ik([25.0, 0.0, 3.0], strict=True)
    fixed = crane.ik([8.0, 3.0, 6.0], extension=8.0, knuckle="up")
    assert not fixed.success and fixed.reason.startswith("with the total extension fixed at D = 8 m and the up")


def test_all_branches_cover_the_default_solution(crane: robocrane.Crane, sampled) -> None:
    q_ref, targets = sampled
    for target in targets[:100]:
        solution = crane.ik(target).q
        branches = crane.ik_all(target)
        assert all(isinstance(b, IKBranch) and np.all(np.isfinite(b.q)) for b in branches)
        for b in branches:
            assert b.within_limits == bool(crane.limits.contains(b.q))
            assert b.position_error == pytest.approx(np.linalg.norm(_chain_tip(crane, b.q) - target), abs=1e-12)
            assert b.reachable == (b.position_error <= 1e-9)
        assert any(b.success and np.allclose(b.q, solution, atol=1e-9) for b in branches)
        assert {b.side for b in branches} == {"front", "over-the-top"}


@settings(max_examples=80, deadline=None)
@given(t2=st.floats(-80 * DEG, 10 * DEG), t3=st.floats(-80 * DEG, 100 * DEG), ext=st.floats(3.2, 13.6),
       t2_0=st.floats(-80 * DEG, 10 * DEG))
def test_planar_subproblem_properties(t2: float, t3: float, ext: float, t2_0: float) -> None:
    crane = robocrane.copma510()
    g = cf.unpack(crane.geometry)
    p_r = 5.6 * math.cos(t2) + ext * math.sin(t2 + t3)   # the tip of (t2, t3, D) relative to the pivot
    p_z = -5.6 * math.sin(t2) + ext * math.cos(t2 + t3)
    assert cf.reachable_planar(g, p_r, p_z)
    assert cf.nearest_luff(g, p_r, p_z, t2, math.cos(t2), math.sin(t2))[1] == t2
    found, nearest, _, _ = cf.nearest_luff(g, p_r, p_z, t2_0, math.cos(t2_0), math.sin(t2_0))
    assert found and abs(nearest - t2_0) <= abs(t2 - t2_0) + 1e-12  # t2 is one feasible answer
    luffs = [cf.choose_luff(g, p_r, p_z, t2_0, math.cos(t2_0), math.sin(t2_0), policy, value, cf.ANY)
             for policy, value in ((cf.NEAREST, 0.0), (cf.MIN_EXTENSION, 0.0), (cf.EXTENSION, ext), (cf.LUFF, t2))]
    for found, luff, _, _ in luffs:
        assert found
        a2, a3, d = cf.complete(g, p_r, p_z, luff)
        assert -80 * DEG <= a2 <= 10 * DEG and -80 * DEG <= a3 <= 100 * DEG and 3.2 <= d <= 13.6
        assert math.hypot(5.6 * math.cos(a2) + d * math.sin(a2 + a3) - p_r,
                          -5.6 * math.sin(a2) + d * math.cos(a2 + a3) - p_z) < 2e-12  # slack EPS_M = 1e-12 m
    shortest, by_d = luffs[1][1], luffs[2][1]
    assert cf.complete(g, p_r, p_z, shortest)[2] <= ext + 1e-12
    assert by_d == pytest.approx(t2, abs=1e-9) or cf.complete(g, p_r, p_z, by_d)[2] == pytest.approx(ext)


@pytest.mark.parametrize(("target", "options", "message"), [
    ([float("nan"), 0.0, 5.0], {}, "target contains a non-finite value"),
    ([1.0, 2.0], {}, "target has 2 values but 3 are expected"),
    ([8.0, 0.0, 6.0], {"polcy": "nearest"}, "unknown closed-form option(s) polcy"),
    ([8.0, 0.0, 6.0], {"policy": "furthest"}, "policy must be one of nearest, min-extension, extension, luff"),
    ([8.0, 0.0, 6.0], {"extension": 20.0}, "extension = 20 m is outside its range [3.2, 13.6] m"),
    ([8.0, 0.0, 6.0], {"luff": 0.5}, "luff = 28.6479 deg is outside its range [-80, 10] deg"),
    ([8.0, 0.0, 6.0], {"knuckle": "up"}, "knuckle='up'/'down' applies to policy 'extension' only"),
    ([8.0, 0.0, 6.0], {"policy": "extension"}, "policy 'extension' needs extension=D [m]"),
    ([8.0, 0.0, 6.0], {"telescoping": "random"}, "telescoping must be one of sequential, synchronous"),
    ([8.0, 0.0, 6.0], {"extension": 5.0, "luff": 0.0}, "give either extension"),
])
def test_bad_input_raises_invalid_input(crane: robocrane.Crane, target, options, message) -> None:
    with pytest.raises(robocrane.InvalidInputError) as info:
        crane.ik(target, **options)
    assert type(info.value) is robocrane.InvalidInputError
    assert message in str(info.value)
    with pytest.raises(robocrane.InvalidInputError):
        crane.ik_batch(np.array([[8.0, 0.0, 6.0], [np.inf, 0.0, 0.0]]))


def test_solve_point_returns_none_when_unreachable_or_not_finite(crane: robocrane.Crane) -> None:
    home = tuple(crane.home.tolist())
    assert solve_point(crane, 25.0, 0.0, 3.0, home) is None
    assert solve_point(crane, float("nan"), 0.0, 3.0, home) is None
    assert solve_point(crane, *crane.position(crane.home).tolist(), home) == pytest.approx(home, abs=1e-12)
