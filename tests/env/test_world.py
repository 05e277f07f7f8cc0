"""The container's clearance (the lidar) and the boom check, against coal on the real sites."""

from __future__ import annotations

import math

import numpy as np
import pytest

import robocrane
from robocrane.env.sites import builtin_site
from robocrane.env.world import (
    CONTACT_TOL,
    LiftWorld,
    boom_distance,
    boom_distances,
    clearance,
    clearances,
    slew_direction,
    tip_in_crane,
)
from robocrane.errors import InvalidInputError
from robocrane.kinematics.closed_form import unpack

coal = pytest.importorskip("coal")

def uncompiled(kernel):
    """The kernel's Python function (``kernel.py_func``; the function itself under ``NUMBA_DISABLE_JIT=1``)."""
    return getattr(kernel, "py_func", kernel)



def rec(records: np.ndarray) -> np.ndarray:
    """A record array as a recarray: how the kernels read fields as attributes when run uncompiled."""
    return records.view(np.recarray)


@pytest.fixture(scope="module")
def world3() -> LiftWorld:
    return LiftWorld(builtin_site(3), robocrane.copma510())


def coal_clearance(world: LiftWorld, k: int, others: np.ndarray, hook: np.ndarray) -> float:
    """Distance from the container under ``hook`` to every drawn site box, the carrier, the others and the ground."""
    site, size = world.site, world.size
    setup = site.setups[k]
    boxes = [((a + b) / 2, b - a) for a, b in zip(site.box_lo, site.box_hi, strict=True)]  # unmerged
    boxes += [((a + b) / 2, b - a) for a, b in zip(setup.carrier_lo, setup.carrier_hi, strict=True)]
    boxes += [(c, size) for c in others]
    boxes.append((np.array([0.0, 0.0, -50.0]), np.array([1e4, 1e4, 100.0])))  # the ground
    center = hook - [0.0, 0.0, size[2] / 2]
    req = coal.DistanceRequest()
    best = math.inf
    for c, s in boxes:
        d = coal.distance(coal.Box(*map(float, size)), coal.Transform3s(np.eye(3), center),
                          coal.Box(*map(float, s)), coal.Transform3s(np.eye(3), np.asarray(c, float)), req,
                          coal.DistanceResult())
        best = min(best, d)
    return max(best, 0.0)


def test_clearance_matches_coal(world3: LiftWorld, rng: np.random.Generator) -> None:
    site = world3.site
    n = 150
    k = rng.integers(len(site.setups), size=n)
    base = world3.setups["slew_axis"][k]
    hooks = np.column_stack([base + rng.uniform(-16, 16, (n, 2)), rng.uniform(2.0, 14.0, n)])
    others = np.stack([base + rng.uniform(-14, 14, (n, 2)) for _ in range(2)], axis=1)
    others = np.concatenate([others, np.full((n, 2, 1), world3.half[2])], axis=2)
    lo, hi = others - world3.size, others + world3.size  # grown by the carried container's half size
    got = clearances(world3.params, world3.setups, k, lo, hi, hooks, True, np.empty(n))
    ref = np.array([coal_clearance(world3, int(k[i]), others[i], hooks[i]) for i in range(n)])
    assert (ref == 0).sum() > 10 and (ref > 0).sum() > 50 and (ref < 6).sum() > 30  # contacts, clear, in range
    np.testing.assert_allclose(got, ref, atol=1e-7)
    py = uncompiled(clearances)(rec(world3.params), rec(world3.setups), k, lo, hi, hooks, True, np.empty(n))
    np.testing.assert_array_equal(got, py)  # the batched loop run uncompiled
    for i in range(n):  # the batched loop against the scalar kernel, compiled and not
        args = (world3.params, world3.setups[k[i]], lo[i], hi[i], *hooks[i])
        py_args = (rec(world3.params), rec(world3.setups)[k[i]], *args[2:])
        assert clearance(*args) == got[i] == uncompiled(clearance)(*py_args)


def booms(world: LiftWorld, k: np.ndarray, q: np.ndarray, hooks: np.ndarray) -> np.ndarray:
    """:func:`boom_distances` of rows ``(k, q, hooks)``."""
    return boom_distances(world.geometry, world.params, world.setups, np.asarray(k, dtype=np.int64), q, hooks,
                          np.empty(len(hooks)))


