"""The walk of the fast solver (``luff_search.walk_luff``) against the breakpoint enumeration it replaces.

When the start luff does not reach the target, ``fast.solve_nearest`` finds the nearest feasible breakpoint by
walking from the start luff (only the breakpoints it jumps to are computed), and leaves every case it cannot decide
with its margins to the enumeration. The references: the enumeration itself (the walk forced undecided), the
vectorized solver (``batch.solve_arrays``, numpy) and a dense luff scan with ``planar.feasible``. The cases are
built to sit on the boundaries: targets of configurations at joint limits (on a breakpoint), starts at limits with
targets a tiny step away, and targets where a law-of-cosines or fold-line argument is +-1 (tangencies).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator

import numpy as np
import pytest

import robocrane
from robocrane.kinematics import batch, fast, luff_search, planar

N = 700  # targets per case family and crane


#: name -> the crane, made with the ``crane_variant`` fixture (conftest.py)
CRANES: dict[str, Callable[[Callable[..., robocrane.Crane]], robocrane.Crane]] = {
    "copma510": lambda variant: robocrane.copma510(),
    "fold 120 (two fold lines)": lambda variant: variant(robocrane.copma510(), fold=(-20, 100)),
    "luff 200": lambda variant: variant(robocrane.copma510(), luff=(-150, 50)),
    "no minimum extension": lambda variant: variant(robocrane.copma510(), tele1=(0.0, 5.8)),
}


def _at_limits(crane: robocrane.Crane, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Tips of configurations with the fold, the total extension or the luff at a limit; starts home or random."""
    lo, hi = crane.limits.lower, crane.limits.upper
    q = crane.random_configurations(n, rng)
    part = rng.integers(0, 4, n)
    q[part == 0, 2] = np.where(rng.random(np.sum(part == 0)) < 0.5, lo[2], hi[2])
    q[part == 1, 3:] = np.where(rng.random((np.sum(part == 1), 1)) < 0.5, lo[3:], hi[3:])
    q[part == 2, 1] = np.where(rng.random(np.sum(part == 2)) < 0.5, lo[1], hi[1])
    q[part == 3, 2], q[part == 3, 3:] = lo[2], lo[3:]  # two limits at once: a corner of the workspace
    q0 = crane.random_configurations(n, rng)
    q0[: n // 2] = crane.home
    return crane.position(q), q0


def _near_start(crane: robocrane.Crane, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Starts with joints at limits; tips a step of 1e-12..1e-2 m from a configuration near the start."""
    lo, hi = crane.limits.lower, crane.limits.upper
    q0 = crane.random_configurations(n, rng)
    for j in range(1, 7):
        pick = rng.random(n) < 0.3
        q0[pick, j] = np.where(rng.random(np.sum(pick)) < 0.5, lo[j], hi[j])
    q = q0.copy()
    for j in range(1, 7):
        pick = rng.random(n) < 0.3
        q[pick, j] = np.where(rng.random(np.sum(pick)) < 0.5, lo[j], hi[j])
    step = rng.normal(0.0, 1.0, (n, 3)) * 10.0 ** rng.uniform(-12, -2, (n, 1))
    return crane.position(q) + step, q0


def _tangent(crane: robocrane.Crane, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Tips at a distance from the inner-boom pivot where an acos argument of a breakpoint is +-1, to 1e-16..1e-3."""
    lim = planar.constants(crane).lim
    radii = [lim.l3 + lim.d_min, abs(lim.l3 - lim.d_min), lim.l3 + lim.d_max, abs(lim.d_max - lim.l3)]
    radii += [lim.l3 * abs(math.cos(a)) for a in (lim.t3_lo, lim.t3_hi)]
    rho = np.array(radii)[rng.integers(0, len(radii), n)]
    rho *= 1.0 + rng.choice([-1.0, 1.0], n) * 10.0 ** rng.uniform(-16, -3, n)
    up, azimuth = rng.uniform(-math.pi, math.pi, (2, n))
    r = rho * np.cos(up)
    tips = np.stack([r * np.cos(azimuth), r * np.sin(azimuth), lim.l1 + rho * np.sin(up)], axis=1)
    q0 = crane.random_configurations(n, rng)
    q0[: n // 3] = crane.home
    return tips, q0


def _ties(crane: robocrane.Crane, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Tips on the line of the start's inner boom, closer to the knuckle than the least extension (or any distance
    when there is none): the two breakpoints of |w| = Dmin are then equally far from the start luff (a tie)."""
    lim = planar.constants(crane).lim
    q0 = crane.random_configurations(n, rng)
    t2_0 = q0[:, 1]
    rho = lim.l3 + rng.uniform(-1.0, 1.0, n) * (lim.d_min if lim.d_min > 0.0 else lim.l3)
    p_r, p_z = rho * np.cos(t2_0), -rho * np.sin(t2_0)
    tips = np.stack([p_r * np.cos(q0[:, 0]), p_r * np.sin(q0[:, 0]), lim.l1 + p_z], axis=1)
    return tips, q0


FAMILIES = {"at limits": _at_limits, "near the start": _near_start, "tangent": _tangent, "ties": _ties}


@pytest.fixture(scope="module")
def cases(crane_variant: Callable[..., robocrane.Crane]) -> dict[str, tuple[robocrane.Crane, np.ndarray, np.ndarray]]:
    """Per crane: the crane, the targets and the starts of every family."""
    rng = np.random.default_rng(3)
    out = {}
    for name, make in CRANES.items():
        crane = make(crane_variant)
        parts = [family(crane, rng, N) for family in FAMILIES.values()]
        out[name] = crane, np.concatenate([t for t, _ in parts]), np.concatenate([q for _, q in parts])
    return out


def _solve_all(crane: robocrane.Crane, tips: np.ndarray, q0: np.ndarray) -> list[fast.Q7 | None]:
    k = planar.constants(crane)
    return [fast.solve_nearest(k, *tip, start) for tip, start in zip(tips.tolist(), q0.tolist(), strict=True)]


@pytest.fixture
def walk_outcomes(monkeypatch: pytest.MonkeyPatch) -> Iterator[dict[str, int]]:
    """Counts what the walk returns while the test runs: decided (a luff or None) or undecided (NaN)."""
    counts = {"decided": 0, "undecided": 0}
    walk = luff_search.walk_luff

    def counted(*args: float) -> float | None:
        found = walk(*args)  # type: ignore[arg-type]
        counts["undecided" if found is not None and found != found else "decided"] += 1
        return found

    monkeypatch.setattr(luff_search, "walk_luff", counted)
    yield counts


@pytest.mark.parametrize("name", list(CRANES))
def test_walk_returns_the_answers_of_the_enumeration(cases, walk_outcomes, monkeypatch: pytest.MonkeyPatch,
                                                     name: str) -> None:
    crane, tips, q0 = cases[name]
    walked = _solve_all(crane, tips, q0)
    decided, undecided = walk_outcomes["decided"], walk_outcomes["undecided"]
    assert decided > 0.3 * len(tips) and undecided > 10  # both paths are exercised on these cases
    monkeypatch.setattr(luff_search, "walk_luff", lambda *args: math.nan)  # always undecided: every search enumerates
    enumerated = _solve_all(crane, tips, q0)
    assert sum(q is None for q in walked) > 0.02 * len(tips)  # failures are compared too
    assert walked == enumerated  # bit for bit, successes and failures


def test_the_cases_need_the_margins(cases, monkeypatch: pytest.MonkeyPatch) -> None:
    """Without its margins the walk would answer differently on these cases: they do reach the boundaries."""
    _, tips, q0 = cases["copma510"]
    reference = _solve_all(robocrane.copma510(), tips, q0)
    for delta, tangent in ((0.0, luff_search.WALK_TANGENT), (luff_search.WALK_DELTA, 0.0)):
        monkeypatch.setattr(luff_search, "WALK_DELTA", delta)
        monkeypatch.setattr(luff_search, "WALK_TANGENT", tangent)
        fresh = robocrane.copma510()  # constants derived with the patched margins
        assert _solve_all(fresh, tips, q0) != reference


@pytest.mark.parametrize("name", list(CRANES))
def test_walk_answers_equal_the_vectorized_solver(cases, name: str) -> None:
    """Equal to 1e-12 where the outer boom has some length: with the tip within 1e-2 m of the knuckle (a crane
    without minimum extension) the fold angle is the direction of a vector of that length, and the two solvers,
    which round it differently, may differ by more (by up to 180 deg at a length of 1e-16 m)."""
    crane, tips, q0 = cases[name]
    q_ref, ok_ref = batch.solve_arrays(planar.constants(crane), tips, q0)
    compared = 0
    for found, q, ok in zip(_solve_all(crane, tips, q0), q_ref, ok_ref, strict=True):
        assert (found is not None) == ok
        if found is not None and sum(found[3:]) >= 1e-2:
            np.testing.assert_allclose(found, q, rtol=0.0, atol=1e-12)
            compared += 1
    assert compared > 0.5 * len(tips)


def test_nearest_luff_matches_a_dense_scan(crane: robocrane.Crane, rng: np.random.Generator) -> None:
    """``luff_nearest`` (the walk's planar entry) against a 1e-5 rad grid of luffs judged by ``planar.feasible``."""
    k = planar.constants(crane)
    lim = k.lim
    grid = np.linspace(lim.t2_lo, lim.t2_hi, int((lim.t2_hi - lim.t2_lo) / 1e-5) + 1)
    step = grid[1] - grid[0]
    p_r, p_z = rng.uniform(-20.0, 20.0, (2, 150))
    t2_0 = rng.uniform(lim.t2_lo, lim.t2_hi, 150)
    searched = 0
    for pr, pz, t0 in zip(p_r.tolist(), p_z.tolist(), t2_0.tolist(), strict=True):
        found = fast.luff_nearest(k, pr, pz, t0, math.cos(t0), math.sin(t0))
        ok = planar.feasible(lim, np.array([pr]), np.array([pz]), grid)
        if found is None:
            assert not ok.any()
            continue
        assert planar.feasible(lim, np.array([pr]), np.array([pz]), np.array([found]))[0]
        if ok.any():  # else the feasible set is narrower than the grid step
            nearest = np.min(np.abs(grid[ok] - t0))
            assert abs(found - t0) <= nearest + 1e-9 and nearest <= abs(found - t0) + step
        searched += found != t0
    assert searched > 20
