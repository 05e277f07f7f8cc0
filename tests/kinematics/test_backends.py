"""One suite over every IK backend (issue 3): accuracy, limits, honesty on unreachable targets, agreement,
continuity, bad input; plus the inspectable QP of the ``qp`` backend.

Targets are the boom-tip positions of configurations drawn uniformly within the limits, so each is
reachable by construction; success is judged here by the crane's closed-form FK and its limits, not
by what a backend reports.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import qpsolvers

import robocrane
from robocrane.errors import InvalidInputError, UnknownBackendError
from robocrane.kinematics import ik
from robocrane.kinematics.arguments import check_target
from robocrane.kinematics.backends import qp

BACKENDS = ["closed-form", "qp", "pinocchio", "placo"]
NUMERIC = ["qp", "pinocchio", "placo"]
N_TARGETS = 1000
TOL_M = 1e-6


@pytest.fixture(scope="session")
def reachable_targets(crane: robocrane.Crane) -> np.ndarray:
    """1,000 boom-tip positions of uniform random in-limit configurations [m]."""
    q = crane.random_configurations(N_TARGETS, np.random.default_rng(31))
    return crane.position(q)


@pytest.mark.parametrize("method", BACKENDS)
def test_success_rate_from_home(crane: robocrane.Crane, reachable_targets: np.ndarray, method: str) -> None:
    # Issue 3: >= 99.5 % from home on 1,000 targets (100 % for the closed form), residual < 1e-6 m by the
    # closed-form FK, every joint within its limits; each failure names its reason.
    solved = 0
    for target in reachable_targets:
        result = crane.ik(target, method=method)
        error = float(np.linalg.norm(crane.position(result.q) - target))
        in_limits = bool(crane.limits.contains(result.q))
        assert in_limits, f"{method} returned a configuration outside the limits for {target}"
        if result.success:
            # position_error comes from the re-check's FK kernel (equations 4-6 with sin and cos), Crane.position
            # from the same equations through half-angle tangents: they agree to rounding
            assert error < TOL_M and result.position_error == pytest.approx(error, abs=1e-13)
            solved += 1
        else:
            assert result.reason, f"{method} failed on {target} without a reason"
    required = N_TARGETS if method == "closed-form" else math.ceil(0.995 * N_TARGETS)
    assert solved >= required, f"{method} solved {solved} of {N_TARGETS}"


@pytest.mark.parametrize("method", BACKENDS)
def test_backend_itself_stays_within_limits(crane: robocrane.Crane, reachable_targets: np.ndarray,
                                            method: str) -> None:
    # The backend's raw answer, before the dispatcher's re-check and clip, already respects the limits.
    backend = ik.get_backend(method)
    for target in reachable_targets[:100]:
        raw = backend.solve(crane, check_target(target), crane.home.copy(), TOL_M, 200, {})
        q = np.asarray(raw.q)
        assert np.all(q >= crane.limits.lower - 1e-12) and np.all(q <= crane.limits.upper + 1e-12), (method, q)


@pytest.mark.parametrize("method", BACKENDS)
def test_unreachable_target_is_a_result(crane: robocrane.Crane, method: str) -> None:
    result = crane.ik([100.0, 0.0, 0.0], method=method)
    assert result.success is False
    assert result.reason.strip()
    assert np.all(np.isfinite(result.q)) and bool(crane.limits.contains(result.q))
    assert result.position_error > 80.0  # the tip reaches less than 20 m from the slew axis
    with pytest.raises(robocrane.IKFailedError):
        crane.ik([100.0, 0.0, 0.0], method=method, strict=True)


@pytest.mark.parametrize("method", NUMERIC)
def test_numeric_backend_agrees_with_closed_form_for_its_extension(crane: robocrane.Crane, method: str) -> None:
    # Given the total extension D, the angles are unique up to the branch (slew candidate, side, knuckle):
    # the numeric answer must be one of the closed form's exact branches for its D, within the first-order
    # bound |dtheta| <= |dp| / sigma_min. Where it lies inside the limits, the closed form started at it
    # must also return that branch.
    rng = np.random.default_rng(5)
    targets = crane.position(crane.random_configurations(40, rng))
    inside = 0
    for target in targets:
        numeric = crane.ik(target, method=method, strict=True)
        extension = float(np.sum(numeric.q[3:]))
        branches = [b for b in crane.ik_all(target, extension=extension) if b.reachable]
        nearest = min(branches, key=lambda b: float(np.max(np.abs(b.q[:3] - numeric.q[:3]))))
        sigma_min = float(np.linalg.svd(qp.position_jacobian(crane, nearest.q)[:, :3], compute_uv=False)[-1])
        bound = 2.0 * (numeric.position_error + nearest.position_error) / max(sigma_min, 1e-3) + 1e-9
        np.testing.assert_allclose(numeric.q[:3], nearest.q[:3], atol=bound,
                                   err_msg=f"{method} vs the exact branches at {target.tolist()}, D = {extension}")
        # The branch respects the limits up to that bound (a numeric answer on a limit may put the exact
        # branch for its slightly inexact D a hair outside).
        assert bool(crane.limits.contains(nearest.q, tol=bound))
        margin = np.minimum(numeric.q[:3] - crane.limits.lower[:3], crane.limits.upper[:3] - numeric.q[:3])
        if np.all(margin > 1e-6):
            exact = crane.ik(target, method="closed-form", q0=numeric.q, extension=extension, strict=True)
            np.testing.assert_allclose(np.sum(exact.q[3:]), extension, atol=1e-12)
            np.testing.assert_allclose(numeric.q[:3], exact.q[:3], atol=bound)
            inside += 1
    assert inside >= 20  # most answers lie inside the limits; the rest sit on the luff's lower limit


def test_all_backends_reach_the_same_position(crane: robocrane.Crane) -> None:
    target = np.array([6.5, -4.0, 7.5])
    tips = [crane.position(crane.ik(target, method=m, strict=True).q) for m in BACKENDS]
    for tip in tips:
        np.testing.assert_allclose(tip, target, atol=TOL_M)
    np.testing.assert_allclose(np.ptp(np.array(tips), axis=0), 0.0, atol=2 * TOL_M)


@pytest.mark.parametrize("method", BACKENDS)
def test_straight_path_past_the_back_is_continuous(crane: robocrane.Crane, method: str) -> None:
    # The slew range is +-200 deg: a path that sweeps the azimuth from 170 to 190 deg, each solve starting at
    # the previous answer, must keep turning (to +190 deg) rather than jump by 360 deg to -170 deg.
    radius, height = 9.0, 6.0
    start = np.array([radius * math.cos(math.radians(170.0)), radius * math.sin(math.radians(170.0)), height])
    end = np.array([start[0], -start[1], height])  # a straight line across the -x axis
    seed = [math.radians(170.0), -0.6, 1.2, 3.2, 0.5, 0.5, 0.5]  # boom facing the start (radial > 0)
    previous = crane.ik(start, method=method, q0=seed, strict=True).q
    assert math.degrees(previous[0]) == pytest.approx(170.0, abs=1e-4)
    for s in np.linspace(0.0, 1.0, 41)[1:]:
        target = (1.0 - s) * start + s * end
        result = crane.ik(target, method=method, q0=previous, strict=True)
        assert abs(result.q[0] - previous[0]) < math.radians(5.0), (method, s, result.q[0], previous[0])
        assert np.max(np.abs(result.q[1:3] - previous[1:3])) < math.radians(10.0), (method, s)
        previous = result.q
    assert math.degrees(previous[0]) == pytest.approx(190.0, abs=1e-4)


@pytest.mark.parametrize("method", NUMERIC)
def test_numeric_solves_are_deterministic(crane: robocrane.Crane, reachable_targets: np.ndarray,
                                          method: str) -> None:
    for target in reachable_targets[:20]:
        first, second = crane.ik(target, method=method), crane.ik(target, method=method)
        np.testing.assert_array_equal(first.q, second.q)
        assert first.iterations == second.iterations


@pytest.mark.parametrize("method", NUMERIC)
def test_seeded_restarts_reach_a_target_behind_the_crane(crane: robocrane.Crane, method: str) -> None:
    # The boom folded back over the top to a low point behind the slew axis: from home (and home turned to
    # face it) every local solver stalls; the seeded random starts find it.
    target = crane.position([0.8978, -0.9527, -1.1824, 4.8038, 0.4584, 0.7914, 1.1463])
    local = crane.ik(target, method=method, restarts=0)
    assert not local.success
    assert f"{method} did not converge from 2 starts (q0, q0 facing the target)" in local.reason
    result = crane.ik(target, method=method)
    assert result.success, result.reason
    assert result.iterations > local.iterations


@pytest.mark.parametrize("method", NUMERIC)
def test_start_outside_the_limits_is_refused(crane: robocrane.Crane, method: str) -> None:
    q0 = np.array([4.0, 0.5, -2.0, 7.0, -1.0, 3.0, 0.0])  # slew, luff, fold and telescopes out of range
    with pytest.raises(robocrane.JointLimitError, match="joint slew = 229.2 deg is above its upper limit 200 deg"):
        crane.ik([7.0, 2.0, 8.0], method=method, q0=q0)
    with pytest.raises(robocrane.JointLimitError, match="joint tele1 = 99 m is above its upper limit"):
        crane.ik([7.0, 2.0, 8.0], method=method, q0=[0.0, 0.0, 0.0, 99.0, 0.0, 0.0, 0.0])
    with pytest.raises(robocrane.JointLimitError, match="configuration 1: joint luff"):
        crane.ik_batch([[7.0, 2.0, 8.0]] * 2, method=method, q0=[crane.home, [0.0, 1.0, 0, 3.2, 0, 0, 0]])
    at_limits = crane.limits.upper.copy()  # exactly at the limits is within them
    assert crane.ik([7.0, 2.0, 8.0], method=method, q0=at_limits).success


@pytest.mark.parametrize("method", BACKENDS)
@pytest.mark.parametrize(("target", "message"), [
    ([1.0, float("nan"), 2.0], "non-finite"),
    ([1.0, 2.0], "2 values but 3 are expected"),
    ([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], "one point"),
    ("a", "numeric"),
])
def test_bad_targets_raise_invalid_input(crane: robocrane.Crane, method: str, target: object,
                                         message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        crane.ik(target, method=method)


@pytest.mark.parametrize("method", BACKENDS)
def test_bad_start_raises_invalid_input(crane: robocrane.Crane, method: str) -> None:
    with pytest.raises(InvalidInputError, match="q has 6 values but 7 are expected"):
        crane.ik([5.0, 0.0, 8.0], method=method, q0=[0.0] * 6)
    with pytest.raises(InvalidInputError, match="non-finite"):
        crane.ik([5.0, 0.0, 8.0], method=method, q0=[0.0, float("inf"), 0.0, 3.2, 0.0, 0.0, 0.0])


def test_unknown_method_lists_the_backends(crane: robocrane.Crane) -> None:
    with pytest.raises(UnknownBackendError, match="choose one of: closed-form, qp, pinocchio, placo"):
        crane.ik([5.0, 0.0, 8.0], method="newton")


@pytest.mark.parametrize("method", NUMERIC)
@pytest.mark.parametrize(("options", "message"), [
    ({"dampnig": 1.0}, "unknown option"),
    ({"restarts": -1}, "restarts must be a non-negative integer"),
    ({"seed": 1.5}, "seed must be a non-negative integer"),
    ({"max_step": float("nan")}, "must be a non-negative number"),
])
def test_bad_options_raise_invalid_input(crane: robocrane.Crane, method: str, options: dict[str, object],
                                         message: str) -> None:
    with pytest.raises(InvalidInputError, match=message):
        crane.ik([5.0, 0.0, 8.0], method=method, **options)


# -- the qp backend's QP ---------------------------------------------------------------------------------

def test_position_jacobian_matches_the_dh_chain(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    for q in crane.random_configurations(50, rng):
        np.testing.assert_allclose(qp.position_jacobian(crane, q), crane.jacobian(q)[:3], atol=1e-12)


def test_build_problem_is_the_damped_least_squares_step(crane: robocrane.Crane) -> None:
    # Far from the limits and without the posture term, the QP's optimum is the Levenberg-Marquardt step
    # (J^T J + lambda I)^-1 J^T e, computed here independently.
    q = np.array([0.3, -0.7, 0.9, 4.0, 1.0, 1.0, 1.0])
    target = crane.position(q) + np.array([0.02, -0.01, 0.015])
    problem = qp.build_problem(crane, q, target, posture_weight=0.0, damping=0.5, damping_min=1e-6)
    assert isinstance(problem, qpsolvers.Problem)
    error = target - crane.position(q)
    jac = crane.jacobian(q)[:3]
    lam = 1e-6 + 0.5 * float(error @ error)
    expected = np.linalg.solve(jac.T @ jac + lam * np.eye(7), jac.T @ error)
    np.testing.assert_allclose(problem.P, problem.P.T, atol=0.0)
    assert np.all(np.linalg.eigvalsh(problem.P) > 0.0)
    solution = qpsolvers.solve_problem(problem, solver="daqp")
    np.testing.assert_allclose(solution.x, expected, atol=1e-10)


def test_build_problem_bounds_are_the_limits_on_the_step(crane: robocrane.Crane) -> None:
    q = crane.home.copy()
    problem = qp.build_problem(crane, q, [12.0, 0.0, 4.0], max_step=100.0)
    np.testing.assert_allclose(problem.lb, crane.limits.lower - q, atol=0.0)
    np.testing.assert_allclose(problem.ub, crane.limits.upper - q, atol=0.0)
    small = qp.build_problem(crane, q, [12.0, 0.0, 4.0], max_step=0.1)
    np.testing.assert_allclose(small.lb, np.maximum(crane.limits.lower - q, -0.1), atol=0.0)
    np.testing.assert_allclose(small.ub, np.minimum(crane.limits.upper - q, 0.1), atol=0.0)
    # A far target pulls the telescopes out; the step stops exactly on the bounds, never past them.
    solution = qpsolvers.solve_problem(problem, solver="daqp", primal_tol=1e-12)
    assert np.all(solution.x >= problem.lb - 1e-12) and np.all(solution.x <= problem.ub + 1e-12)
    assert np.any(np.isclose(solution.x, problem.ub, atol=1e-12))


def test_build_problem_outside_the_limits_is_feasible(crane: robocrane.Crane) -> None:
    q = np.array([4.0, 0.5, -2.0, 7.0, -1.0, 1.0, 0.0])
    problem = qp.build_problem(crane, q, [7.0, 2.0, 8.0], max_step=0.5)
    assert np.all(problem.lb <= problem.ub)
    solution = qpsolvers.solve_problem(problem, solver="daqp", primal_tol=1e-12)
    assert solution.found
    stepped = q + solution.x
    assert np.all(stepped >= crane.limits.lower - 1e-12) and np.all(stepped <= crane.limits.upper + 1e-12)


def test_backend_exposes_build_problem(crane: robocrane.Crane) -> None:
    backend = ik.get_backend("qp")
    problem = backend.build_problem(crane, crane.home, [8.0, 1.0, 6.0])  # type: ignore[attr-defined]
    assert problem.P.shape == (7, 7) and problem.q.shape == (7,) and problem.lb.shape == (7,)


def test_build_problem_rejects_bad_input(crane: robocrane.Crane) -> None:
    with pytest.raises(InvalidInputError, match="q has 6 values"):
        qp.build_problem(crane, [0.0] * 6, [8.0, 1.0, 6.0])
    with pytest.raises(InvalidInputError, match="unknown option"):
        qp.build_problem(crane, crane.home, [8.0, 1.0, 6.0], restarts=3)


# -- the closed form's option values (mutation run survivors, docs/testing.md) ---------------------------------
def test_extension_option_bounds_and_types(crane: robocrane.Crane) -> None:
    d_min, d_max = crane.extension_range  # 3.2, 13.6 m
    target = [8.0, 0.0, 6.0]
    for ext in (d_min, d_max, np.float32(8.0), 8, d_min - 5e-13):  # both ends included; 1e-12 of rounding
        crane.ik(target, policy="extension", extension=ext)
    for ext in (d_min - 1e-9, d_max + 1e-9):
        with pytest.raises(InvalidInputError, match=r"extension = .* m is outside its range \[3.2, 13.6\] m"):
            crane.ik(target, policy="extension", extension=ext)
    for bad in (True, "8", [8.0]):
        with pytest.raises(InvalidInputError, match="extension must be a number"):
            crane.ik(target, policy="extension", extension=bad)
    lo = float(crane.limits.lower[1])
    crane.ik(target, policy="luff", luff=lo)
    with pytest.raises(InvalidInputError, match=r"luff = -80.* deg is outside its range \[-80, 10\] deg"):
        crane.ik(target, policy="luff", luff=lo - 1e-9)


def test_closed_form_batch_success_is_the_tolerance_test(crane: robocrane.Crane) -> None:
    targets = np.array([[8.0, 3.0, 6.0], [7.0, -2.0, 9.0], [40.0, 0.0, 5.0]])
    loose = crane.ik_batch(targets)
    assert loose.method == "closed-form" and loose.success.tolist() == [True, True, False]
    errors = loose.position_error[:2]
    assert np.all(errors > 0.0)  # rounding: the FK of the answer lands within ~1e-15 m, not exactly
    exact = crane.ik_batch(targets[:2], tol=float(errors.max()))  # error == tol is a success
    assert exact.success[np.argmax(errors)]
    tight = crane.ik_batch(targets, tol=float(errors.min()) / 2)
    assert not tight.success.any()
    assert all("from the target" in text for text in tight.reasons[:2])
    single = crane.ik(targets[0], tol=float(errors.min()) / 2)
    assert tight.reasons[0] == single.reason


@pytest.mark.parametrize(("targets", "match"), [
    ([[1.0, 2.0]], r"targets .*an \(N, 3\) array of x, y, z in metres"),
    ([1.0, 2.0, 3.0], r"targets must have shape \(N, 3\), got \(3,\)"),
])
def test_batch_target_messages(crane: robocrane.Crane, targets: object, match: str) -> None:
    with pytest.raises(InvalidInputError, match=match):
        crane.ik_batch(targets)
