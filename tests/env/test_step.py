"""The step's motion rules: one step's joint reach (velocity limit times step time) and the load chart's radius
(DR6), through the compiled step itself."""

from __future__ import annotations

import math

import numpy as np
import pytest

from robocrane.env import CraneLiftEnv, builtin_site, make_vec
from robocrane.env.scenarios import sample_scenarios
from robocrane.env.step import STEP_TIME_S, LiftBatch, LiftDynamics, pack
from robocrane.env.world import LiftWorld
from robocrane.errors import InvalidInputError
from robocrane.kinematics.crane import copma510

CRANE = copma510()


def _start(world: LiftWorld, seed: int = 0):
    """A few valid scenarios of ``world`` (drawn from the site's rules)."""
    return sample_scenarios(world, np.random.default_rng(seed), 64)


def _radial(world: LiftWorld, scen, i: int) -> np.ndarray:
    """The horizontal unit vector from the slew axis of scenario ``i``'s setup to its start hook."""
    axis = world.setups["slew_axis"][scen.setup_row[i]]
    d = scen.start[i, :2] - axis
    return np.array([*(d / np.linalg.norm(d)), 0.0])


def test_a_hook_beyond_the_chart_radius_for_the_load_is_dr6() -> None:
    # a load so heavy that the chart's radius for it lies 0.3 m beyond the start hook's radius: a step of
    # 1 m outward is refused (DR6, nothing moves), the same step inward or straight up is made
    light = LiftWorld(builtin_site(1), CRANE)
    scen = _start(light)
    i = 0
    axis = light.setups["slew_axis"][scen.setup_row[i]]
    r0 = float(np.hypot(*(scen.start[i, :2] - axis)))
    mass = float(CRANE.load_chart.capacity(r0 + 0.3))
    heavy = LiftWorld(builtin_site(1), CRANE, load_mass=mass)
    assert heavy.max_radius == pytest.approx(r0 + 0.3, abs=1e-9)
    radial = _radial(light, scen, i)
    for action, refused in ((radial, True), (-radial, False), (np.array([0.0, 0.0, 1.0]), False)):
        batch = LiftBatch(heavy, LiftDynamics(), 1)
        batch.load(np.arange(1), pack(heavy, scen.take(np.array([i]))))
        out = batch.step(action[None] * 0.999)
        assert (out["exit"][0] == 1.0) == refused
        if refused:
            np.testing.assert_array_equal(out["hook"][0], scen.start[i])
            np.testing.assert_array_equal(out["q"][0], scen.q_start[i])
        else:
            assert not np.array_equal(out["hook"][0], scen.start[i])
    # the light module reaches much farther (the shipped sites: 2.7 t, 16 m)
    assert light.max_radius > r0 + 3.0


def test_a_move_beyond_one_steps_joint_reach_is_dr6() -> None:
    world = LiftWorld(builtin_site(1), CRANE)
    scen = _start(world).take(np.array([0]))
    for step_time, refused in ((0.01, True), (STEP_TIME_S, False)):
        dyn = LiftDynamics(step_time=step_time)
        batch = LiftBatch(world, dyn, 1)
        batch.load(np.arange(1), pack(world, scen))
        out = batch.step(np.array([[0.0, 0.0, 1.0]]))  # 1 m straight up
        assert (out["exit"][0] == 1.0) == refused
        assert np.all(np.abs(out["q"][0] - scen.q_start[0]) <= world.velocity_limits * step_time)


def test_step_time_is_an_attribute_of_both_envs_and_checked() -> None:
    env = CraneLiftEnv(case=1, pool_size=64, step_time=3.0)
    envs = make_vec(1, 2, pool_size=64, step_time=3.0)
    assert env.step_time == envs.step_time == 3.0
    assert CraneLiftEnv(case=1, pool_size=64).step_time == STEP_TIME_S
    for bad in (0.0, -1.0, math.nan, math.inf, "4", True):
        with pytest.raises(InvalidInputError, match="step_time must be a positive number of seconds"):
            LiftDynamics(step_time=bad)  # type: ignore[arg-type]


def test_load_mass_is_checked() -> None:
    for bad in (-1.0, math.nan, "heavy", True):
        with pytest.raises(InvalidInputError, match="load_mass"):
            LiftWorld(builtin_site(1), CRANE, load_mass=bad)  # type: ignore[arg-type]


def test_the_crane_observation_is_the_papers_14_states_and_11_of_the_crane() -> None:
    # every state against its definition (docs/env.md, "Spaces"), from the site file's setups, the crane
    # file's limits and the world's own boom distances, over random steps of 16 environments of case 2
    paper = make_vec(2, 16, seed=3)
    crane_obs = make_vec(2, 16, seed=3, observation="crane")
    assert crane_obs.single_observation_space.shape == (25,) and paper.single_observation_space.shape == (14,)
    site = builtin_site(2)
    axes = {s.id: (s.base.x, s.base.y) for s in site.setups}
    lo, hi = np.asarray(CRANE.limits.lower), np.asarray(CRANE.limits.upper)
    max_radius = CRANE.load_chart.max_radius(site.container_mass)
    rng = np.random.default_rng(0)
    o14, _ = paper.reset(seed=3)
    o25, info = crane_obs.reset(seed=3)
    for _ in range(30):
        np.testing.assert_array_equal(o25[:, :14], o14)  # the same episodes: the first 14 states agree exactly
        q, setup, hook = info["q"], info["setup"], crane_obs.state["hook"]
        for k in range(16):
            ax, ay = axes[int(setup[k])]
            gaps = crane_obs.state["gaps"][k]
            want = [min(gaps[1], 6.0) / 6.0, min(gaps[2], 6.0) / 6.0, min(gaps[0], 6.0) / 6.0,
                    2 * (q[k, 1] - lo[1]) / (hi[1] - lo[1]) - 1, 2 * (q[k, 2] - lo[2]) / (hi[2] - lo[2]) - 1,
                    2 * (q[k, 3:].sum() - lo[3:].sum()) / (hi[3:] - lo[3:]).sum() - 1,
                    (hook[k, 0] - ax) / site.obs_scale[0], (hook[k, 1] - ay) / site.obs_scale[1],
                    (crane_obs.state["target"][k, 0] - ax) / site.obs_scale[0],
                    (crane_obs.state["target"][k, 1] - ay) / site.obs_scale[1],
                    math.hypot(hook[k, 0] - ax, hook[k, 1] - ay) / max_radius]
            np.testing.assert_allclose(o25[k, 14:], want, rtol=0, atol=2e-6)
            assert crane_obs.single_observation_space.contains(o25[k])
        actions = rng.uniform(-1, 1, (16, 3)).astype(np.float32)
        o14, *_ = paper.step(actions)
        o25, _, _, _, info = crane_obs.step(actions)


def test_an_unknown_observation_is_refused() -> None:
    with pytest.raises(InvalidInputError, match="observation must be 'paper' or 'crane', got 'pixels'"):
        CraneLiftEnv(case=1, observation="pixels")
