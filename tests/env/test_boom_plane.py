"""Stage 2 of the load-aware IK in the booms' plane: the candidate order, feasibility and the contact classes."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import robocrane
from robocrane.env.boom_plane import CONTACT_MARGIN_M, BoomPlane, boom_plane, candidate_orders
from robocrane.env.sites import builtin_site
from robocrane.env.world import CONTACT_TOL, LiftWorld
from robocrane.kinematics import closed_form, planar
from robocrane.kinematics.crane import Crane


def _slew(g: np.ndarray, alpha: np.ndarray, t1_0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The closed form's slew kernel on arrays: values and whether each lies in the window."""
    k = closed_form.unpack(g)
    out = np.array([closed_form.slew(k, a, t) for a, t in zip(alpha.tolist(), t1_0.tolist(), strict=True)])
    return out, ~np.isnan(out)


def _telescope(g: np.ndarray, ext: np.ndarray) -> np.ndarray:
    """The closed form's sequential telescoping of each total extension: ``(n, 4)``."""
    q = np.zeros((len(ext), 7))
    k = closed_form.unpack(g)
    for row, value in zip(q, ext.tolist(), strict=True):
        closed_form.telescope(k, value, closed_form.SEQUENTIAL, row)
    return q[:, 3:]


@pytest.fixture(scope="module")
def world() -> LiftWorld:
    return LiftWorld(builtin_site(1), robocrane.copma510())


def _narrow_slew() -> Crane:
    """copma510 with a slew window of +-115 deg: some over-the-top slews are out of it."""
    spec = robocrane.copma510().spec
    lo, hi = spec.lower.copy(), spec.upper.copy()
    lo[0], hi[0] = -2.0, 2.0
    return Crane(dataclasses.replace(spec, lower=lo, upper=hi))


def _rows(world: LiftWorld, rng: np.random.Generator, m: int) -> tuple[np.ndarray, ...]:
    """Setup rows, slews, tips in the slew plane (p_r, p_z) and their hooks [m, site]."""
    k = rng.integers(0, len(world.setup_ids), m)
    t1 = rng.uniform(world.kin.constants.t1_lo, world.kin.constants.t1_hi, m)
    p_r = rng.uniform(-14.0, 14.0, m)
    z_tip = rng.uniform(4.0, 16.0, m)
    heading = np.array([s.base.heading for s in world.site.setups])[k]
    angle = heading + t1
    hook = np.column_stack([world.base_xy[k, 0] + p_r * np.cos(angle), world.base_xy[k, 1] + p_r * np.sin(angle),
                            z_tip - world.rope_length])
    return k, t1, p_r, z_tip - world.kin.l1, hook


def test_orders_sort_by_distance_ties_lower_first() -> None:
    grid = tuple(float(i) for i in range(7))  # integers: midpoints and distances are exact
    breaks, orders = candidate_orders(grid)
    assert len(orders) == 2 * len(grid) - 2
    for x in np.arange(-1.0, 7.01, 0.25):
        want = sorted(range(len(grid)), key=lambda i: (abs(grid[i] - x), i))
        assert orders[int(np.searchsorted(breaks, x, side="left"))] == tuple(want), x
    assert candidate_orders((0.3,)) == ((), ((0,),))


def test_orders_match_a_stable_sort_on_the_world_grid(world: LiftWorld, rng: np.random.Generator) -> None:
    grid = np.asarray(world.luff_grid)
    plane = boom_plane(world)
    for x in rng.uniform(grid[0], grid[-1], 2000):
        want = np.argsort(np.abs(grid - x), kind="stable")
        cell = int(np.searchsorted(plane.breaks_arr, x, side="left"))
        np.testing.assert_array_equal(plane.col_order_arr[cell, :len(grid)], want)
        np.testing.assert_array_equal(plane.col_order_arr[cell, len(grid):], want + len(grid))
        assert np.array_equal(plane.col_order_arr[cell][plane.rank[cell]], np.arange(2 * len(grid)))


