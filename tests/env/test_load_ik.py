"""The environment's load-aware IK: the crane's "nearest" answer, or a configuration that clears the load."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.env.boom_plane import boom_plane
from robocrane.env.load_ik import FEW_ROWS, LUFF_GRID_STEP_DEG, luff_grid, move, move_batch
from robocrane.env.sites import builtin_site
from robocrane.env.world import LiftWorld
from robocrane.kinematics import closed_form, planar


def _telescope(g: np.ndarray, ext: np.ndarray) -> np.ndarray:
    """The closed form's sequential telescoping of each total extension: ``(n, 4)``."""
    q = np.zeros((len(ext), 7))
    k = closed_form.unpack(g)
    for row, value in zip(q, ext.tolist(), strict=True):
        closed_form.telescope(k, value, closed_form.SEQUENTIAL, row)
    return q[:, 3:]


@pytest.fixture(scope="module")
def world() -> LiftWorld:
    return LiftWorld(builtin_site(1), robocrane.copma510())  # the defaults: booms "all", 5 m of rope


def _draws(world: LiftWorld, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hooks around setup row 0 (near the slew axis, where the booms pass over the load) and random starts."""
    k = np.zeros(n, dtype=np.intp)
    bx, by = world.base_xy[0]
    hooks = np.column_stack([bx + rng.uniform(-12, 12, n), by + rng.uniform(-12, 12, n), rng.uniform(3.0, 15.0, n)])
    q0 = world.crane.random_configurations(n, rng)
    return k, hooks, q0


def test_luff_grid_spans_the_luff_range() -> None:
    grid = luff_grid(-1.0, 0.5)
    assert grid[0] == -1.0 and grid[-1] == 0.5
    steps = np.diff(grid)
    assert np.all(steps > 0) and steps.max() <= math.radians(LUFF_GRID_STEP_DEG) + 1e-12
    assert luff_grid(0.2, 0.2) == (0.2,)


def test_answers_reach_the_tip_within_limits_and_clear_the_booms(world: LiftWorld, rng: np.random.Generator) -> None:
    n = 2000
    k, hooks, q0 = _draws(world, rng, n)
    tips = world.tips_in_crane(k, hooks)
    q, ok, dist = move_batch(world, k, hooks, tips, q0)
    hit = ok & (dist <= 0.0)
    nearest_q, nearest_ok = world.kin.solve_batch(tips, q0)
    nearest_hit = (world.boom_distance_batch(k, nearest_q, hooks) <= 0.0) & nearest_ok
    assert np.array_equal(ok, nearest_ok)  # stage 2 changes configurations, never reachability
    assert nearest_hit.sum() > 100 and (nearest_hit & ~hit).sum() > 50  # the fallback is exercised and helps
    crane = world.crane
    assert crane.limits.contains(q[ok], tol=1e-9).all()
    np.testing.assert_allclose(crane.position(q[ok]), tips[ok], atol=1e-9)
    # the returned distance is that of the returned configuration (the boom distance is pinned to coal elsewhere)
    np.testing.assert_allclose(dist[ok], world.boom_distance_batch(k, q, hooks)[ok], rtol=0, atol=1e-12)
    assert np.all(np.isinf(dist[~ok]))
    # where "nearest" was already clear, its answer stands
    keep = ok & ~nearest_hit
    assert np.array_equal(q[keep], nearest_q[keep])


def test_scalar_and_batch_agree(world: LiftWorld, rng: np.random.Generator) -> None:
    n = 600
    k, hooks, q0 = _draws(world, rng, n)
    tips = world.tips_in_crane(k, hooks)
    q, ok, dist = move_batch(world, k, hooks, tips, q0)
    nearest_q, _ = world.kin.solve_batch(tips, q0)
    changed = ok & np.any(q != nearest_q, axis=1)
    assert changed.sum() > 20  # rows where the second stage chose the configuration
    for i in range(n):
        qs, dist_s = move(world, int(k[i]), tuple(hooks[i].tolist()), tuple(q0[i].tolist()))
        assert (qs is not None) == bool(ok[i])
        if qs is None:
            continue
        assert dist_s == pytest.approx(dist[i], abs=1e-9)
        np.testing.assert_allclose(qs, q[i], atol=1e-9)


def test_numpy_scalars_give_the_answers_of_floats(world: LiftWorld, rng: np.random.Generator) -> None:
    """Hooks and starts as numpy float64 (their comparisons give numpy bools): the same search and answers."""
    k, hooks, q0 = _draws(world, rng, 300)
    searched = 0
    for i in range(len(k)):
        want = move(world, int(k[i]), tuple(hooks[i].tolist()), tuple(q0[i].tolist()))
        got = move(world, int(k[i]), tuple(hooks[i]), tuple(q0[i]))
        assert got == want
        nearest = world.kin.solve(*world.tip_in_crane(int(k[i]), *hooks[i].tolist()), tuple(q0[i].tolist()))
        searched += want[0] is not None and want[0] != nearest
    assert searched > 10  # the second stage chose these


def test_lifting_straight_up_beside_the_crane_keeps_the_booms_clear(world: LiftWorld) -> None:
    # Setup 1 (row 0) stands at (6, -4) facing north; a container 7 m south of it is lifted straight up.
    # Keeping the luff ("nearest") steepens the outer boom over the load; the load-aware IK changes the
    # luff instead, so every step of the lift is collision-free.
    crane = world.crane
    bx, by = world.base_xy[0]
    hook = (bx, by - 7.0, 4.0)
    q, dist = move(world, 0, hook, tuple(crane.home.tolist()))
    assert q is not None and dist > 0.0
    nearest_hits = 0
    for z in np.arange(4.5, 14.01, 0.5):
        hook = (bx, by - 7.0, float(z))
        tip = world.tip_in_crane(0, *hook)
        nearest = world.kin.solve(*tip, q)
        nearest_hits += nearest is not None and world.boom_distance(0, nearest, *hook) <= 0.0
        q_next, dist = move(world, 0, hook, q)
        assert q_next is not None and dist > 0.0, z
        np.testing.assert_allclose(crane.position(np.array(q_next)), tip, atol=1e-9)
        q = q_next
    assert nearest_hits > 0  # the situation does need the second stage


def test_clear_booms_false_keeps_the_nearest_answer(world: LiftWorld, rng: np.random.Generator) -> None:
    plain = LiftWorld(world.site, world.crane, clear_booms=False)
    k, hooks, q0 = _draws(world, rng, 800)
    tips = plain.tips_in_crane(k, hooks)
    q, ok, dist = move_batch(plain, k, hooks, tips, q0)
    nearest_q, nearest_ok = plain.kin.solve_batch(tips, q0)
    assert np.array_equal(q, nearest_q) and np.array_equal(ok, nearest_ok)
    hit = ok & (dist <= 0.0)
    assert hit.sum() > 50
    i = int(np.flatnonzero(hit)[0])
    q_s, dist_s = move(plain, int(k[i]), tuple(hooks[i].tolist()), tuple(q0[i].tolist()))
    assert dist_s == 0.0 and q_s is not None
    np.testing.assert_allclose(q_s, nearest_q[i], atol=1e-12)


def _reference(world: LiftWorld, k: np.ndarray, hooks: np.ndarray, tips: np.ndarray,
               q0: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rule of the module docstring, exhaustively: every candidate in order, the exact distance of each."""
    q, ok = world.kin.solve_batch(tips, q0)
    dist = world.boom_distance_batch(k, q, hooks)
    dist[~ok] = np.inf
    k_ik = world.kin.constants
    lim = k_ik.lim
    for i in np.flatnonzero(dist <= 0.0):
        t1 = q[i, 0]
        p_r = tips[i, 0] * math.cos(t1) + tips[i, 1] * math.sin(t1)
        p_z = tips[i, 2] - lim.l1
        t2_0 = min(max(q0[i, 1], lim.t2_lo), lim.t2_hi)
        luffs = np.asarray(world.luff_grid)[np.argsort(np.abs(np.asarray(world.luff_grid) - t2_0), kind="stable")]
        other = closed_form.slew(closed_form.unpack(world.crane.geometry), t1 + math.pi,
                                 min(max(q0[i, 0], k_ik.t1_lo), k_ik.t1_hi))
        cands = []
        for slew, radius in ((t1, p_r), (other, -p_r)):
            feas = planar.feasible(lim, np.full(len(luffs), radius), np.full(len(luffs), p_z), luffs)
            if math.isnan(slew) or not feas.any():
                continue
            t2, t3, ext = planar.complete(lim, np.full(feas.sum(), radius), np.full(feas.sum(), p_z), luffs[feas])
            cands.append(np.column_stack([np.full(len(t2), slew), t2, t3, _telescope(world.crane.geometry, ext)]))
        if not cands:
            continue
        qc = np.concatenate(cands)
        dc = world.boom_distance_batch(np.full(len(qc), k[i]), qc, np.tile(hooks[i], (len(qc), 1)))
        clear = np.flatnonzero(dc > 0.0)
        if len(clear):
            q[i], dist[i] = qc[clear[0]], dc[clear[0]]
    return q, ok, dist


def _changed_world(joint: int, lower: float, upper: float) -> LiftWorld:
    """The default world with one joint's limits changed [rad]."""
    import dataclasses

    from robocrane.kinematics.crane import Crane

    spec = robocrane.copma510().spec
    lo, hi = spec.lower.copy(), spec.upper.copy()
    lo[joint], hi[joint] = lower, upper
    return LiftWorld(builtin_site(1), Crane(dataclasses.replace(spec, lower=lo, upper=hi)))


@pytest.mark.parametrize("case", ["default", "wide-band", "inner", "narrow-slew", "wide-fold", "outer-window"])
def test_batch_and_row_by_row_paths_match_the_exhaustive_reference(case: str, rng: np.random.Generator) -> None:
    if case == "narrow-slew":  # +-115 deg: some over-the-top slews are out of the window
        world = _changed_world(0, -2.0, 2.0)
    elif case == "wide-fold":  # a fold window over 180 deg: either fold line suffices
        world = _changed_world(2, -1.3962634, 2.2)
        assert not world.kin.constants.lim.fold_all
    elif case == "outer-window":  # the outer boom's window: feasibility has its lines too
        world = LiftWorld(builtin_site(1), robocrane.copma510().with_outer_boom_window(0.1, 2.6))
        assert world.kin.constants.lim.outer_lines
    else:
        world = LiftWorld(builtin_site(1), robocrane.copma510(), booms="inner" if case == "inner" else "all")
    if case == "wide-band":  # many candidates between the grown and the shrunk box: the exact distance decides
        boom_plane(world, margin=0.05)
    k, hooks, q0 = _draws(world, rng, 500)
    tips = world.tips_in_crane(k, hooks)
    want_q, want_ok, want_dist = _reference(world, k, hooks, tips, q0)
    nearest_q, _ = world.kin.solve_batch(tips, q0)
    assert (np.any(want_q != nearest_q, axis=1) & want_ok).sum() > 20
    q, ok, dist = move_batch(world, k, hooks, tips, q0)  # one call: the batched stage 2
    np.testing.assert_array_equal(ok, want_ok)
    np.testing.assert_allclose(q, want_q, rtol=0, atol=1e-12)
    np.testing.assert_allclose(dist[ok], want_dist[ok], rtol=0, atol=1e-12)
    assert np.array_equal(dist > 0.0, want_dist > 0.0)
    chunk = 3
    assert chunk <= FEW_ROWS  # chunks of 3 rows: stage 2 row by row
    for s in range(0, len(k), chunk):
        part = slice(s, s + chunk)
        q_p, ok_p, dist_p = move_batch(world, k[part], hooks[part], tips[part], q0[part])
        np.testing.assert_allclose(q_p, want_q[part], rtol=0, atol=1e-12)
        np.testing.assert_allclose(dist_p[ok_p], want_dist[part][ok_p], rtol=0, atol=1e-12)
