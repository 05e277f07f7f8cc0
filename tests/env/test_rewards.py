"""Table 3: each reward term fires in a constructed situation, with the value computed by hand."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from robocrane.env import CraneLiftEnv, RewardParams, Scenario, make_vec
from robocrane.env.rewards import AROUND_RADIUS_M, INSIDE_COST, around_distance, step_reward
from robocrane.env.scenarios import from_scenario
from robocrane.env.step import LiftBatch, LiftDynamics, pack
from robocrane.env.world import LiftWorld
from robocrane.errors import InvalidInputError

OTHERS = ((12.0, -19.0, 1.5), (0.0, -19.0, 1.5))
TARGET = (3.0, 1.25, 9.5)
P = RewardParams()

def uncompiled(kernel):
    """The kernel's Python function (``kernel.py_func``; the function itself under ``NUMBA_DISABLE_JIT=1``)."""
    return getattr(kernel, "py_func", kernel)



@pytest.fixture(scope="module")
def env() -> CraneLiftEnv:
    return CraneLiftEnv(case=1)


def dist(a, b) -> float:
    return math.dist(a, b)


def test_defaults_follow_table3_signs_and_never_pay_for_waiting() -> None:
    assert P.p1 > 0 and P.p2 > 0 and P.p3 < 0 and P.p4 > 0 and P.p5 < 0 and P.p6 < 0 and P.p7 < 0
    assert P.p1 <= abs(P.p3)  # CR1 + CR3 <= 0: loitering never pays
    assert P.cr2 == "progress"


def test_continuous_terms_cr1_cr2_cr3(env: CraneLiftEnv) -> None:
    start = (4.0, -14.0, 5.0)
    env.reset(options={"scenario": Scenario(1, start, TARGET, OTHERS)})
    _, reward, terminated, truncated, _ = env.step(np.array([0.0, 1.0, 0.5]))
    hook = (4.0, -13.0, 5.5)
    d0, d = dist(start, TARGET), dist(hook, TARGET)
    assert not terminated and not truncated
    assert reward == pytest.approx(0.1 * math.exp(-d / 10.0) + 0.1 * (d0 - d) - 0.1, abs=1e-12)


def test_cr2_cosine_reading(env: CraneLiftEnv) -> None:
    cosine_env = CraneLiftEnv(case=1, rewards=RewardParams(cr2="cosine"))
    start = np.array([4.0, -14.0, 5.0])
    cosine_env.reset(options={"scenario": Scenario(1, tuple(start), TARGET, OTHERS)})
    _, reward, *_ = cosine_env.step(np.array([1.0, 0.0, 0.0]))
    hook = start + [1.0, 0.0, 0.0]
    target = np.array(TARGET)
    v_cdm = (target - hook) / np.linalg.norm(target - hook)
    v_tdm = (target - start) / np.linalg.norm(target - start)
    d = np.linalg.norm(target - hook)
    assert reward == pytest.approx(0.1 * math.exp(-d / 10.0) + 0.1 * float(v_cdm @ v_tdm) - 0.1, abs=1e-12)


def test_dr4_reaching_the_target(env: CraneLiftEnv) -> None:
    target = (4.0, -14.0, 8.0)
    start = (4.0, -14.0, 6.8)
    env.reset(options={"scenario": Scenario(1, start, target, OTHERS)})
    _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0, 1.0]))
    assert terminated and not truncated and info["is_success"]
    assert reward == pytest.approx(0.1 * math.exp(-0.02) + 0.1 * (1.2 - 0.2) - 0.1 + 10.0, abs=1e-12)


def test_dr5_collision_with_the_ground(env: CraneLiftEnv) -> None:
    start = (4.0, -14.0, 4.0)  # container bottom 1 m above the ground
    env.reset(options={"scenario": Scenario(1, start, TARGET, OTHERS)})
    _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0, -1.0]))
    d0, d = dist(start, TARGET), dist((4.0, -14.0, 3.0), TARGET)
    assert terminated and not truncated and info["collision"] and not info["is_success"]
    assert info["clearance"] == 0.0
    assert reward == pytest.approx(0.1 * math.exp(-d / 10.0) + 0.1 * (d0 - d) - 0.1 - 10.0, abs=1e-12)


