"""The swept check of a step's motion: the bound on how far any point moves, the conservative advancement
against dense sampling, and a thin wall between two poses that only the swept check sees."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterator

import numpy as np
import pytest

from robocrane.env import builtin_site
from robocrane.env.scenarios import ScenarioSet
from robocrane.env.step import LiftBatch, LiftDynamics, pack
from robocrane.env.sweep import (
    COLLISION,
    FREE,
    OVERLOAD,
    RESOLUTION_M,
    gaps_of,
    hook_and_radius,
    hook_of,
    hook_speed,
    point_speed,
    relative_speeds,
    sweep,
    tip_reach,
)
from robocrane.env.world import LiftWorld, boom_distance, boom_gaps, clearance, records, setup_dtype
from robocrane.kinematics.closed_form import unpack
from robocrane.kinematics.crane import copma510

CRANE = copma510()
K = unpack(CRANE.geometry)


def _random_q(rng: np.random.Generator, n: int) -> np.ndarray:
    lo, hi = CRANE.limits.lower, CRANE.limits.upper
    return lo + rng.random((n, 7)) * (hi - lo)


def _points(q: np.ndarray, rope: float) -> np.ndarray:
    """Points of the booms (pivot to knuckle, knuckle to tip) and the hook, from the DH chain's frames ``(m, 3)``."""
    frames = CRANE.chain.frames(q)
    pivot, knuckle, tip = frames[1, :3, 3], frames[3, :3, 3], frames[-1, :3, 3]
    u = np.linspace(0.0, 1.0, 21)[:, None]
    hook = tip - np.array([0.0, 0.0, rope])
    return np.concatenate([pivot + u * (knuckle - pivot), knuckle + u * (tip - knuckle), hook[None]])


def test_frames_used_as_reference_are_pivot_knuckle_and_tip() -> None:
    q = CRANE.home
    frames = CRANE.chain.frames(q)
    np.testing.assert_allclose(frames[1, :3, 3], [0.0, 0.0, CRANE.l1], atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(frames[3, :3, 3] - frames[1, :3, 3]), CRANE.l3, atol=1e-12)
    np.testing.assert_allclose(frames[-1, :3, 3], CRANE.position(q), atol=1e-12)


def _reach(q: np.ndarray) -> float:
    """The boom tip's distance from the luff pivot, from the DH chain's frames."""
    frames = CRANE.chain.frames(q)
    return float(np.linalg.norm(frames[-1, :3, 3] - frames[1, :3, 3]))


def test_speed_bounds_hold_for_every_point_of_booms_and_hook() -> None:
    # dense samples of the DH chain's frames along random joint-space lines: no point moves faster per unit
    # of s than point_speed, the hook no faster than hook_speed, no boom point faster relative to the hook
    # than its boom's bound, and the bounds are not loose by more than a small factor on some line; lines
    # whose fold passes pi/2 and lines that stay on one side of it (the sine from the ends' reaches)
    rng = np.random.default_rng(3)
    q0s, q1s = _random_q(rng, 90), _random_q(rng, 90)
    q1s[30:60] = q0s[30:60] + (q1s[30:60] - q0s[30:60]) * 0.05  # short moves too
    q0s[60:, 2], q1s[60:, 2] = rng.uniform(-1.3, 0.5, 30), rng.uniform(-1.3, 0.5, 30)  # the fold below pi/2
    s = np.linspace(0.0, 1.0, 401)
    tightest = np.zeros(4)
    for q0, q1 in zip(q0s, q1s, strict=True):
        hook = hook_speed(K, q0, q1, _reach(q0), _reach(q1))
        bounds = np.array([point_speed(K, q0, q1), hook, *relative_speeds(K, q0, q1, hook)])
        pts = np.stack([_points(q0 + t * (q1 - q0), 5.0) for t in s])  # (s, 43, 3): inner, outer, hook
        rel = pts[:, :42] - pts[:, 42:]
        speeds = np.array([np.linalg.norm(np.diff(pts, axis=0), axis=2).max(),
                           np.linalg.norm(np.diff(pts[:, 42], axis=0), axis=1).max(),
                           np.linalg.norm(np.diff(rel[:, :21], axis=0), axis=2).max(),
                           np.linalg.norm(np.diff(rel[:, 21:], axis=0), axis=2).max()]) / (s[1] - s[0])
        assert np.all(speeds <= bounds * (1 + 1e-9))
        tightest = np.maximum(tightest, speeds / bounds)
    assert np.all(tightest > 0.5)
    # the hook's bound is below the all-points bound where the booms are not in line
    q0, q1 = q0s[60], q1s[60]
    assert hook_speed(K, q0, q1, _reach(q0), _reach(q1)) < 0.95 * point_speed(K, q0, q1)


