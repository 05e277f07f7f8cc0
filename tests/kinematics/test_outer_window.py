"""The optional outer-boom window: reachability, every closed-form solver, FK, crane files, the numeric re-check."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest

import robocrane
from robocrane.errors import InvalidInputError, ModelFileError
from robocrane.kinematics import workspace
from robocrane.kinematics.crane_file import builtin_path

DEG = math.pi / 180.0
WINDOWS = [(50 * DEG, None), (-30 * DEG, 60 * DEG), (-150 * DEG, 80 * DEG)]  # 60, 90, 230 deg wide


@pytest.fixture(scope="module", params=WINDOWS, ids=["min50", "-30..60", "-150..80"])
def windowed(request: pytest.FixtureRequest) -> robocrane.Crane:
    lo, hi = request.param
    return robocrane.copma510().with_outer_boom_window(lo, hi)


def _phi_from_fk(crane: robocrane.Crane, q: np.ndarray) -> np.ndarray:
    """The outer boom's angle from the vertical, from the direction of FK's z axis (equation 3)."""
    pose = crane.fk(q)
    c1, s1 = np.cos(q[:, 0]), np.sin(q[:, 0])
    return np.arctan2(c1 * pose[:, 0, 2] + s1 * pose[:, 1, 2], pose[:, 2, 2])


def _brute_reach(crane: robocrane.Crane, pts: np.ndarray, slack: float) -> np.ndarray:
    """Reachability on a 6000-luff grid, limits relaxed by ``slack`` ([rad] and [m]; negative: tightened)."""
    lo, hi = crane.limits.lower, crane.limits.upper
    w_lo, w_hi = crane.outer_boom_window or (-math.inf, math.inf)
    t2 = np.linspace(lo[1], hi[1], 6000)[None, :]
    r = np.hypot(pts[:, 0], pts[:, 1])
    out = np.zeros(len(pts), dtype=bool)
    for p_r, t1_ok in ((r, True), (-r, True)):  # the slew window is 400 deg: both sides always have a slew
        w_r = p_r[:, None] - crane.l3 * np.cos(t2)
        w_z = pts[:, 2:3] - crane.l1 + crane.l3 * np.sin(t2)
        ext = np.hypot(w_r, w_z)
        phi = np.arctan2(w_r, w_z)
        for turn in (-2 * math.pi, 0.0, 2 * math.pi):  # t3 = phi - t2 + 2 pi n
            t3 = phi + turn - t2
            ok = (t3 >= lo[2] - slack) & (t3 <= hi[2] + slack)
            ok &= (t2 + t3 >= w_lo - slack) & (t2 + t3 <= w_hi + slack)
            ok &= (ext >= lo[3:].sum() - slack) & (ext <= hi[3:].sum() + slack)
            out |= ok.any(axis=1) & t1_ok
    return out


def test_reachable_matches_a_brute_force_search(windowed: robocrane.Crane, rng: np.random.Generator) -> None:
    pts = rng.uniform([-20, -20, -8], [20, 20, 23], (600, 3))
    reach = windowed.reachable(pts)
    strict = _brute_reach(windowed, pts, -1e-3)
    loose = _brute_reach(windowed, pts, 1e-2)
    assert 0.1 < reach.mean() < 0.6
    assert np.all(reach[strict]) and not np.any(reach[~loose])
    plain = robocrane.copma510().reachable(pts)
    assert np.all(plain[reach]) and np.any(plain & ~reach)  # the window only removes points


def test_every_solver_honours_the_window(windowed: robocrane.Crane, rng: np.random.Generator) -> None:
    q0 = windowed.random_configurations(4000, rng)
    tips = windowed.position(q0) + rng.uniform(-6, 6, (4000, 3))
    tips[:20, :2] = 0.0  # the slew axis
    reach = windowed.reachable(tips)
    res = windowed.ik_batch(tips, q0=q0)
    np.testing.assert_array_equal(res.success, reach)
    q = res.q[res.success]
    np.testing.assert_allclose(windowed.position(q), tips[res.success], atol=1e-9)
    windowed.check_limits(q)
    lo, hi = windowed.outer_boom_window  # type: ignore[misc]
    phi = q[:, 1] + q[:, 2]
    assert np.all((phi >= lo - 1e-9) & (phi <= hi + 1e-9))
    phi_fk = _phi_from_fk(windowed, q)
    assert np.all((phi_fk >= lo - 1e-9) & (phi_fk <= hi + 1e-9))
    # the single solve and the batch give the same answers
    for i in rng.choice(4000, 300, replace=False):
        one = windowed.ik(tips[i], q0=q0[i])
        assert one.success == reach[i]
        if one.success:
            np.testing.assert_array_equal(one.q, res.q[i])


@pytest.mark.parametrize("options", [{"policy": "min-extension"}, {"luff": -0.5}, {"extension": 9.0},
                                     {"extension": 9.0, "knuckle": "up"}])
def test_other_policies_honour_the_window(options: dict[str, object], rng: np.random.Generator) -> None:
    crane = robocrane.copma510().with_outer_boom_window(40 * DEG)
    tips = rng.uniform([-18, -18, -4], [18, 18, 20], (1500, 3))
    res = crane.ik_batch(tips, **options)
    assert res.success.any()
    assert not np.any(res.success & ~crane.reachable(tips))
    phi = res.q[res.success, 1] + res.q[res.success, 2]
    assert phi.min() >= 40 * DEG - 1e-9
    for i in np.flatnonzero(res.success)[:50]:
        np.testing.assert_allclose(crane.ik(tips[i], **options).q, res.q[i], rtol=0, atol=1e-12)


def test_full_range_window_changes_no_reachability(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    full = crane.with_outer_boom_window(None, None)  # the range theta2 + theta3 has anyway
    assert full.outer_boom_window == pytest.approx((-160 * DEG, 110 * DEG))
    assert crane.outer_boom_window is None and crane.geometry[0]["n_outer"] == 0
    pts = rng.uniform([-20, -20, -8], [20, 20, 23], (20000, 3))
    np.testing.assert_array_equal(full.reachable(pts), crane.reachable(pts))


def test_nearest_reachable_with_a_window(windowed: robocrane.Crane, rng: np.random.Generator) -> None:
    q = windowed.random_configurations(200000, rng)
    lo, hi = windowed.outer_boom_window  # type: ignore[misc]
    q = q[(q[:, 1] + q[:, 2] >= lo) & (q[:, 1] + q[:, 2] <= hi)]
    cloud = windowed.position(q)
    pts = rng.uniform([-22, -22, -8], [22, 22, 25], (60, 3))
    near, dist = workspace.nearest_many(windowed, pts)
    for p, n, d in zip(pts, near, dist, strict=True):
        assert d == pytest.approx(np.linalg.norm(n - p), abs=1e-9)
        assert d <= np.linalg.norm(cloud - p, axis=1).min() + 1e-9  # no reachable sample is nearer
        assert windowed.ik(n, tol=1e-6).success or d == 0.0  # the nearest point is reachable


def test_numeric_backends_are_rechecked_against_the_window() -> None:
    crane = robocrane.copma510().with_outer_boom_window(50 * DEG)
    target = crane.position(np.array([0.3, -0.2, 0.1, 3.2, 0, 0, 0]))  # reachable only with phi = -5.7 deg
    assert not crane.reachable(target)
    result = crane.ik(target, method="qp")
    assert not result.success and "outer-boom window [50, 110] deg" in result.reason
    batch_result = crane.ik_batch(target[None, :], method="qp")
    assert not batch_result.success[0] and "outer-boom window" in batch_result.reasons[0]
    assert robocrane.copma510().ik(target, method="qp").success  # the same answer without the window


def _write(tmp_path: Path, table: str) -> Path:
    path = tmp_path / "crane.toml"
    path.write_text(builtin_path("copma510").read_text() + "\n" + table)
    return path


def test_crane_file_table(tmp_path: Path) -> None:
    one = robocrane.Crane.from_file(_write(tmp_path, "[outer_boom]\nmin_angle_deg = 50\n"))
    assert one.outer_boom_window == pytest.approx((50 * DEG, 110 * DEG))
    assert repr(one) == "Crane('copma510', l1=3.0 m, l3=5.6 m, outer boom 50..110 deg)"
    both = robocrane.Crane.from_file(_write(tmp_path, "[outer_boom]\nmin_angle_deg = -30\nmax_angle_deg = 60.5\n"))
    assert both.outer_boom_window == pytest.approx((-30 * DEG, 60.5 * DEG))
    code = robocrane.copma510().with_outer_boom_window(-30 * DEG, 60.5 * DEG)
    assert code.outer_boom_window == both.outer_boom_window


@pytest.mark.parametrize(("table", "message"), [
    ("[outer_boom]\nmin_angle_deg = 60\nmax_angle_deg = 50\n", "must be below max_angle_deg"),
    ("[outer_boom]\nmin_angle_deg = 'steep'\n", "min_angle_deg must be a finite number"),
    ("[outer_boom]\nmin_angle_deg = nan\n", "min_angle_deg must be a finite number"),
    ("[outer_boom]\nmin_deg = 50\n", "unknown key(s) min_deg"),
    ("[outer_boom]\n", "give min_angle_deg and/or max_angle_deg"),
    ("outer_boom = 50\n", "outer_boom must be a table"),
    ("[outer_boom]\nmin_angle_deg = -300\n", "ambiguous modulo 360 deg"),
    ("[outer_boom]\nmin_angle_deg = 120\nmax_angle_deg = 150\n", "the window [120, 150] deg leaves the crane no "
     "configuration: the luff and fold limits allow outer-boom angles theta2 + theta3 in [-160, 110] deg only"),
    ("[outer_boom]\nmin_angle_deg = -200\nmax_angle_deg = -170\n", "leaves the crane no configuration"),
])
def test_crane_file_errors(tmp_path: Path, table: str, message: str) -> None:
    text = table if not table.startswith("outer_boom =") else table
    path = tmp_path / "crane.toml"
    base = builtin_path("copma510").read_text()
    path.write_text(text + base if table.startswith("outer_boom =") else base + "\n" + text)
    with pytest.raises(ModelFileError, match=re.escape(message)):
        robocrane.Crane.from_file(path)


def test_with_outer_boom_window_errors(crane: robocrane.Crane) -> None:
    with pytest.raises(InvalidInputError, match="must be below"):
        crane.with_outer_boom_window(1.0, 0.5)
    with pytest.raises(InvalidInputError, match="numbers of radians"):
        crane.with_outer_boom_window("50")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="finite"):
        crane.with_outer_boom_window(math.nan)
    with pytest.raises(InvalidInputError, match="leaves the crane no configuration"):
        crane.with_outer_boom_window(111 * DEG, 150 * DEG)  # theta2 + theta3 is at most 10 + 100 deg
    windowed = crane.with_outer_boom_window(50 * DEG, 100 * DEG)
    with pytest.raises(InvalidInputError, match="leaves the crane no configuration"):  # limits replaced under it
        robocrane.Crane(dataclasses.replace(windowed.spec, upper=np.array([3.49, 0.17, 0.6, 5.8, 2.6, 2.6, 2.6])))
    touching = crane.with_outer_boom_window(110 * DEG, 150 * DEG)  # one outer-boom angle left: luff and fold at 10, 100
    assert touching.ik(touching.position(crane.limits.upper)).success