@pytest.mark.parametrize(("crane", "slew_full"), [(robocrane.copma510(), True),
                                                  (robocrane.copma510().with_outer_boom_window(0.1, 2.6), True),
                                                  (_narrow_slew(), False)],
                         ids=["copma510", "outer-window", "narrow-slew"])
def test_feasibility_is_planar_feasible(crane: Crane, slew_full: bool, rng: np.random.Generator) -> None:
    world = LiftWorld(builtin_site(1), crane)
    plane = boom_plane(world)
    k_ik = world.kin.constants
    k, t1, p_r, p_z, _ = _rows(world, rng, 400)
    t1_0 = rng.uniform(k_ik.t1_lo, k_ik.t1_hi, len(t1))
    _, other_ok = _slew(crane.geometry, t1 + math.pi, t1_0)
    assert plane.slew_full == slew_full
    feas, _ = plane.classify(k, t1, p_r, p_z, None if plane.slew_full else other_ok)
    luffs = np.tile(np.asarray(world.luff_grid), 2)
    radius = p_r[:, None] * plane.sign
    want = planar.feasible(k_ik.lim, radius, p_z[:, None], np.broadcast_to(luffs, radius.shape))
    assert 0.1 < want.mean() < 0.9
    want[:, plane.n_grid:] &= other_ok[:, None]
    np.testing.assert_array_equal(feas, want)
    if not plane.slew_full:
        assert not other_ok.all()


def _candidate_distances(world: LiftWorld, plane: BoomPlane, k: np.ndarray, t1: np.ndarray, p_r: np.ndarray,
                         p_z: np.ndarray, hook: np.ndarray, feas: np.ndarray) -> tuple[np.ndarray, ...]:
    """The exact boom distances of every feasible candidate, configurations by planar.complete and telescope."""
    k_ik = world.kin.constants
    r, c = np.nonzero(feas)
    side = c >= plane.n_grid
    slew, _ = _slew(world.crane.geometry, t1[r] + math.pi * side, t1[r])
    luff = np.tile(np.asarray(world.luff_grid), 2)[c]
    t2, t3, ext = planar.complete(k_ik.lim, np.where(side, -p_r[r], p_r[r]), p_z[r], luff)
    q = np.column_stack([slew, t2, t3, _telescope(world.crane.geometry, ext)])
    tips = np.column_stack([p_r[r] * np.cos(t1[r]), p_r[r] * np.sin(t1[r]), p_z[r] + world.kin.l1])
    np.testing.assert_allclose(world.crane.position(q), tips, atol=1e-9)
    return r, c, world.boom_distance_batch(k[r], q, hook[r])


@pytest.mark.parametrize("booms", ["all", "inner"])
@pytest.mark.parametrize("margin", [CONTACT_MARGIN_M, 0.05])
def test_contact_classes_bound_the_exact_distance(booms: str, margin: float, rng: np.random.Generator) -> None:
    world = LiftWorld(builtin_site(1), robocrane.copma510(), booms=booms)
    plane = boom_plane(world, margin)
    k, t1, p_r, p_z, hook = _rows(world, rng, 600)
    feas, hit = plane.classify(k, t1, p_r, p_z, None)
    r, c, dist = _candidate_distances(world, plane, k, t1, p_r, p_z, hook, feas)
    maybe, sure = hit[0][r, c], hit[1][r, c]
    assert np.all(dist[sure] == 0.0)  # meets the shrunk box: contact
    assert np.all(dist[~maybe] > margin * (1 - 1e-9))  # misses the grown box: farther than the margin
    band = maybe & ~sure
    assert np.all(dist[band] <= math.sqrt(3.0) * margin + 1e-12)
    assert sure.sum() > 300 and (~maybe).sum() > 3000
    if margin > 0.01:
        assert band.sum() > 100 and (dist[band] > 0).any() and (dist[band] == 0).any()
    else:
        assert not band.any()
    assert CONTACT_MARGIN_M > 100 * CONTACT_TOL


def test_the_margin_is_capped(world: LiftWorld) -> None:
    plane = BoomPlane(world, margin=10.0)
    assert plane.margins[0] == pytest.approx(0.25 * world.boom_half_width)
    assert boom_plane(world) is boom_plane(world)