def test_tip_reach_is_the_tips_distance_from_axis_and_pivot() -> None:
    world = LiftWorld(builtin_site(3), CRANE)
    rng = np.random.default_rng(10)
    for row in (0, len(world.setups) - 1):
        setup = world.setups[row]
        for q in _random_q(rng, 10):
            radius, reach = tip_reach(K, world.params, setup, *hook_of(K, world.params, setup, q))
            tip = CRANE.position(q)
            assert radius == pytest.approx(math.hypot(tip[0], tip[1]), abs=1e-9)
            assert reach == pytest.approx(_reach(q), abs=1e-9)


def test_hook_and_radius_match_the_crane_fk() -> None:
    world = LiftWorld(builtin_site(3), CRANE)
    rng = np.random.default_rng(4)
    for row in range(len(world.setups)):
        setup = world.setups[row]
        for q in _random_q(rng, 20):
            tip = CRANE.position(q)
            c, s = math.cos(setup["heading"]), math.sin(setup["heading"])
            axis = setup["slew_axis"]
            expected = (axis[0] + c * tip[0] - s * tip[1], axis[1] + s * tip[0] + c * tip[1],
                        tip[2] - world.rope_length)
            np.testing.assert_allclose(hook_of(K, world.params, setup, q), expected, atol=1e-9)
            assert hook_and_radius(K, world.params, setup, q)[3] == pytest.approx(math.hypot(tip[0], tip[1]),
                                                                                abs=1e-9)