def test_boom_distances_match_coal(rng: np.random.Generator, coal_segment_box_distance) -> None:
    crane = robocrane.copma510()
    world = LiftWorld(builtin_site(1), crane, booms="all")
    inner = LiftWorld(builtin_site(1), crane, booms="inner")
    none = LiftWorld(builtin_site(1), crane, booms="none")
    n = 300
    k = np.zeros(n, dtype=np.int64)
    q = crane.random_configurations(n, rng)
    bx, by = world.setups["slew_axis"][0]
    hooks = np.column_stack([bx + rng.uniform(-9, 9, n), by + rng.uniform(-9, 9, n), rng.uniform(1.0, 10.0, n)])
    d_all, d_inner = booms(world, k, q, hooks), booms(inner, k, q, hooks)
    assert np.all(d_all <= d_inner)  # the outer boom only adds
    assert np.all(np.isinf(booms(none, k, q, hooks)))
    r = world.boom_half_width
    for i in range(n):
        pivot = np.array([bx, by, crane.l1])
        knuckle = inner_knuckle_site(world, q[i])
        tip = hooks[i] + [0.0, 0.0, world.rope_length]
        lo = hooks[i] - [*world.half[:2], world.size[2]] - r
        hi = hooks[i] + [*world.half[:2], 0.0] + r
        ref_inner = coal_segment_box_distance(pivot, knuckle, lo, hi)
        ref_all = min(ref_inner, coal_segment_box_distance(knuckle, tip, lo, hi))
        assert d_inner[i] == pytest.approx(ref_inner if ref_inner > CONTACT_TOL else 0.0, abs=1e-6)
        assert d_all[i] == pytest.approx(ref_all if ref_all > CONTACT_TOL else 0.0, abs=1e-6)
        args = (unpack(world.geometry), world.params, world.setups[0], q[i], *hooks[i])
        py_args = (args[0], rec(world.params), rec(world.setups)[0], *args[3:])
        assert boom_distance(*args) == d_all[i] == uncompiled(boom_distance)(*py_args)
    assert (d_inner == 0).sum() > 5 and (d_inner > 0).sum() > 50 and (d_all == 0).sum() > (d_inner == 0).sum()
    py = uncompiled(boom_distances)(rec(world.geometry), rec(world.params), rec(world.setups), k, q, hooks,
                                np.empty(n))
    np.testing.assert_array_equal(py, d_all)


def inner_knuckle_site(world: LiftWorld, q: np.ndarray) -> np.ndarray:
    """The knuckle by forward kinematics of frames 0-3 (Table 2), independent of the env's formula."""
    knuckle_crane = world.crane.chain.frames(q)[3][:3, 3]  # DH frame 3 sits at the end of the inner boom
    return world.site.setups[0].base.site_from_crane(knuckle_crane)


def test_world_rejects_bad_settings() -> None:
    site, crane = builtin_site(1), robocrane.copma510()
    with pytest.raises(InvalidInputError, match="rope_length must be a positive number"):
        LiftWorld(site, crane, rope_length=-1.0)
    with pytest.raises(InvalidInputError, match="booms must be one of"):
        LiftWorld(site, crane, booms="outer")
    with pytest.raises(InvalidInputError, match="must be below rope_length"):
        LiftWorld(site, crane, rope_length=0.2, boom_half_width=0.3)


def test_boom_distances_of_every_setup_match_coal(world3: LiftWorld, rng: np.random.Generator,
                                                  coal_segment_box_distance) -> None:
    """Every base heading (0, +-90, 180 deg), hooks near the booms; the knuckle by the DH chain."""
    site, crane = world3.site, world3.crane
    n = 240
    k = np.arange(n) % len(site.setups)
    q = crane.random_configurations(n, rng)
    knuckles = np.array([site.setups[int(k[i])].base.site_from_crane(crane.chain.frames(q[i])[3][:3, 3])
                         for i in range(n)])
    pivots = np.column_stack([world3.setups["slew_axis"][k], np.full(n, crane.l1)])
    # hooks around the knuckles and the pivots: many near misses and contacts of both booms
    near = np.where((np.arange(n) % 2 == 0)[:, None], knuckles, pivots)
    hooks = near + rng.uniform(-3.0, 3.0, (n, 3))
    got = booms(world3, k, q, hooks)
    r = world3.boom_half_width
    for i in range(n):
        box_lo = hooks[i] - [*world3.half[:2], world3.size[2]] - r
        box_hi = hooks[i] + [*world3.half[:2], 0.0] + r
        tip = hooks[i] + [0.0, 0.0, world3.rope_length]
        ref = min(coal_segment_box_distance(pivots[i], knuckles[i], box_lo, box_hi),
                  coal_segment_box_distance(knuckles[i], tip, box_lo, box_hi))
        assert got[i] == pytest.approx(ref if ref > CONTACT_TOL else 0.0, abs=1e-6)
    assert (got == 0).sum() > 30 and (got > 0.5).sum() > 30 and len(set(k[got == 0].tolist())) == len(site.setups)


def test_tips_in_crane_invert_the_base_pose(world3: LiftWorld, rng: np.random.Generator) -> None:
    n = 100
    k = np.arange(n) % len(world3.site.setups)
    hooks = rng.uniform(-20, 20, (n, 3))
    tips = world3.tips_in_crane(k, hooks)
    for i in range(n):
        back = world3.site.setups[int(k[i])].base.site_from_crane(tips[i])
        np.testing.assert_allclose(back, hooks[i] + [0.0, 0.0, world3.rope_length], atol=1e-12)
        args = (world3.setups[k[i]], world3.rope_length, *hooks[i])
        assert tip_in_crane(*args) == uncompiled(tip_in_crane)(rec(world3.setups)[k[i]], *args[1:])


@pytest.mark.parametrize("kernel", [slew_direction, uncompiled(slew_direction)])
def test_the_booms_direction_is_the_slew_plus_the_heading(world3, kernel):
    for setup in rec(world3.setups):
        for slew in np.linspace(-3.0, 3.0, 13):
            angle = float(slew) + float(setup.heading)
            ux, uy = kernel(setup, float(slew))
            assert abs(ux - math.cos(angle)) <= 1e-15 and abs(uy - math.sin(angle)) <= 1e-15
