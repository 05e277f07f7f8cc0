"""Pools of solvable scenarios, built once per (site, crane, load, step settings) and shared by every environment.

A reset draws one index into the pool, so resets cost nothing. The pool is drawn with its own fixed
seed (the same pool in every process), and every scenario in it was solved by the scripted planner
through the real step: unsolvable scenarios are never generated.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from robocrane._checks import check_count
from robocrane.env.planner import solve_variant
from robocrane.env.scenarios import ScenarioSet, sample_scenarios
from robocrane.env.step import LiftDynamics
from robocrane.env.world import LiftWorld
from robocrane.errors import InvalidInputError, RobocraneError

__all__ = ["PoolStats", "pool_index", "scenario_pool"]

_CACHE: dict[str, tuple[ScenarioSet, PoolStats]] = {}


@dataclass(frozen=True)
class PoolStats:
    """How a pool was made.

    Attributes:
        drawn: Candidates drawn.
        valid: Candidates meeting the site's rules (:func:`~robocrane.env.scenarios.sample_scenarios`).
        solved: Valid candidates the planner solved (the pool holds the first ``size`` of them).
        variants: How many pool scenarios each planner variant solved.
    """

    drawn: int
    valid: int
    solved: int
    variants: tuple[int, ...]


def scenario_pool(world: LiftWorld, dynamics: LiftDynamics, size: int = 2048,
                  seed: int = 0) -> tuple[ScenarioSet, PoolStats]:
    """The pool of ``size`` solvable scenarios for this world and step (cached in the process).

    Raises:
        InvalidInputError: If ``size`` is not a positive integer or ``seed`` not a non-negative one.
        RobocraneError: If the site yields almost no solvable scenario (a broken site file).
    """
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)) or size < 1:
        raise InvalidInputError(f"pool_size must be a positive integer, got {size!r}")
    seed = check_count(seed, "pool_seed")
    key = _fingerprint(world, dynamics, int(size), seed)
    if key not in _CACHE:
        _CACHE[key] = _build(world, dynamics, int(size), int(seed))
    return _CACHE[key]


def pool_index(u: np.ndarray | float, size: int) -> np.ndarray:
    """The pool rows for uniform draws ``u`` in [0, 1) (one ``np_random.random()`` per reset)."""
    return np.minimum((np.asarray(u) * size).astype(np.intp), size - 1)


def _build(world: LiftWorld, dynamics: LiftDynamics, size: int, seed: int) -> tuple[ScenarioSet, PoolStats]:
    rng = np.random.default_rng([seed, 20240521])
    parts: list[ScenarioSet] = []
    drawn = valid = solved = 0
    batch = max(256, size)
    while solved < size:
        if drawn >= 50 * size + 10_000:
            raise RobocraneError(f"site {world.site.name!r}: only {solved} of {drawn} drawn scenarios are solvable "
                                 f"by the scripted planner; check the site's zones, slots and reach")
        cand = sample_scenarios(world, rng, batch)
        drawn += batch
        valid += len(cand)
        found = solve_variant(world, dynamics, cand)
        keep = np.flatnonzero(found >= 0)
        good = cand.take(keep)
        parts.append(ScenarioSet(good.setup_row, good.start, good.target, good.others, good.q_start, found[keep]))
        solved += len(keep)
    pool = ScenarioSet.concatenate(parts).take(np.arange(size))
    counts = tuple(int(np.sum(pool.variant == v)) for v in range(int(pool.variant.max()) + 1))
    return pool, PoolStats(drawn=drawn, valid=valid, solved=solved, variants=counts)


def _fingerprint(world: LiftWorld, dynamics: LiftDynamics, size: int, seed: int) -> str:
    h = hashlib.sha256()
    site, crane = world.site, world.crane
    for arr in (site.box_lo, site.box_hi, site.container_size, site.workspace_lo, site.workspace_hi,
                crane.limits.lower, crane.limits.upper, np.asarray(crane.home), world.velocity_limits):
        h.update(np.ascontiguousarray(arr, dtype=np.float64).tobytes())
    for s in site.setups:
        h.update(repr((s.id, s.base, s.carrier_lo.tolist(), s.carrier_hi.tolist(), s.pickup_lo.tolist(),
                       s.pickup_hi.tolist(), s.slots.tolist())).encode())
    h.update(repr((site.name, site.case_setups, site.start_clearance, site.target_clearance, site.target_jitter,
                   site.min_target_clearance, site.obstacle_distance, crane.l1, crane.l3, world.rope_length,
                   world.boom_half_width, world.booms, world.clear_booms, world.max_radius, dynamics.step_size,
                   dynamics.step_time, dynamics.max_steps,
                   dynamics.goal_tolerance,
                   size, seed, crane.spec.outer_boom_window)).encode())
    return h.hexdigest()