def test_dr5_collision_with_another_container(env: CraneLiftEnv) -> None:
    start = (0.0, -15.8, 5.0)  # beside the container at (0, -19): 0.7 m off in y, overlapping in z
    env.reset(options={"scenario": Scenario(1, start, TARGET, OTHERS)})
    _, _, terminated, _, info = env.step(np.array([0.0, -1.0, -1.0]))
    assert terminated and info["collision"] and info["clearance"] == 0.0


def test_dr6_move_the_crane_cannot_make(env: CraneLiftEnv) -> None:
    crane, base = env.world.crane, env.world.site.setup(1).base
    # walk south from the crane at a fixed height until the next metre leaves the exact workspace
    z_tip = 8.0
    y = -6.0
    while bool(crane.reachable(base.crane_from_site([6.0, y - 1.0, z_tip]))):
        y -= 1.0
    start = (6.0, y, z_tip - env.world.rope_length)
    env.reset(options={"scenario": Scenario(1, start, TARGET, OTHERS)})
    _, reward, terminated, truncated, info = env.step(np.array([0.0, -1.0, 0.0]))
    assert terminated and not truncated and info["out_of_workspace"] and not info["collision"]
    assert env.hook == start  # the crane refused the move
    d = dist(start, TARGET)
    assert reward == pytest.approx(0.1 * math.exp(-d / 10.0) + 0.0 - 0.1 - 10.0, abs=1e-12)


def one_step(world: LiftWorld, dynamics: LiftDynamics, scenario: Scenario, action: list[float]) -> np.ndarray:
    """The outcome record of one step of the step kernel (one environment) from ``scenario``."""
    batch = LiftBatch(world, dynamics, 1)
    batch.load(np.arange(1), pack(world, from_scenario(world, scenario)))
    return batch.step(np.array([action], dtype=np.float64)).view(np.recarray)[0]


def test_dr6_leaving_the_site(env: CraneLiftEnv) -> None:
    site = dataclasses.replace(env.world.site, workspace_hi=np.array([61.0, 40.0, 5.4]))  # a lower ceiling
    world = LiftWorld(site, env.world.crane)
    out = one_step(world, env.dynamics, Scenario(1, (4.0, -14.0, 5.0), (3.0, 1.25, 5.0), OTHERS), [0.0, 0.0, 0.5])
    assert out.terminated and out.exit and not out.collision


def test_dr7_step_limit_truncates(env: CraneLiftEnv) -> None:
    dynamics = dataclasses.replace(env.dynamics, max_steps=1)  # (a pool needs longer episodes)
    start = (4.0, -14.0, 5.0)
    out = one_step(env.world, dynamics, Scenario(1, start, TARGET, OTHERS), [0.0, 0.0, 0.5])
    d0, d = dist(start, TARGET), dist((4.0, -14.0, 5.5), TARGET)
    assert out.truncated and not out.terminated
    assert out.reward == pytest.approx(0.1 * math.exp(-d / 10.0) + 0.1 * (d0 - d) - 0.1 - 5.0, abs=1e-12)


def test_reward_kernel_equals_the_uncompiled_function(rng: np.random.Generator) -> None:
    n = 64
    d_prev, d, cosine = rng.uniform(0, 30, n), rng.uniform(0, 30, n), rng.uniform(-1, 1, n)
    outcome = rng.choice(5, n)  # none, success, collision, exit, truncated: one per row, as in the step
    flags = np.array([outcome == i for i in range(1, 5)])
    for params in (P, RewardParams(cr2="cosine", p1=0.05, p4=3.0)):
        record = LiftDynamics(rewards=params).record
        dyn = record[0]
        for i in range(n):
            args = (dyn, d_prev[i], d[i], cosine[i], *flags[:, i].tolist())
            py_args = (record.view(np.recarray)[0], *args[1:])  # uncompiled: attribute access through a recarray
            assert step_reward(*args) == pytest.approx(uncompiled(step_reward)(*py_args), abs=1e-15)
        end = np.select(flags, [params.p4, params.p5, params.p6, params.p7], 0.0)
        cr2 = params.p2 * (cosine if params.cr2 == "cosine" else d_prev - d)
        by_hand = params.p1 * np.exp(-d / 10.0) + cr2 + params.p3 + end
        got = [step_reward(dyn, d_prev[i], d[i], cosine[i], *flags[:, i].tolist()) for i in range(n)]
        np.testing.assert_allclose(got, by_hand, rtol=0, atol=1e-12)


