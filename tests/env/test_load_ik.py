"""The environment's IK with the load: the crane's "nearest" answer, or a configuration that clears the load."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import robocrane
from robocrane.env.load_ik import candidate_order, move, moves
from robocrane.env.sites import builtin_site
from robocrane.env.world import LUFF_GRID_STEP_DEG, LiftWorld, boom_distances, luff_grid
from robocrane.kinematics.closed_form import unpack


def uncompiled(kernel):
    """The kernel's Python function (``kernel.py_func``; the function itself under ``NUMBA_DISABLE_JIT=1``)."""
    return getattr(kernel, "py_func", kernel)



def rec(records: np.ndarray) -> np.ndarray:
    """A record array as a recarray: how the kernels read fields as attributes when run uncompiled."""
    return records.view(np.recarray)


@pytest.fixture(scope="module")
def world() -> LiftWorld:
    return LiftWorld(builtin_site(1), robocrane.copma510())  # the defaults: booms "all", 5 m of rope


def _draws(world: LiftWorld, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hooks around setup row 0 (near the slew axis, where the booms pass over the load) and random starts."""
    k = np.zeros(n, dtype=np.int64)
    bx, by = world.setups["slew_axis"][0]
    hooks = np.column_stack([bx + rng.uniform(-12, 12, n), by + rng.uniform(-12, 12, n), rng.uniform(3.0, 15.0, n)])
    q0 = world.crane.random_configurations(n, rng)
    return k, hooks, q0


NO_BOUND = np.full(7, np.inf)


def run_moves(world: LiftWorld, k: np.ndarray, hooks: np.ndarray, q0: np.ndarray, kernel=moves,
              reach: np.ndarray = NO_BOUND) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The batched kernel: ``(q, ok, dist)`` for rows of setups, hooks and starts."""
    n = len(hooks)
    q, ok, dist = np.empty((n, 7)), np.empty(n, dtype=np.bool_), np.empty(n)
    if kernel is moves:
        kernel(world.geometry, world.params, world.setups, k, hooks, q0, reach, q, ok, dist)
    else:  # uncompiled: the records as recarrays
        kernel(rec(world.geometry), rec(world.params), rec(world.setups), k, hooks, q0, reach, q, ok, dist)
    return q, ok, dist


def booms(world: LiftWorld, k: np.ndarray, q: np.ndarray, hooks: np.ndarray) -> np.ndarray:
    return boom_distances(world.geometry, world.params, world.setups, k, q, hooks, np.empty(len(hooks)))


def nearest(world: LiftWorld, tips: np.ndarray, q0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The crane's own closed-form IK (``Crane.ik_batch``, policy "nearest"), the first stage's reference."""
    result = world.crane.ik_batch(tips, q0=q0)
    return np.where(result.success[:, None], result.q, q0), result.success


def test_luff_grid_spans_the_luff_range() -> None:
    grid = luff_grid(-1.0, 0.5)
    assert grid[0] == -1.0 and grid[-1] == 0.5
    steps = np.diff(grid)
    assert np.all(steps > 0) and steps.max() <= math.radians(LUFF_GRID_STEP_DEG) + 1e-12
    assert luff_grid(0.2, 0.2) == (0.2,)


def test_candidate_order_is_the_stable_sort_by_distance(rng: np.random.Generator) -> None:
    grid = np.array(luff_grid(-0.4, 1.2))
    n = len(grid)
    mids = 0.5 * (grid[1:] + grid[:-1])
    for t2_0 in [*rng.uniform(-0.5, 1.3, 300), *grid, *mids]:  # ties on the grid luffs and the midpoints
        order = np.empty(n)
        candidate_order(grid, n, t2_0, order)
        np.testing.assert_array_equal(order, np.argsort(np.abs(grid - t2_0), kind="stable"))
        again = np.empty(n)
        uncompiled(candidate_order)(grid, n, t2_0, again)
        np.testing.assert_array_equal(order, again)


def test_answers_reach_the_tip_within_limits_and_clear_the_booms(world: LiftWorld, rng: np.random.Generator) -> None:
    n = 2000
    k, hooks, q0 = _draws(world, rng, n)
    tips = world.tips_in_crane(k, hooks)
    q, ok, dist = run_moves(world, k, hooks, q0)
    hit = ok & (dist <= 0.0)
    nearest_q, nearest_ok = nearest(world, tips, q0)
    nearest_hit = (booms(world, k, nearest_q, hooks) < world.boom_margin) & nearest_ok
    assert np.array_equal(ok, nearest_ok)  # stage 2 changes configurations, never reachability
    assert nearest_hit.sum() > 100 and (nearest_hit & ~hit).sum() > 50  # the fallback is exercised and helps
    crane = world.crane
    assert crane.limits.contains(q[ok], tol=1e-9).all()
    np.testing.assert_allclose(crane.position(q[ok]), tips[ok], atol=1e-9)
    # the returned distance is that of the returned configuration (the boom distance is pinned to coal elsewhere)
    np.testing.assert_array_equal(dist[ok], booms(world, k, q, hooks)[ok])
    assert np.all(np.isinf(dist[~ok])) and np.array_equal(q[~ok], q0[~ok])
    keep = ok & ~nearest_hit  # where "nearest" was already clear by the margin, its answer stands
    np.testing.assert_allclose(q[keep], nearest_q[keep], rtol=0, atol=1e-12)


def test_batched_loop_equals_the_scalar_kernel_compiled_and_not(world: LiftWorld, rng: np.random.Generator) -> None:
    n = 300
    k, hooks, q0 = _draws(world, rng, n)
    q, ok, dist = run_moves(world, k, hooks, q0)
    q_py, ok_py, dist_py = run_moves(world, k, hooks, q0, uncompiled(moves))
    np.testing.assert_array_equal(ok_py, ok)
    np.testing.assert_array_equal(q_py, q)
    np.testing.assert_array_equal(dist_py, dist)
    work = np.empty(7 + len(world.luff_grid))
    geometry = unpack(world.crane.geometry)
    for i in range(n):
        for kernel, records in ((move, lambda a: a), (uncompiled(move), rec)):
            out = np.empty(7)
            got = kernel(geometry, records(world.params), records(world.setups)[0], *hooks[i], q0[i], NO_BOUND, out,
                         work)
            assert (got[0], min(got[1], got[2])) == (ok[i], dist[i])
            if ok[i]:
                np.testing.assert_array_equal(out, q[i])


def test_lifting_straight_up_beside_the_crane_keeps_the_booms_clear(world: LiftWorld) -> None:
    # Setup 1 (row 0) stands at (6, -4) facing north; a container 7 m south of it is lifted straight up.
    # Keeping the luff ("nearest") steepens the outer boom over the load; the load-aware IK changes the
    # luff instead, so every step of the lift is collision-free.
    crane = world.crane
    bx, by = world.setups["slew_axis"][0]
    k = np.zeros(1, dtype=np.int64)
    q = crane.home.astype(float)[None]
    nearest_hits = 0
    for z in np.arange(4.0, 14.01, 0.5):
        hook = np.array([[bx, by - 7.0, z]])
        tip = world.tips_in_crane(k, hook)
        near_q, _ = nearest(world, tip, q)
        nearest_hits += bool(booms(world, k, near_q, hook)[0] < world.boom_margin)
        q_next, ok, dist = run_moves(world, k, hook, q)
        assert ok[0] and dist[0] >= world.boom_margin, z
        np.testing.assert_allclose(crane.position(q_next[0]), tip[0], atol=1e-9)
        q = q_next
    assert nearest_hits > 0  # the situation does need the second stage


def test_clear_booms_false_keeps_the_nearest_answer(world: LiftWorld, rng: np.random.Generator) -> None:
    plain = LiftWorld(world.site, world.crane, clear_booms=False)
    k, hooks, q0 = _draws(world, rng, 800)
    q, ok, dist = run_moves(plain, k, hooks, q0)
    nearest_q, nearest_ok = nearest(plain, plain.tips_in_crane(k, hooks), q0)
    np.testing.assert_array_equal(ok, nearest_ok)
    np.testing.assert_allclose(q, nearest_q, rtol=0, atol=1e-12)
    assert (ok & (dist <= 0.0)).sum() > 50


def _candidate(crane, slew: float, p_r: float, p_z: float, t2: float) -> np.ndarray | None:
    """The configuration with slew ``slew`` and luff ``t2`` whose tip is at ``(p_r, p_z)`` in the boom plane, from
    the booms' geometry (knuckle, outer-boom vector, sequential telescopes), or None when a limit forbids it."""
    lo, hi = crane.limits.lower, crane.limits.upper
    w_r, w_z = p_r - crane.l3 * math.cos(t2), p_z + crane.l3 * math.sin(t2)  # knuckle -> tip
    ext = math.hypot(w_r, w_z)
    mid = 0.5 * (lo[2] + hi[2])
    t3 = math.remainder(math.atan2(w_r, w_z) - t2 - mid, 2 * math.pi) + mid
    tol = 1e-9
    if not (lo[3:].sum() - tol <= ext <= hi[3:].sum() + tol and lo[2] - tol <= t3 <= hi[2] + tol):
        return None
    window = crane.spec.outer_boom_window
    if window is not None and not window[0] - tol <= t2 + t3 <= window[1] + tol:
        return None
    rest, tele = ext - lo[3:].sum(), []
    for low, high in zip(lo[3:], hi[3:], strict=True):
        take = min(max(rest, 0.0), high - low)
        tele.append(low + take)
        rest -= take
    return np.array([slew, t2, min(max(t3, lo[2]), hi[2]), *tele])


def _reference(world: LiftWorld, k: np.ndarray, hooks: np.ndarray, tips: np.ndarray, q0: np.ndarray,
               reach: np.ndarray = NO_BOUND) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The rule of the module docstring, exhaustively and independently: the crane's own solver for stage 1, then
    (when its booms come within the margin of the load, or it leaves ``reach``) every candidate in order (stable
    sort by the luff distance; same side, then over the top) from the booms' geometry, the first within
    ``reach`` whose exact boom distance is at least the margin; else stage 1 stands if within ``reach``."""
    crane = world.crane
    q, ok = nearest(world, tips, q0)
    dist = booms(world, k, q, hooks)
    dist[~ok] = np.inf
    inside = np.all(np.abs(q - q0) <= reach, axis=1)
    lo, hi = crane.limits.lower, crane.limits.upper
    grid = np.asarray(world.luff_grid)
    for i in np.flatnonzero(ok & ((dist < world.boom_margin) | ~inside)):
        t2_0 = min(max(q0[i, 1], lo[1]), hi[1])
        luffs = grid[np.argsort(np.abs(grid - t2_0), kind="stable")]
        t1 = q[i, 0]
        p_r, p_z = tips[i, 0] * math.cos(t1) + tips[i, 1] * math.sin(t1), tips[i, 2] - crane.l1
        start = min(max(q0[i, 0], lo[0]), hi[0])  # the over-the-top slew: t1 + pi + 2 pi n nearest the start
        others = [a for a in t1 + math.pi + 2 * math.pi * np.arange(-3, 4) if lo[0] - 1e-13 <= a <= hi[0] + 1e-13]
        sides = [(t1, p_r)] + ([(min(others, key=lambda a: abs(a - start)), -p_r)] if others else [])
        cands = [c for slew, radius in sides for t2 in luffs
                 if (c := _candidate(crane, slew, radius, p_z, t2)) is not None]
        found = False
        for cand in cands:
            np.testing.assert_allclose(crane.position(cand), tips[i], atol=1e-9)  # the geometry is right
            d = booms(world, k[i:i + 1], cand[None], hooks[i:i + 1])[0]
            if np.all(np.abs(cand - q0[i]) <= reach) and d >= world.boom_margin:
                q[i], dist[i], found = cand, d, True
                break
        if not found and not inside[i]:
            ok[i], dist[i], q[i] = False, np.inf, q0[i]
    return q, ok, dist


def _changed_world(joint: int, lower: float, upper: float) -> LiftWorld:
    """The default world with one joint's limits changed [rad]."""
    from robocrane.kinematics.crane import Crane

    spec = robocrane.copma510().spec
    lo, hi = spec.lower.copy(), spec.upper.copy()
    lo[joint], hi[joint] = lower, upper
    return LiftWorld(builtin_site(1), Crane(dataclasses.replace(spec, lower=lo, upper=hi)))


@pytest.mark.parametrize("case", ["default", "inner", "narrow-slew", "wide-fold", "outer-window", "one-step"])
def test_moves_match_the_exhaustive_reference(case: str, rng: np.random.Generator) -> None:
    reach = NO_BOUND
    if case == "narrow-slew":  # +-115 deg: some over-the-top slews are out of the window
        world = _changed_world(0, -2.0, 2.0)
    elif case == "wide-fold":  # a fold window over 180 deg: either fold line suffices
        world = _changed_world(2, -1.3962634, 2.2)
    elif case == "outer-window":  # the outer boom's window: feasibility has its lines too
        world = LiftWorld(builtin_site(1), robocrane.copma510().with_outer_boom_window(0.1, 2.6))
    else:
        world = LiftWorld(builtin_site(1), robocrane.copma510(), booms="inner" if case == "inner" else "all")
    k, hooks, q0 = _draws(world, rng, 400)
    if case == "one-step":  # one step's joint reach (4 s at the crane's speeds), starts near the hooks' poses
        reach = world.velocity_limits * 4.0
        q0, _ = nearest(world, world.tips_in_crane(k, hooks + rng.uniform(-1.0, 1.0, hooks.shape)), q0)
    tips = world.tips_in_crane(k, hooks)
    want_q, want_ok, want_dist = _reference(world, k, hooks, tips, q0, reach)
    nearest_q, _ = nearest(world, tips, q0)
    assert (np.any(np.abs(want_q - nearest_q) > 1e-9, axis=1) & want_ok).sum() > 20
    if case == "one-step":  # the bound refuses some moves and is kept by every answer
        assert 5 < (~want_ok).sum() and np.all(np.abs(want_q - q0)[want_ok] <= reach)
    q, ok, dist = run_moves(world, k, hooks, q0, reach=reach)
    np.testing.assert_array_equal(ok, want_ok)
    np.testing.assert_allclose(q, want_q, rtol=0, atol=1e-9)
    np.testing.assert_allclose(dist[ok], want_dist[ok], rtol=0, atol=1e-9)
    assert np.array_equal(dist > 0.0, want_dist > 0.0)
