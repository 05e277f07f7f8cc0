"""Scenarios: where the three containers lie, which one is lifted, and where it goes.

A scenario fixes the setup, the hook's start (over the lifted container, just lifted off), the hook's
target (over a target slot of the setup's zone) and the two containers left on the ground as obstacles.
:func:`sample_scenarios` draws candidates uniformly within the zones of a site (section 4.1: pick-up
position random in the pick-up zone, target random in a 3D box over the slot) and keeps those that
meet the site's rules; :mod:`robocrane.env.pool` then keeps only those the scripted planner solves.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robocrane._checks import holds_text
from robocrane.env.distances import FloatArray, box_distances
from robocrane.env.load_ik import moves, roomiest_many
from robocrane.env.world import MIN_START_DISTANCE, LiftWorld, clearances
from robocrane.errors import InvalidInputError

__all__ = ["Scenario", "ScenarioSet", "sample_scenarios"]


@dataclass(frozen=True)
class Scenario:
    """One lifting scenario in site coordinates.

    Attributes:
        setup: Setup id.
        start: Hook position at the start [m]: over the lifted container's top centre.
        target: Hook position to reach [m].
        others: Centres of the two containers left on the ground, ``((x, y, z), (x, y, z))`` [m].
        variant: Index of the scripted planner's path that solves it (-1: not checked).
    """

    setup: int
    start: tuple[float, float, float]
    target: tuple[float, float, float]
    others: tuple[tuple[float, float, float], ...]
    variant: int = -1


@dataclass(frozen=True, eq=False)
class ScenarioSet:
    """Many scenarios as arrays (row ``i`` is one scenario).

    Attributes:
        setup_row: Row of the setup in the world's per-setup arrays, ``(K,)``.
        start: Hook starts ``(K, 3)`` [m].
        target: Hook targets ``(K, 3)`` [m].
        others: Centres of the other two containers ``(K, 2, 3)`` [m].
        q_start: Joint configuration at the start (IK from the crane's home), ``(K, 7)``.
        variant: Planner path that solves each scenario, ``(K,)`` (-1: not checked).
    """

    setup_row: np.ndarray
    start: FloatArray
    target: FloatArray
    others: FloatArray
    q_start: FloatArray
    variant: np.ndarray

    def __len__(self) -> int:
        return len(self.setup_row)

    def take(self, rows: np.ndarray) -> ScenarioSet:
        """The scenarios at ``rows``."""
        return ScenarioSet(self.setup_row[rows], self.start[rows], self.target[rows], self.others[rows],
                           self.q_start[rows], self.variant[rows])

    def scenario(self, i: int, world: LiftWorld) -> Scenario:
        """Scenario ``i`` as a :class:`Scenario`."""
        others = tuple(_triple(c) for c in self.others[i])
        return Scenario(setup=world.setup_ids[int(self.setup_row[i])], start=_triple(self.start[i]),
                        target=_triple(self.target[i]), others=others, variant=int(self.variant[i]))

    @staticmethod
    def concatenate(parts: list[ScenarioSet]) -> ScenarioSet:
        """One set from several."""
        return ScenarioSet(*(np.concatenate([getattr(p, f) for p in parts]) for f in
                             ("setup_row", "start", "target", "others", "q_start", "variant")))


def from_scenario(world: LiftWorld, scenario: Scenario) -> ScenarioSet:
    """A one-row :class:`ScenarioSet` for ``scenario``, with its start configuration from the IK.

    Raises:
        InvalidInputError: If a field is malformed, the start or the target lies outside the workspace, or the
            crane cannot reach the start.
    """
    if not isinstance(scenario, Scenario):
        raise InvalidInputError(f"options['scenario'] must be an int (pool index) or a Scenario, got {scenario!r}")
    if isinstance(scenario.setup, bool) or not isinstance(scenario.setup, (int, np.integer)):
        raise InvalidInputError(f"scenario.setup must be a setup id (an int), got {scenario.setup!r}")
    if (isinstance(scenario.variant, bool) or not isinstance(scenario.variant, (int, np.integer))
            or scenario.variant < -1):
        raise InvalidInputError(f"scenario.variant must be -1 (not checked) or a planner path index >= 0, "
                                f"got {scenario.variant!r}")
    k = world.setup_index(int(scenario.setup))
    start = _point(scenario.start, "scenario.start")
    target = _point(scenario.target, "scenario.target")
    if not isinstance(scenario.others, (list, tuple, np.ndarray)):
        raise InvalidInputError(f"scenario.others must hold the 2 other containers' centres ((x, y, z), (x, y, z)) "
                                f"[m], got {scenario.others!r}")
    others = np.array([_point(c, "scenario.others") for c in scenario.others]).reshape(-1, 3)
    if others.shape != (2, 3):
        raise InvalidInputError(f"scenario.others must hold the 2 other containers, got {len(others)}")
    for point, what in ((start, "scenario.start"), (target, "scenario.target")):
        if not world.in_workspace(point):
            raise InvalidInputError(f"{what} {point.tolist()} m lies outside the site's workspace, "
                                    f"from {world.site.workspace_lo.tolist()} to {world.site.workspace_hi.tolist()} m")
    q, ok, _ = roomiest_poses(world, np.array([k]), start[None])
    if not bool(ok[0]):
        raise InvalidInputError(f"the crane at setup {scenario.setup} cannot reach the start hook position "
                                f"{start.tolist()} m")
    return ScenarioSet(np.array([k]), start[None], target[None], others[None], q, np.array([scenario.variant]))


def sample_scenarios(world: LiftWorld, rng: np.random.Generator, n: int, tries: int = 8) -> ScenarioSet:
    """Draw ``n`` candidate scenarios and keep those that meet the site's rules (most of them).

    The rules: all three containers inside the pick-up zone; the clearance from the lifted one (the one
    nearest to the crane's slew axis) to each other container and to the nearest static obstacle within
    the site's ``obstacle_distance`` range, and the other two clear of everything by the range's low end;
    the target inside the workspace, its container at least ``min_target_clearance`` from everything; the
    start and the target reachable, the booms at least ``world.boom_margin`` from the load at the start, and
    both within the load chart's radius for the load (``world.max_radius``). The crane starts in the
    configuration of the start whose booms are farthest from the load (:func:`roomiest_poses`).
    The containers and the target are each drawn up to ``tries`` times (rejection sampling: the first
    draw that meets the rules is kept, so the result is uniform over the allowed set).
    """
    site = world.site
    case_rows = np.array([world.setup_index(i) for i in site.case_setups])
    k = case_rows[rng.integers(len(case_rows), size=n)]
    centers, ok = _place_containers(world, rng, k, tries)
    others = centers[:, 1:]
    start = centers[:, 0] + np.array([0.0, 0.0, world.half[2] + site.start_clearance])
    target, ok_target = _place_targets(world, rng, k, others, tries)
    ok &= ok_target
    target = np.where(ok[:, None], target, start)  # keep the arrays finite
    ok &= world.in_workspace(start) & world.in_workspace(target)
    ok &= np.linalg.norm(target - start, axis=1) >= 2.0 * MIN_START_DISTANCE
    q_start, ok_start, boom_start = roomiest_poses(world, k, start)
    _, ok_end, _ = move_from_home(world, k, target)
    ok &= ok_start & ok_end
    ok &= boom_start >= world.boom_margin
    axis = world.setups["slew_axis"][k]
    for hook in (start, target):  # the load chart's radius for the load (DR6 beyond)
        ok &= np.hypot(hook[:, 0] - axis[:, 0], hook[:, 1] - axis[:, 1]) <= world.max_radius
    rows = np.flatnonzero(ok)
    return ScenarioSet(k[rows], start[rows], target[rows], others[rows], q_start[rows], np.full(len(rows), -1))


def roomiest_poses(world: LiftWorld, k: np.ndarray, hook: FloatArray) -> tuple[FloatArray, np.ndarray, FloatArray]:
    """The configurations of hooks ``(n, 3)`` whose booms are farthest from the load
    (:func:`robocrane.env.load_ik.roomiest_many`): ``(q (n, 7), ok (n,), boom distance (n,) [m])``."""
    n = len(hook)
    q, ok, dist = np.empty((n, 7)), np.empty(n, dtype=np.bool_), np.empty(n)
    roomiest_many(world.geometry, world.params, world.setups, np.ascontiguousarray(k, dtype=np.int64),
                  np.ascontiguousarray(hook, dtype=np.float64), q, ok, dist)
    return q, ok, dist


def move_from_home(world: LiftWorld, k: np.ndarray, hook: FloatArray) -> tuple[FloatArray, np.ndarray, FloatArray]:
    """The load-aware IK (:func:`robocrane.env.load_ik.moves`) of hooks ``(n, 3)`` from the crane's home, with no
    bound on the joints' change."""
    n = len(hook)
    home = np.broadcast_to(np.asarray(world.crane.home, dtype=np.float64), (n, 7)).copy()
    q, ok, dist = np.empty((n, 7)), np.empty(n, dtype=np.bool_), np.empty(n)
    moves(world.geometry, world.params, world.setups, np.ascontiguousarray(k, dtype=np.int64),
          np.ascontiguousarray(hook, dtype=np.float64), home, np.full(7, np.inf), q, ok, dist)
    return q, ok, dist


def box_distance(centers: FloatArray, half: FloatArray, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """Distances [m] between boxes ``(centers, half)`` and ``[lo, hi]``, broadcast over the leading axes (last: 3)."""
    c, lo_b, hi_b = np.broadcast_arrays(centers, lo, hi)
    rows = [np.ascontiguousarray(a, dtype=np.float64).reshape(-1, 3) for a in (c, lo_b, hi_b)]
    out: FloatArray = box_distances(rows[0], np.ascontiguousarray(half, dtype=np.float64), rows[1], rows[2],
                                    np.empty(len(rows[0])))
    return out.reshape(c.shape[:-1])


def _clearances(world: LiftWorld, k: np.ndarray, others: FloatArray, hook: FloatArray, ground: bool) -> FloatArray:
    """:func:`robocrane.env.world.clearances` of containers under hooks ``(n, 3)``, others' centres ``(n, m, 3)``."""
    n = len(hook)
    lo = np.ascontiguousarray(others - world.size, dtype=np.float64)
    hi = np.ascontiguousarray(others + world.size, dtype=np.float64)
    out: FloatArray = clearances(world.params, world.setups, np.ascontiguousarray(k, dtype=np.int64), lo, hi,
                                 np.ascontiguousarray(hook, dtype=np.float64), ground, np.empty(n))
    return out


def _first_true(ok: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index of the first True along axis 1 and whether there is one."""
    return np.argmax(ok, axis=1), np.asarray(ok.any(axis=1))


def _place_containers(world: LiftWorld, rng: np.random.Generator, k: np.ndarray,
                      tries: int) -> tuple[FloatArray, np.ndarray]:
    """Three container centres per scenario, lifted one first, ``(n, 3, 3)``, and whether the rules hold."""
    site = world.site
    n, half = len(k), world.half
    p_lo = np.array([s.pickup_lo for s in site.setups])[k] + half[:2]
    p_hi = np.array([s.pickup_hi for s in site.setups])[k] - half[:2]
    cand = np.empty((n, tries, 3, 3))
    cand[..., :2] = p_lo[:, None, None, :] + rng.random((n, tries, 3, 2)) * (p_hi - p_lo)[:, None, None, :]
    cand[..., 2] = half[2]
    base = world.setups["slew_axis"][k][:, None, None, :]
    radial = np.hypot(*np.moveaxis(cand[..., :2] - base, -1, 0))
    order = np.argsort(radial, axis=2, kind="stable")
    cand = np.take_along_axis(cand, order[..., None], axis=2)
    lifted, others = cand[:, :, 0], cand[:, :, 1:]
    d_lo, d_hi = site.obstacle_distance
    pair = box_distance(lifted[:, :, None], half, others - half, others + half)
    ok = np.all((pair >= d_lo) & (pair <= d_hi), axis=2)
    ok &= box_distance(others[:, :, 0], half, others[:, :, 1] - half, others[:, :, 1] + half) >= d_lo
    flat = cand.reshape(n, tries * 3, 3) + np.array([0.0, 0.0, half[2]])  # hook over each container
    none = np.zeros((n, 0, 3))
    static = np.stack([_clearances(world, k, none, flat[:, j], False)
                       for j in range(tries * 3)], axis=1).reshape(n, tries, 3)
    ok &= (static[:, :, 0] <= d_hi) & np.all(static >= d_lo, axis=2)
    ok &= np.all(p_hi >= p_lo, axis=1)[:, None]
    pick, found = _first_true(ok)
    return cand[np.arange(n), pick], found


def _place_targets(world: LiftWorld, rng: np.random.Generator, k: np.ndarray, others: FloatArray,
                   tries: int) -> tuple[FloatArray, np.ndarray]:
    """A hook target per scenario over a random slot of its setup, ``(n, 3)``, and whether the rules hold."""
    site = world.site
    n, size = len(k), world.size
    slots_per = [s.slots for s in site.setups]
    count = np.array([len(s) for s in slots_per])[k]
    width = max(len(s) for s in slots_per)
    table = np.zeros((len(slots_per), max(width, 1), 3))
    for row, slots in enumerate(slots_per):
        table[row, :len(slots)] = slots
    pick = np.floor(rng.random((n, tries)) * np.maximum(count, 1)[:, None]).astype(np.intp)
    cand = table[k[:, None], pick]
    cand[..., :2] += site.target_jitter * (2.0 * rng.random((n, tries, 2)) - 1.0)
    c_lo, c_hi = site.target_clearance
    cand[..., 2] += c_lo + rng.random((n, tries)) * (c_hi - c_lo) + size[2]
    clear = np.stack([_clearances(world, k, others, cand[:, j], True) for j in range(tries)], axis=1)
    ok = (clear >= site.min_target_clearance) & (count > 0)[:, None]
    first, found = _first_true(ok)
    return cand[np.arange(n), first], found


def _point(value: object, what: str) -> FloatArray:
    if holds_text(value):
        raise InvalidInputError(f"{what} must be 3 numbers (x, y, z) [m], not text, got {value!r}")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"{what} must be 3 numbers (x, y, z) [m], got {value!r}") from exc
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InvalidInputError(f"{what} must be 3 finite numbers (x, y, z) [m], got {value!r}")
    return arr


def _triple(row: FloatArray) -> tuple[float, float, float]:
    x, y, z = (float(v) for v in row)
    return x, y, z