def test_the_step_ends_an_episode_for_one_reason_at_most() -> None:
    # the end flags exclude each other: each row gets one of p4..p7 at most
    envs = make_vec(3, 64, seed=3, max_steps=20, pool_size=256)
    envs.reset()
    counts = np.zeros(4, dtype=int)
    for action in np.random.default_rng(3).uniform(-1, 1, (150, 64, 3)):
        _, _, _, truncated, info = envs.step(action)
        flags = np.array([info["is_success"], info["collision"], info["out_of_workspace"], truncated])
        assert flags.sum(axis=0).max() <= 1
        counts += flags.sum(axis=1)
    assert (counts[1:] > 0).all()  # collisions, exits and truncations all happened


def test_progress_cannot_be_farmed_by_crossing_the_target() -> None:
    # hovering across the target: the progress reading sums to the net approach, the cosine one grows
    d = [1.0, 0.5, 0.5, 0.5, 0.5]  # 0.5 m before, then 0.5 m beyond, before, beyond...
    dyn = LiftDynamics().record[0]
    progress = sum(step_reward(dyn, a, b, 1.0, False, False, False, False) - (0.1 * math.exp(-b / 10) - 0.1)
                   for a, b in zip(d, d[1:], strict=False))
    assert progress == pytest.approx(0.1 * (d[0] - d[-1]))


def test_reward_params_are_validated() -> None:
    with pytest.raises(InvalidInputError, match="p3 must be negative"):
        RewardParams(p3=0.1)
    with pytest.raises(InvalidInputError, match="p4 must be positive"):
        RewardParams(p4=-1.0)
    with pytest.raises(InvalidInputError, match="cr2 must be"):
        RewardParams(cr2="literal")
    with pytest.raises(InvalidInputError, match="finite number"):
        RewardParams(p1=float("nan"))


# -- RewardParams' checks (mutation run survivors, docs/testing.md) --------------------------------------------
@pytest.mark.parametrize("name", ["p1", "p2", "p3", "p4", "p5", "p6", "p7"])
def test_reward_magnitudes_of_zero_and_non_numbers_are_refused(name: str) -> None:
    from robocrane.errors import InvalidInputError

    for bad in (0.0, True, "0.1"):
        with pytest.raises(InvalidInputError, match=f"RewardParams.{name} must be"):
            RewardParams(**{name: bad})


