"""``CraneLiftEnv``: collision-free container transport by the robotized crane (section 3.4), without a physics engine.

## Description
The crane stands at one setup position of a case-study site (section 5.1) and carries the nearest of
three containers from its pick-up zone to a target over a slot of the building under construction; the
other two containers, the building, the site's obstacles, the crane's carrier and booms, and the ground
are obstacles. Each action moves the hook (``rope_length`` under the boom tip); the crane executes it
as a motion: from its configuration to the one its closed-form IK gives for the new hook (choosing among
the configurations of the tip one whose booms clear the load when there is one, :mod:`robocrane.env.load_ik`)
along the straight line of joint space, each joint moving at most its velocity limit times ``step_time``,
the whole motion collision-checked (:mod:`robocrane.env.sweep`).

## Action space
``Box(-1, 1, (3,), float32)``: the hook's displacement in site x, y, z in units of ``step_size`` [m].
Actions outside [-1, 1] are clipped.

## Observation space
``Box((14,), float32)``, the 14 states of section 3.4 in this order:

| index | state | unit |
|-------|-------|------|
| 0-2 | hook position, ``(p - site.obs_center) / site.obs_scale`` | 1 (inside [-1, 1] in the workspace) |
| 3-5 | target position, scaled the same way | 1 |
| 6-8 | unit vector hook -> target (``v_cdm``; 0 at the target) | 1 |
| 9-11 | unit vector initial hook -> target (``v_tdm``) | 1 |
| 12 | distance ratio ``d_cht / d_iht`` | 1 |
| 13 | lidar: ``min(clearance, 6 m) / 6 m``, 1 with nothing in range, 0 at contact | 1 |

The clearance is the exact distance from the container to the nearest object (other containers, site
obstacles, the crane's carrier, the ground and the crane's counted booms), 0 at any contact.

## Rewards
Table 3 (:class:`~robocrane.env.rewards.RewardParams`): CR1 + CR2 + CR3 every step, plus DR4 on reaching
the target, DR5 on a collision anywhere along the step's motion, DR6 on a move out of the working space
(out of the working box, out of reach, beyond one step's joint motion, or beyond the load chart's radius
for the load), DR7 at the step limit.

## Episode end
``terminated``: the target reached (``info["is_success"]``), a collision, or a working-space exit.
``truncated``: ``max_steps`` steps without an end (DR7). Steps after the end raise until ``reset``.

## Starting state
A scenario drawn with ``self.np_random`` from the site's pool of scenarios the scripted planner solved
(:mod:`robocrane.env.pool`), or the one given by ``reset(options={"scenario": index | Scenario})``
(``scenario`` is the only option; other keys are refused). A refused reset or step changes nothing.

## Info
``is_success``, ``q`` (the crane's joint configuration, 7 values [rad, m]; consecutive values differ by
at most ``crane.velocity_limits * step_time``), ``collision``, ``out_of_workspace``, ``clearance`` [m], ``distance`` [m]
(hook to target), ``setup`` (setup id).

## Version
``robocrane/CraneLift-v2`` (v1 took poses, not motions: checkpoints trained on it are refused).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from robocrane._checks import check_seed, non_real_type
from robocrane.env._build import MIN_START_DISTANCE, build_world, observation_space
from robocrane.env.pool import pool_index, scenario_pool
from robocrane.env.rewards import RewardParams
from robocrane.env.scenarios import ScenarioSet, from_scenario
from robocrane.env.sites import LiftSite
from robocrane.env.step import (
    DRAW_BLOCK,
    OUTCOME,
    OUTCOME_COLUMN,
    STATE,
    STEP_TIME_S,
    LiftDynamics,
    observe,
    pack,
    step,
)
from robocrane.env.world import records
from robocrane.errors import InvalidInputError

__all__ = ["CraneLiftEnv"]

_Q = OUTCOME_COLUMN["q"]  # the outcome's scalars come before the configuration, in OUTCOME's order


def _field(name: str, kind: type, doc: str) -> Any:
    """A read-only attribute of :class:`CraneLiftEnv`: field ``name`` of its state record as ``kind``."""
    if kind is tuple:
        return property(lambda self: tuple(self._state[name][0].tolist()), doc=doc)
    return property(lambda self: kind(self._state[name][0]), doc=doc)


class CraneLiftEnv(gym.Env[np.ndarray, np.ndarray]):
    """The lifting task for one crane; see the module docstring for spaces, rewards and episode ends.

    The step is :func:`robocrane.env.step.step` with one environment, the kernel of the vector env.

    Args:
        case: Case of section 5.1 (1-4) whose site is loaded when ``site`` is None.
        crane: The crane (the COPMA 510 model when None).
        site: A site (:func:`~robocrane.env.sites.load_site`) instead of the case's.
        rewards: Reward magnitudes (Table 3).
        max_steps: Step limit (DR7).
        step_size: Hook displacement per unit action, per axis [m].
        step_time: Duration of one step [s]: each joint moves at most its velocity limit times this
            (``crane.velocity_limits * step_time``) per step (docs/env.md, "One step").
        goal_tolerance: Hook-target distance that counts as arrival [m].
        rope_length: Boom tip to hook [m] (hoist rope, hook block and rigging).
        booms: Booms that count as obstacles: "all" (default), "inner" or "none" (docs/env.md).
        observation: "paper" (default: the 14 states of section 3.4) or "crane" (those and eleven states of
            the crane, 25 in all; docs/env.md, "Spaces").
        pool_size: Number of solvable scenarios drawn for the site.
        pool_seed: Seed of the pool (0 for training; robocrane.rl.pools: 1 validation, 2 test).
        render_mode: None or "rgb_array" (top and side view, needs matplotlib).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, case: int = 1, crane: Any = None, site: LiftSite | None = None,
                 rewards: RewardParams | None = None, max_steps: int = 200, step_size: float = 1.0,
                 step_time: float = STEP_TIME_S, goal_tolerance: float = 0.5, rope_length: float = 5.0,
                 booms: str = "all", observation: str = "paper", pool_size: int = 2048, pool_seed: int = 0,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidInputError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.world = build_world(case, crane, site, rope_length, booms, observation)
        self.dynamics = LiftDynamics(step_size=step_size, step_time=step_time, max_steps=max_steps,
                                     goal_tolerance=goal_tolerance,
                                     rewards=rewards if rewards is not None else RewardParams())
        self.pool, self.pool_stats = scenario_pool(self.world, self.dynamics, pool_size, pool_seed)
        self._packed = pack(self.world, self.pool)
        self.observation_space = observation_space(self.world)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.episode_id = -1
        w = self.world
        self._args = (w.geometry, w.params, w.setups, self.dynamics.record)
        self._state = self._packed[:1].copy()
        self._action = np.zeros((1, 3))
        self._outcome = records(OUTCOME, 1)
        self._report = self._outcome.view(np.float64)  # the outcome as one flat row of floats
        self._obs = np.zeros((1, self.world.obs_size), dtype=np.float32)
        self._no_pool = records(STATE, 0)
        self._no_draws = np.zeros((1, DRAW_BLOCK))
        self._scenario: int | ScenarioSet = 0  # the episode's scenario: its pool row, or the one-row set given to reset
        self.path: list[tuple[float, ...]] = [self.hook]
        self._setup_id = self.world.setup_ids[self.setup_row]
        self._done = True

    # -- the episode's state, read from the kernel's record ----------------------------------------
    hook = _field("hook", tuple, "The hook [m, site].")
    target = _field("target", tuple, "The hook's target [m, site].")
    q = _field("q", tuple, "The crane's joint configuration, 7 values [rad, m].")
    v_tdm = _field("v_tdm", tuple, "The unit vector from the initial hook to the target.")
    steps = _field("steps", int, "Steps taken in this episode.")
    d = _field("d", float, "The hook-target distance [m].")
    d0 = _field("d0", float, "The hook-target distance at the start [m].")
    clear = _field("clear", float, "The container's clearance [m] (0 at contact).")
    setup_row = _field("setup", int, "The row of the episode's setup in ``world.setups``.")

    @property
    def step_time(self) -> float:
        """Duration of one step [s]: no joint moves more than its velocity limit times this in a step."""
        return self.dynamics.step_time

    @property
    def scenario_set(self) -> ScenarioSet:
        """The episode's scenario as a one-row set (a pool row is taken from the pool when first read)."""
        if isinstance(self._scenario, int):
            self._scenario = self.pool.take(np.array([self._scenario]))
        return self._scenario

    @property
    def start(self) -> tuple[float, ...]:
        """The hook at the episode's start [m, site]."""
        return tuple(self.scenario_set.start[0].tolist())

    @property
    def others(self) -> np.ndarray:
        """The centres of the other two containers ``(2, 3)`` [m]."""
        out: np.ndarray = self.scenario_set.others[0].copy()
        return out

    # -- gymnasium API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        seed = check_seed(seed, "seed")
        choice = _scenario_option(options)
        scen = None if choice is None else self._chosen(choice)  # every check before any change of state
        super().reset(seed=seed)
        if scen is None:
            row = int(pool_index(self.np_random.random(), len(self.pool)))
            self._state[0] = self._packed[row]  # one record: a tenth of the cost of copying a one-row array
            self._scenario = row
        else:
            self._state[:] = pack(self.world, scen)
            self._scenario = scen
        self._setup_id = self.world.setup_ids[self.setup_row]
        self.path = [self.hook]
        self.episode_id += 1
        self._done = False
        return self.observation(), self._get_info(False, False, False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._done:
            raise InvalidInputError("step() called on an ended episode: call reset() first")
        if type(action) is np.ndarray and action.shape == (3,) and action.dtype.kind in "fiub":
            self._action[0] = action
        else:
            self._action[0] = _action_xyz(action)
        if step(*self._args, self._state, self._action, self._no_pool, self._no_draws, self._outcome, self._obs) < 0:
            raise InvalidInputError(f"action must be 3 finite numbers, got {action!r}")
        reward, terminated, truncated, success, collision, exit_, clear, distance, hx, hy, hz = \
            self._report[:_Q].tolist()
        if not exit_:
            self.path.append((hx, hy, hz))
        self._done = terminated > 0.0 or truncated > 0.0
        info = {"is_success": success > 0.0, "q": self._report[_Q:].copy(), "collision": collision > 0.0,
                "out_of_workspace": exit_ > 0.0, "clearance": clear, "distance": distance, "setup": self._setup_id}
        return self._obs[0].copy(), reward, terminated > 0.0, truncated > 0.0, info

    def render(self) -> np.ndarray | None:
        """A top and a side view of the site, the containers, the path and the crane (``rgb_array``)."""
        if self.render_mode is None:
            gym.logger.warn("render() needs render_mode='rgb_array' at construction")
            return None
        from robocrane.env.render import render_rgb

        return render_rgb(self)

    def observation(self) -> np.ndarray:
        """The current observation (the 14 states of the module docstring), float32."""
        observe(self.world.params, self.world.setups, self._state, self._obs)
        return self._obs[0].copy()

    # -- helpers -------------------------------------------------------------------------------
    def _chosen(self, choice: Any) -> ScenarioSet:
        """The one-row set of ``options["scenario"]`` (a pool index or a Scenario), checked; changes nothing."""
        if isinstance(choice, (int, np.integer)) and not isinstance(choice, bool):
            if not 0 <= int(choice) < len(self.pool):
                raise InvalidInputError(f"options['scenario'] must be a pool index in [0, {len(self.pool)}), "
                                        f"got {choice}")
            return self.pool.take(np.array([int(choice)]))
        scen = from_scenario(self.world, choice)
        (sx, sy, sz), (tx, ty, tz) = scen.start[0].tolist(), scen.target[0].tolist()
        dx, dy, dz = tx - sx, ty - sy, tz - sz
        gap = math.sqrt(dx * dx + dy * dy + dz * dz)  # as the step will find it
        if gap < MIN_START_DISTANCE:
            raise InvalidInputError(f"the scenario's start is {gap:.3g} m from its target; at least "
                                    f"{MIN_START_DISTANCE} m are needed")
        return scen

    def _get_info(self, success: bool, collision: bool, exit_: bool) -> dict[str, Any]:
        st = self._state
        return {"is_success": success, "q": st["q"][0].copy(), "collision": collision, "out_of_workspace": exit_,
                "clearance": float(st["clear"][0]), "distance": float(st["d"][0]), "setup": self._setup_id}


_OPTION_KEYS = ("scenario",)


def _scenario_option(options: Any) -> Any:
    """``options["scenario"]`` (None when absent) after checking that ``options`` is None or a dict of known keys."""
    if options is None:
        return None
    if not isinstance(options, Mapping):
        raise InvalidInputError(f"options must be None or a dict with the key 'scenario', got {options!r}")
    unknown = [key for key in options if key not in _OPTION_KEYS]
    if unknown:
        raise InvalidInputError(f"options has unknown key(s) {', '.join(map(repr, unknown))}; the accepted key is "
                                f"{', '.join(map(repr, _OPTION_KEYS))}")
    return options.get("scenario")


def _action_xyz(action: Any) -> tuple[float, float, float]:
    """The action as three floats (the step's slow path: lists, other shapes and dtypes), or raise."""
    dtype = non_real_type(action)
    if dtype is not None:
        raise InvalidInputError(f"action must be 3 real numbers, got values of type {dtype}: {action!r}")
    try:
        ax, ay, az = np.asarray(action, dtype=np.float64).reshape(3).tolist()
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"action must be 3 numbers, got {action!r}") from exc
    return ax, ay, az