def _ends(world: LiftWorld, setup: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> tuple[tuple[float, ...], ...]:
    """The ``start`` and ``end`` arguments of :func:`sweep`: the hook of ``q0``; the hook of ``q1`` and its booms'
    distances."""
    h = hook_of(K, world.params, setup, q1)
    return hook_of(K, world.params, setup, q0), (*h, *boom_gaps(K, world.params, setup, q1, *h))


def _far_others() -> tuple[np.ndarray, np.ndarray]:
    lo = np.full((2, 3), -1000.0)
    return lo, lo + 1.0


def _dense(world: LiftWorld, setup: np.ndarray, lo: np.ndarray, hi: np.ndarray, q0: np.ndarray, q1: np.ndarray,
           n: int = 2001) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Contact, radius margin and s of ``n`` evenly spaced configurations of the line ``q0 -> q1``."""
    s = np.linspace(0.0, 1.0, n)
    contact, margin = np.zeros(n, dtype=bool), np.zeros(n)
    for i, t in enumerate(s):
        q = q0 + t * (q1 - q0)
        h = hook_of(K, world.params, setup, q)
        c = min(clearance(world.params, setup, lo, hi, *h), boom_distance(K, world.params, setup, q, *h))
        contact[i] = c <= 0.0
        margin[i] = world.max_radius - hook_and_radius(K, world.params, setup, q)[3]
    return contact, margin, s


def _motions(world: LiftWorld, seed: int, scales: tuple[float, ...]) -> Iterator[tuple[np.ndarray, ...]]:
    """``(setup, others_lo, others_hi, q0, q1)``: from 96 scenario starts (pool seed ``seed``), a random motion
    of each of ``scales`` times one step's reach (drawn with seed ``seed + 1``), within the joint limits."""
    from robocrane.env.scenarios import sample_scenarios

    scen = sample_scenarios(world, np.random.default_rng(seed), 96)
    reach = world.velocity_limits * 4.0
    rng = np.random.default_rng(seed + 1)
    for i in range(len(scen)):
        lo, hi = scen.others[i] - world.size, scen.others[i] + world.size
        for scale in scales:
            q1 = np.clip(scen.q_start[i] + scale * reach * rng.uniform(-1, 1, 7), CRANE.limits.lower,
                         CRANE.limits.upper)
            yield world.setups[scen.setup_row[i]], lo, hi, scen.q_start[i], q1


def test_sweep_finds_every_contact_dense_sampling_finds() -> None:
    # motions within one step's reach from pool starts of case 3 (the ground 1 m below, the other
    # containers, the carrier, the booms): whenever dense sampling meets a contact that lasts longer than the
    # resolution (in the distance its points travel), the sweep reports a collision at a configuration in
    # contact; a free sweep has no such contact
    world = LiftWorld(builtin_site(3), CRANE)
    q_at = np.empty(7)
    outcomes = {FREE: 0, COLLISION: 0, OVERLOAD: 0}
    for setup, lo, hi, q0, q1 in _motions(world, 5, (1.0,)):
        gaps = np.empty(3)
        gaps_of(K, world.params, setup, lo, hi, q0, gaps)
        event, checks = sweep(K, world.params, setup, lo, hi, q0, q1, *_ends(world, setup, q0, q1), gaps, q_at)
        outcomes[event] += 1
        contact, margin, s = _dense(world, setup, lo, hi, q0, q1)
        speed = point_speed(K, q0, q1)
        if event == COLLISION:
            h = hook_of(K, world.params, setup, q_at)
            c = min(clearance(world.params, setup, lo, hi, *h), boom_distance(K, world.params, setup, q_at, *h))
            assert c <= 0.0
            continue
        # no contact run (nor radius excess) the sweep should have seen before its end
        stop = 1.0 if event == FREE else float(np.dot(q_at - q0, q1 - q0) / np.dot(q1 - q0, q1 - q0))
        for bad in (contact, margin < 0.0):
            runs = np.flatnonzero(np.diff(np.concatenate([[0], bad.astype(int), [0]])))
            for a, b in zip(runs[::2], runs[1::2], strict=True):
                if s[a] < stop:
                    assert (s[b - 1] - s[a]) * speed < RESOLUTION_M + 2 * speed * (s[1] - s[0])
    assert outcomes[FREE] > 10 and outcomes[COLLISION] > 10


def _sweep_measuring_every_check(world: LiftWorld, setup: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                                 q0: np.ndarray, q1: np.ndarray, gaps: np.ndarray) -> tuple[int, int, np.ndarray]:
    """The conservative advancement of :func:`sweep` in plain Python with every distance measured at every check:
    ``(outcome, checks, q_at)``, the last check's distances into ``gaps``."""
    w = world.params[0]
    h0, h1 = hook_of(K, world.params, setup, q0), hook_of(K, world.params, setup, q1)
    (radius, reach0), (_, reach1) = tip_reach(K, world.params, setup, *h0), tip_reach(K, world.params, setup, *h1)
    speed = hook_speed(K, q0, q1, reach0, reach1)
    inner_speed, outer_speed = relative_speeds(K, q0, q1, speed)
    fastest = point_speed(K, q0, q1)
    margin = w["max_radius"] - radius
    s, checks = 0.0, 0
    while True:
        if fastest > 0.0:
            ds = min(gaps[0] / speed, gaps[1] / inner_speed, margin / speed)
            if outer_speed > 0.0:
                ds = min(ds, gaps[2] / outer_speed)
            s = min(1.0, s + max(ds, RESOLUTION_M / fastest))
        else:
            s = 1.0
        q = q1.copy() if s >= 1.0 else q0 + s * (q1 - q0)
        h, radius = (h1, math.hypot(h1[0] - setup["slew_axis"][0], h1[1] - setup["slew_axis"][1])) if s >= 1.0 \
            else (hook_and_radius(K, world.params, setup, q)[:3], hook_and_radius(K, world.params, setup, q)[3])
        gaps[:] = (clearance(world.params, setup, lo, hi, *h), *boom_gaps(K, world.params, setup, q, *h))
        margin = w["max_radius"] - radius
        checks += 1
        if gaps.min() <= 0.0:
            return COLLISION, checks, q
        if margin < 0.0:
            return OVERLOAD, checks, q
        if s >= 1.0:
            return FREE, checks, q


def test_sweep_measures_the_booms_only_where_it_decides() -> None:
    # the booms' distances between the ends are lower bounds unless one could decide: the same checks, the
    # same outcome and configuration as measuring every distance at every check, and the last check's
    # distances measured
    world = LiftWorld(builtin_site(3), CRANE)
    q_at = np.empty(7)
    outcomes = {FREE: 0, COLLISION: 0, OVERLOAD: 0}
    for setup, lo, hi, q0, q1 in _motions(world, 8, (1.0, 0.3)):
        gaps = np.empty(3)
        gaps_of(K, world.params, setup, lo, hi, q0, gaps)
        ref_gaps = gaps.copy()
        event, checks = sweep(K, world.params, setup, lo, hi, q0, q1, *_ends(world, setup, q0, q1), gaps, q_at)
        ref_event, ref_checks, ref_q = _sweep_measuring_every_check(world, setup, lo, hi, q0, q1, ref_gaps)
        assert (event, checks) == (ref_event, ref_checks)
        np.testing.assert_array_equal(q_at, ref_q)
        np.testing.assert_array_equal(gaps, ref_gaps)
        outcomes[event] += 1
    assert outcomes[FREE] > 20 and outcomes[COLLISION] > 10


def _walled_world(thickness: float) -> tuple[LiftWorld, np.ndarray, np.ndarray, np.ndarray]:
    """Case 2's site with a small load (0.1 m cube) and a wall of ``thickness`` [m] between two poses of
    setup row 0; returns the world (its setups carrying the wall) and the poses q0, q1."""
    site = dataclasses.replace(builtin_site(2), container_size=np.array([0.1, 0.1, 0.1]))
    world = LiftWorld(site, CRANE)
    q0 = np.array([-math.pi, -0.6, 1.385, 5.8, 2.2, 0.0, 0.0])  # the hook about 7 m up, 10 m out, in the open
    q1 = q0.copy()
    q1[0] += math.radians(30.0)  # 30 deg of slew: within one 4 s step (12 deg/s)
    row = 0
    setup = world.setups[row]
    mid = q0 + 0.5 * (q1 - q0)
    h0, h1, hm = (np.array(hook_of(K, world.params, setup, q)) for q in (q0, q1, mid))
    # a wall through the middle of the arc, across the hook's motion, from the ground to above the hook
    along = (h1 - h0) / np.linalg.norm(h1 - h0)
    axis = int(np.argmax(np.abs(along[:2])))
    lo, hi = hm - 3.0, hm + 3.0
    lo[2], hi[2] = 0.0, hm[2] + 3.0
    lo[axis], hi[axis] = hm[axis] - thickness / 2, hm[axis] + thickness / 2
    count = int(setup["n_boxes"])
    out = records(setup_dtype(count + 1), len(world.setups))
    for name in world.setups.dtype.names:
        if name not in ("box_lo", "box_hi"):
            out[name] = world.setups[name]
    out["box_lo"][:, :count], out["box_hi"][:, :count] = world.setups["box_lo"], world.setups["box_hi"]
    out["box_lo"][:, count], out["box_hi"][:, count] = lo - world.half, hi + world.half
    out["n_boxes"] = count + 1
    world.setups = out
    return world, q0, q1, np.array([row])


def test_thin_wall_between_two_poses_is_a_collision() -> None:
    world, q0, q1, rows = _walled_world(0.3)
    setup = world.setups[rows[0]]
    lo, hi = _far_others()
    # both poses are clear of the wall (a check of poses alone sees nothing) ...
    for q in (q0, q1):
        h = hook_of(K, world.params, setup, q)
        assert clearance(world.params, setup, lo, hi, *h) > 0.5
    # ... and the motion between them passes through it
    gaps0 = np.empty(3)
    gaps_of(K, world.params, setup, lo, hi, q0, gaps0)
    q_at, gaps = np.empty(7), gaps0.copy()
    event, checks = sweep(K, world.params, setup, lo, hi, q0, q1, *_ends(world, setup, q0, q1), gaps, q_at)
    assert event == COLLISION and gaps[0] == 0.0
    h = hook_of(K, world.params, setup, q_at)
    assert clearance(world.params, setup, lo, hi, *h) == 0.0
    # away from obstacles the checks are few (conservative advancement): the same motion with the wall moved
    # 30 m up takes a tenth of the checks that sampling every RESOLUTION_M of travel would
    world.setups["box_lo"][:, -1, 2] += 30.0
    world.setups["box_hi"][:, -1, 2] += 30.0
    free_event, free_checks = sweep(K, world.params, setup, lo, hi, q0, q1, *_ends(world, setup, q0, q1), gaps0.copy(),
                                    q_at)
    assert free_event == FREE and 10 * free_checks < point_speed(K, q0, q1) / RESOLUTION_M


def test_thin_wall_in_the_step_ends_the_episode_at_the_contact() -> None:
    world, q0, q1, rows = _walled_world(0.3)
    dyn = LiftDynamics(step_size=4.0)
    setup = world.setups[rows[0]]
    h0, h1 = (np.array(hook_of(K, world.params, setup, q)) for q in (q0, q1))
    scen = ScenarioSet(rows, h0[None], (h1 + np.array([0.0, 0.0, 0.0]))[None] + [[0.0, 0.0, 2.0]],
                       np.full((1, 2, 3), -1000.0), q0[None], np.array([-1]))
    batch = LiftBatch(world, dyn, 1)
    batch.load(np.arange(1), pack(world, scen))
    out = batch.step(((h1 - h0) / dyn.step_size)[None])  # the hook to h1: |move| < 4 m per axis
    assert out["collision"][0] == 1.0 and out["terminated"][0] == 1.0
    q = out["q"][0]
    assert np.all(np.abs(q - q0) <= world.velocity_limits * dyn.step_time)
    assert q0[0] < q[0] < q1[0]  # stopped at the wall, part of the way