def brute_force_around(p, q, radius, steps=7200):
    """The shortest way from ``p`` to ``q`` in plan that stays out of the disk of ``radius`` about the origin,
    by search: the straight line when it misses the disk, else the best of p -> C(a), the arc a -> b, C(b) -> q
    over circle points C a fine angle grid apart, each straight piece a tangent-side segment (its end in view
    of the point: within acos(radius / |point|) of the point's own angle)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    u = q - p
    s = np.clip(-(p @ u) / (u @ u), 0.0, 1.0)
    if np.linalg.norm(p + s * u) >= radius:
        return float(np.linalg.norm(u))
    angles = np.linspace(-np.pi, np.pi, steps, endpoint=False)
    circle = radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)

    def visible(point):
        seen = np.arccos(radius / np.linalg.norm(point))
        off = np.angle(np.exp(1j * (angles - math.atan2(point[1], point[0]))))
        return np.abs(off) <= seen + 1e-12

    a_ok, b_ok = np.flatnonzero(visible(p)), np.flatnonzero(visible(q))
    to_p = np.linalg.norm(circle[a_ok] - p, axis=1)
    to_q = np.linalg.norm(circle[b_ok] - q, axis=1)
    arc = radius * np.abs(np.angle(np.exp(1j * (angles[a_ok][:, None] - angles[b_ok][None, :]))))
    return float((to_p[:, None] + arc + to_q[None, :]).min())


def test_around_distance_by_hand_and_by_search(rng: np.random.Generator) -> None:
    r = AROUND_RADIUS_M
    # opposite points 5 m from the axis: two tangents and the arc between their touching points, by hand
    hand = 2 * math.sqrt(25 - r * r) + r * (math.pi - 2 * math.acos(r / 5))
    assert around_distance(5.0, 0.0, 0.0, -5.0, 0.0, 0.0, 0.0, 0.0, r) == pytest.approx(hand, abs=1e-12)
    # a line that misses the cylinder: the straight distance, heights included
    assert around_distance(5.0, 0.0, 1.0, 5.0, 3.0, 4.0, 0.0, 0.0, r) == pytest.approx(math.sqrt(18), abs=1e-12)
    # the axis elsewhere, heights added in quadrature
    plan = around_distance(7.0, -2.0, 0.0, -3.0, -2.0, 0.0, 2.0, -2.0, r)
    assert around_distance(7.0, -2.0, 3.0, -3.0, -2.0, 9.0, 2.0, -2.0, r) == pytest.approx(math.hypot(plan, 6.0))
    for _ in range(40):
        p, q = rng.uniform(-12, 12, 2), rng.uniform(-12, 12, 2)
        if min(np.linalg.norm(p), np.linalg.norm(q)) < r + 0.1:
            continue
        expected = brute_force_around(p, q, r)
        assert around_distance(p[0], p[1], 0.0, q[0], q[1], 0.0, 0.0, 0.0, r) == pytest.approx(expected, abs=2e-3)


def test_around_distance_is_continuous_into_the_cylinder() -> None:
    r = AROUND_RADIUS_M
    values = [around_distance(x, 0.3, 2.0, -6.0, 0.5, 8.0, 0.0, 0.0, r) for x in (r + 0.31, r + 1e-9, r - 1e-9)]
    assert abs(values[1] - values[2]) < 1e-6
    # inside: from the radial projection, plus INSIDE_COST per metre inside; a step towards the axis costs
    outer = around_distance(0.0, -r, 0.0, 6.0, 0.5, 0.0, 0.0, 0.0, r)
    for depth in (0.5, 2.0, r - 1e-3):
        assert around_distance(0.0, -(r - depth), 0.0, 6.0, 0.5, 0.0, 0.0, 0.0, r) == pytest.approx(
            outer + INSIDE_COST * depth, abs=1e-9)
    # on the axis, by hand: from (r, 0) round to (-6, 0), plus INSIDE_COST r
    hand = math.sqrt(36 - r * r) + r * (math.pi - math.acos(r / 6)) + INSIDE_COST * r
    assert around_distance(0.0, 0.0, 0.0, -6.0, 0.0, 0.0, 0.0, 0.0, r) == pytest.approx(hand, abs=1e-12)
    # crossing the axis never pays: every point inside is worth more than the cheapest point of the circle
    rng = np.random.default_rng(7)
    circle = min(around_distance(r * math.cos(a), r * math.sin(a), 0.0, -6.0, 0.5, 0.0, 0.0, 0.0, r)
                 for a in np.linspace(-math.pi, math.pi, 721))
    for x, y in rng.uniform(-r, r, (200, 2)):
        if math.hypot(x, y) < r:
            assert around_distance(x, y, 0.0, -6.0, 0.5, 0.0, 0.0, 0.0, r) >= circle


def test_cr2_around_reading_pays_the_progress_round_the_axis() -> None:
    around_env = CraneLiftEnv(case=1, rewards=RewardParams(cr2="around"))
    setup = around_env.world.setups[around_env.world.setup_ids.index(1)]
    ax, ay = setup["slew_axis"]
    start = np.array([4.0, -14.0, 5.0])
    target = np.array(TARGET)
    around_env.reset(options={"scenario": Scenario(1, tuple(start), TARGET, OTHERS)})
    _, reward, *_ = around_env.step(np.array([1.0, 0.0, 0.0]))
    hook = start + [1.0, 0.0, 0.0]
    g0 = brute_force_around(start[:2] - (ax, ay), target[:2] - (ax, ay), AROUND_RADIUS_M)
    g1 = brute_force_around(hook[:2] - (ax, ay), target[:2] - (ax, ay), AROUND_RADIUS_M)
    g0, g1 = math.hypot(g0, target[2] - start[2]), math.hypot(g1, target[2] - hook[2])
    d = np.linalg.norm(target - hook)
    assert reward == pytest.approx(0.1 * math.exp(-d / 10.0) + 0.1 * (g0 - g1) - 0.1, abs=2e-4)


@pytest.mark.parametrize("radius", [-1.0, math.nan, math.inf, "4", True])
def test_bad_around_radius_is_refused(radius: object) -> None:
    with pytest.raises(InvalidInputError, match="around_radius"):
        RewardParams(cr2="around", around_radius=radius)  # type: ignore[arg-type]
