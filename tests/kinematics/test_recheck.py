"""The final re-check of every IK answer (issue 14 of the test suite's blind spots): it refuses wrong answers.

A backend that returns a configuration out of its limits by 1e-6, or one whose boom tip misses the target by
1e-6 m, is refused through every path of the dispatcher (single and batched); the closed form's own answers go
through the same compiled re-check, fed here deliberately wrong answers; and on a crane whose telescopes all
have non-zero lower limits, fully extended and fully retracted targets come back exactly within the limits.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import closed_form as cf
from robocrane.kinematics import ik
from robocrane.kinematics.result import IKBatchResult, IKResult

OFFSET_CRANE = Path(__file__).parent / "data" / "telescopes_offset.toml"


class WrongBackend:
    """A backend answering with a fixed perturbation of the closed-form answer, claiming success."""

    name = "wrong"

    def __init__(self, joint: int, delta: float) -> None:
        self.joint, self.delta = joint, delta

    def solve(self, crane: robocrane.Crane, target: np.ndarray, q0: np.ndarray, tol: float, max_iter: int,
              options: dict[str, object]) -> IKResult:
        right = crane.ik(target, q0=q0)
        q = right.q.copy()
        if self.joint >= 0:  # past the limit the joint sits at
            q[self.joint] = crane.limits.upper[self.joint] + self.delta
        else:  # the whole boom slewed: the tip moves sideways by delta
            q[0] += self.delta / max(float(np.hypot(*target[:2])), 1e-9)
        return IKResult(q=q, success=True, position_error=0.0, method=self.name, target=target)


@pytest.fixture
def wrong(monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    def install(joint: int, delta: float) -> str:
        monkeypatch.setitem(ik.BACKENDS, "wrong", "unused:Unused")
        monkeypatch.setitem(ik._instances, "wrong", WrongBackend(joint, delta))
        return "wrong"
    return install


@pytest.mark.parametrize("joint", range(7))
def test_an_answer_past_a_limit_by_1e_6_is_refused(crane: robocrane.Crane, wrong, joint: int) -> None:  # type: ignore[no-untyped-def]
    method = wrong(joint, 1e-6)
    target = [8.0, 3.0, 6.0]
    result = crane.ik(target, method=method)
    assert not result.success
    assert "returned joints outside the limits" in result.reason and crane.joint_names[joint] in result.reason
    assert bool(crane.limits.contains(result.q))  # what comes back is clipped into the limits
    batch = crane.ik_batch([target, target], method=method)
    assert not batch.success.any() and all("outside the limits" in text for text in batch.reasons)


def test_an_answer_past_a_limit_by_rounding_is_clipped_and_kept(crane: robocrane.Crane, wrong) -> None:  # type: ignore[no-untyped-def]
    method = wrong(3, 0.5 * cf.LIMIT_TOL)
    result = crane.ik([8.0, 3.0, 6.0], method=method)
    assert result.q[3] == crane.limits.upper[3]  # clipped onto the limit, not refused for that
    assert result.reason == "" or "outside the limits" not in result.reason


def test_an_answer_missing_the_target_by_1e_6_m_is_refused(crane: robocrane.Crane, wrong) -> None:  # type: ignore[no-untyped-def]
    method = wrong(-1, 1e-6)
    result = crane.ik([8.0, 3.0, 6.0], method=method, tol=1e-7)
    assert not result.success and result.position_error == pytest.approx(1e-6, rel=1e-3)
    assert "from the target (tolerance 1e-07 m)" in result.reason
    assert crane.ik([8.0, 3.0, 6.0], method=method, tol=1e-5).success  # within a looser tolerance it passes
    batch = crane.ik_batch([[8.0, 3.0, 6.0]], method=method, tol=1e-7)
    assert not batch.success[0] and batch.position_error[0] == pytest.approx(1e-6, rel=1e-3)


def test_the_closed_forms_recheck_refuses_wrong_answers(crane: robocrane.Crane) -> None:
    k = cf.unpack(crane.geometry)
    target = [8.0, 3.0, 6.0]
    right = crane.ik(target).q
    out = np.empty(7)
    assert cf.recheck(k, *target, right, out)[0] == 0
    for joint in range(7):
        q = right.copy()
        q[joint] = crane.limits.upper[joint] + 1e-6
        assert cf.recheck(k, *target, q, out)[0] & cf.OUT_OF_LIMITS
        q[joint] = crane.limits.lower[joint] - 1e-6
        assert cf.recheck(k, *target, q, out)[0] & cf.OUT_OF_LIMITS
    q = right.copy()
    q[0] += 1e-6 / np.hypot(8.0, 3.0)  # the tip 1e-6 m to the side
    verdict, error = cf.recheck(k, *target, q, out)
    assert verdict == 0 and error == pytest.approx(1e-6, rel=1e-3)


def test_a_window_violation_is_refused_on_every_path() -> None:
    windowed = robocrane.copma510().with_outer_boom_window(0.5, 1.5)
    k = cf.unpack(windowed.geometry)
    q = np.array([0.0, -0.5, 0.5, 3.2, 0.0, 0.0, 0.0])  # theta2 + theta3 = 0, outside [0.5, 1.5] rad
    target = windowed.position(q)
    out = np.empty(7)
    assert cf.recheck(k, *target, q, out)[0] == cf.OUT_OF_WINDOW
    result = windowed.ik(target, method="pinocchio", q0=q)  # the numeric backends do not know the window
    assert not result.success or 0.5 - 1e-9 <= result.q[1] + result.q[2] <= 1.5 + 1e-9


@pytest.fixture(scope="module")
def offset() -> robocrane.Crane:
    return robocrane.Crane.from_file(OFFSET_CRANE)


def test_ik_is_exact_on_a_crane_whose_telescopes_start_above_zero(offset: robocrane.Crane) -> None:
    assert np.all(offset.limits.lower[4:] > 0.0)
    rng = np.random.default_rng(8)
    q = offset.random_configurations(3000, rng)
    q[:1000, 3:] = offset.limits.upper[3:]   # fully extended
    q[1000:2000, 3:] = offset.limits.lower[3:]  # fully retracted
    targets = offset.chain.fk(q)[:, :3, 3]  # the generic DH chain: independent of the closed form
    for telescoping in ("sequential", "synchronous"):
        batch = offset.ik_batch(targets, telescoping=telescoping)
        assert batch.success.all()
        assert offset.limits.contains(batch.q).all()  # exactly within: no 2.9000000000000004 against 2.9
        assert np.abs(offset.chain.fk(batch.q)[:, :3, 3] - targets).max() <= 1e-9
        for i in range(0, 3000, 100):
            single = offset.ik(targets[i], telescoping=telescoping)
            assert single.success and bool(offset.limits.contains(single.q))
            np.testing.assert_allclose(single.q, batch.q[i], rtol=0, atol=1e-12)
    d_min, d_max = offset.extension_range
    extended = offset.ik_batch(targets[:1000], extension=d_max)  # the fixed extension the targets were made with
    assert extended.success.all() and offset.limits.contains(extended.q).all()
    np.testing.assert_allclose(extended.q[:, 3:], np.broadcast_to(offset.limits.upper[3:], (1000, 4)), atol=1e-12)
    retracted = offset.ik_batch(targets[1000:2000], extension=d_min)
    assert retracted.success.all() and offset.limits.contains(retracted.q).all()
    np.testing.assert_allclose(retracted.q[:, 3:], np.broadcast_to(offset.limits.lower[3:], (1000, 4)), atol=1e-12)


class WrongBatchBackend:
    """A batched backend (``solve_batch``, no re-check of its own) answering rows chosen to be wrong."""

    name = "wrong-batch"

    def solve_batch(self, crane: robocrane.Crane, points: np.ndarray, starts: np.ndarray, *, tol: float,
                    **options: object) -> IKBatchResult:
        right = crane.ik_batch(points, q0=starts)
        q = np.array(right.q)
        q[0, 1] = crane.limits.upper[1] + 1e-6  # row 0: luff past its limit by 1e-6
        q[2, 0] = np.nan  # rows 2 and 4: not finite
        q[4, 3] = np.inf
        success = np.array([True, True, True, False, True])  # row 3: the backend's own failure, with its reason
        return IKBatchResult(q=q, success=success, position_error=np.zeros(5), method=self.name,
                             reasons=("", "", "", "my own reason", ""))


def test_a_batched_backends_wrong_rows_are_refused(crane: robocrane.Crane, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(ik.BACKENDS, "wrong-batch", "unused:Unused")
    monkeypatch.setitem(ik._instances, "wrong-batch", WrongBatchBackend())
    targets = np.array([[8.0, 3.0, 6.0], [7.0, -2.0, 9.0], [9.0, 1.0, 5.0], [6.0, 0.0, 8.0], [5.0, 5.0, 5.0]])
    batch = crane.ik_batch(targets, method="wrong-batch")
    assert batch.method == "wrong-batch" and len(batch) == 5
    assert batch.success.tolist() == [False, True, False, False, False]
    assert "backend wrong-batch returned joints outside the limits" in batch.reasons[0] and "luff" in batch.reasons[0]
    assert batch.q[0, 1] == crane.limits.upper[1]  # clipped into the limits
    assert batch.reasons[1] == "" and batch.position_error[1] < 1e-9
    np.testing.assert_array_equal(batch.q[2], crane.limits.clip(crane.home))  # a NaN answer: home comes back
    for row in (2, 4):  # each row's own distance from home's tip
        home_tip = crane.position(crane.limits.clip(crane.home))
        assert batch.position_error[row] == pytest.approx(float(np.linalg.norm(home_tip - targets[row])))
    assert batch.reasons[2] != ""
    assert batch.reasons[3] == "my own reason" and not batch.success[3]
    assert bool(np.all(crane.limits.contains(batch.q)))


def test_the_recheck_boundary_is_at_most_limit_tol(crane: robocrane.Crane) -> None:
    """"Overshoots of at most LIMIT_TOL" are rounding: exactly LIMIT_TOL past a limit is clipped, not refused."""
    k = cf.unpack(crane.geometry)
    right = crane.ik([8.0, 3.0, 6.0]).q
    out = np.empty(7)
    for joint in range(7):
        for bound, sign in ((crane.limits.lower, -1.0), (crane.limits.upper, 1.0)):
            q = right.copy()
            q[joint] = bound[joint] + sign * cf.LIMIT_TOL
            target = crane.position(np.clip(q, crane.limits.lower, crane.limits.upper))
            verdict, error = cf.recheck(k, *target, q, out)
            assert verdict == 0 and out[joint] == bound[joint] and error < 1e-12
            q[joint] = np.nextafter(bound[joint] + sign * cf.LIMIT_TOL, sign * np.inf)
            assert cf.recheck(k, *target, q, out)[0] == cf.OUT_OF_LIMITS


def test_the_window_boundary_is_at_most_limit_tol() -> None:
    windowed = robocrane.copma510().with_outer_boom_window(0.5, 1.5)
    k = cf.unpack(windowed.geometry)
    out = np.empty(7)
    for phi in (0.5 - cf.LIMIT_TOL, 1.5 + cf.LIMIT_TOL):
        q = np.array([0.0, 0.0, phi, 5.8, 0.2, 0.0, 0.0])  # theta2 + theta3 = phi exactly
        assert float(k.outer_lo) == 0.5 and float(k.outer_hi) == 1.5
        target = windowed.position(q)
        assert cf.recheck(k, *target, q, out)[0] == 0
        q[2] = np.nextafter(phi, np.inf if phi > 1.0 else -np.inf)
        assert cf.recheck(k, *target, q, out)[0] == cf.OUT_OF_WINDOW


class FixedBatchBackend:
    """A batched backend (no re-check of its own) answering every row with one fixed q, claiming success."""

    name = "fixed-batch"

    def __init__(self, q: np.ndarray) -> None:
        self.q = q

    def solve_batch(self, crane: robocrane.Crane, points: np.ndarray, starts: np.ndarray, *, tol: float,
                    **options: object) -> IKBatchResult:
        n = points.shape[0]
        return IKBatchResult(q=np.tile(self.q, (n, 1)), success=np.ones(n, dtype=bool), position_error=np.zeros(n),
                             method=self.name, reasons=("",) * n)


def test_a_batched_backends_window_violation_is_refused(monkeypatch: pytest.MonkeyPatch) -> None:
    windowed = robocrane.copma510().with_outer_boom_window(0.5, 1.5)
    q = np.array([0.0, -0.5, 0.5, 3.2, 0.0, 0.0, 0.0])  # theta2 + theta3 = 0, outside [0.5, 1.5] rad
    monkeypatch.setitem(ik.BACKENDS, "fixed-batch", "unused:Unused")
    monkeypatch.setitem(ik._instances, "fixed-batch", FixedBatchBackend(q))
    batch = windowed.ik_batch(windowed.position(np.vstack([q, q])), method="fixed-batch")
    assert not batch.success.any()
    assert all(text for text in batch.reasons)
