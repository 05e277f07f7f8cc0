"""``CraneLiftEnv``: collision-free container transport by the robotized crane (section 3.4), without a physics engine.

## Description
The crane stands at one setup position of a case-study site (section 5.1) and carries the nearest of
three containers from its pick-up zone to a target over a slot of the building under construction; the
other two containers, the building, the site's obstacles, the crane's carrier and booms, and the ground
are obstacles. Each action moves the hook (``rope_length`` under the boom tip); the crane executes it
through its own closed-form IK, choosing among the configurations of the tip one whose booms clear the
load when there is one (:mod:`robocrane.env.load_ik`).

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
the target, DR5 on a collision, DR6 on a move out of the working space, DR7 at the step limit.

## Episode end
``terminated``: the target reached (``info["is_success"]``), a collision, or a working-space exit.
``truncated``: ``max_steps`` steps without an end (DR7). Steps after the end raise until ``reset``.

## Starting state
A scenario drawn with ``self.np_random`` from the site's pool of scenarios the scripted planner solved
(:mod:`robocrane.env.pool`), or the one given by ``reset(options={"scenario": index | Scenario})``
(``scenario`` is the only option; other keys are refused). A refused reset or step changes nothing.

## Info
``is_success``, ``q`` (the crane's joint configuration, 7 values [rad, m]: every step is a command
the crane can execute), ``collision``, ``out_of_workspace``, ``clearance`` [m], ``distance`` [m]
(hook to target), ``setup`` (setup id).

## Version
``robocrane/CraneLift-v1``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from robocrane._checks import check_seed, non_real_type
from robocrane.env._build import MIN_START_DISTANCE, build_world, observation_space
from robocrane.env.kernel import LiftDynamics
from robocrane.env.load_ik import move
from robocrane.env.pool import pool_index, scenario_pool
from robocrane.env.rewards import RewardParams, step_reward
from robocrane.env.scenarios import ScenarioSet, from_scenario
from robocrane.env.sites import LiftSite
from robocrane.errors import InvalidInputError

__all__ = ["CraneLiftEnv"]


class CraneLiftEnv(gym.Env[np.ndarray, np.ndarray]):
    """The lifting task for one crane; see the module docstring for spaces, rewards and episode ends.

    Args:
        case: Case of section 5.1 (1-4) whose site is loaded when ``site`` is None.
        crane: The crane (the COPMA 510 model when None).
        site: A site (:func:`~robocrane.env.sites.load_site`) instead of the case's.
        rewards: Reward magnitudes (Table 3).
        max_steps: Step limit (DR7).
        step_size: Hook displacement per unit action, per axis [m].
        goal_tolerance: Hook-target distance that counts as arrival [m].
        rope_length: Boom tip to hook [m] (hoist rope, hook block and rigging).
        booms: Booms that count as obstacles: "all" (default), "inner" or "none" (docs/env.md).
        pool_size: Number of solvable scenarios drawn for the site.
        pool_seed: Seed of the pool (0 for training; another seed gives a held-out pool).
        render_mode: None or "rgb_array" (top and side view, needs matplotlib).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, case: int = 1, crane: Any = None, site: LiftSite | None = None,
                 rewards: RewardParams | None = None, max_steps: int = 200, step_size: float = 1.0,
                 goal_tolerance: float = 0.5, rope_length: float = 5.0, booms: str = "all",
                 pool_size: int = 2048, pool_seed: int = 0, render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise InvalidInputError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.world = build_world(case, crane, site, rope_length, booms)
        self.dynamics = LiftDynamics(step_size=step_size, max_steps=max_steps, goal_tolerance=goal_tolerance,
                                     rewards=rewards if rewards is not None else RewardParams())
        self.pool, self.pool_stats = scenario_pool(self.world, self.dynamics, pool_size, pool_seed)
        self.observation_space = observation_space(self.world)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.episode_id = -1
        site = self.world.site
        self._obs_frame = tuple(site.obs_center.tolist() + (1.0 / site.obs_scale).tolist())
        self.scenario_set: ScenarioSet = self.pool.take(np.array([0]))
        self.path: list[tuple[float, ...]] = []
        self.hook: tuple[float, ...] = (0.0, 0.0, 0.0)
        self.start: tuple[float, ...] = self.hook
        self.target: tuple[float, ...] = self.hook
        self.q: tuple[float, ...] = (0.0,) * 7
        self.v_tdm: tuple[float, ...] = self.hook
        self.steps = 0
        self.d = self.d0 = self.clear = 0.0
        self._k = 0
        self._others: tuple[tuple[float, ...], ...] = ()
        self._done = True
        self._unpack(self.scenario_set)

    # -- gymnasium API -------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        seed = check_seed(seed, "seed")
        choice = _scenario_option(options)
        scen = None if choice is None else self._chosen(choice)  # every check before any change of state
        super().reset(seed=seed)
        if scen is None:
            scen = self.pool.take(pool_index(np.array([self.np_random.random()]), len(self.pool)))
        self.scenario_set = scen
        self._unpack(scen)
        self.episode_id += 1
        self._done = False
        return self._get_obs(), self._get_info(False, False, False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._done:
            raise InvalidInputError("step() called on an ended episode: call reset() first")
        if type(action) is np.ndarray and action.shape == (3,) and action.dtype.kind in "fiub":
            ax, ay, az = action.tolist()
        else:
            ax, ay, az = _action_xyz(action)
        if not math.isfinite(ax + ay + az):
            raise InvalidInputError(f"action must be 3 finite numbers, got {action!r}")
        w, dyn = self.world, self.dynamics
        step = dyn.step_size
        hx = self.hook[0] + min(max(ax, -1.0), 1.0) * step
        hy = self.hook[1] + min(max(ay, -1.0), 1.0) * step
        hz = self.hook[2] + min(max(az, -1.0), 1.0) * step
        self.steps += 1
        q, boom_dist = None, math.inf
        if w.in_workspace(hx, hy, hz):
            q, boom_dist = move(w, self._k, (hx, hy, hz), self.q)
        exit_ = q is None
        collision = False
        if q is not None:
            self.hook = (hx, hy, hz)
            self.q = tuple(q)
            self.clear = min(w.clearance(self._k, self._others, hx, hy, hz), boom_dist)
            collision = self.clear <= 0.0
            self.path.append(self.hook)
        d_prev = self.d
        self.d = self._distance()
        success = not exit_ and not collision and self.d <= dyn.goal_tolerance
        terminated = exit_ or collision or success
        truncated = not terminated and self.steps >= dyn.max_steps
        self._done = terminated or truncated
        cosine = self._cosine() if dyn.rewards.cr2 == "cosine" else 0.0  # (the progress reading does not use it)
        reward = step_reward(dyn.rewards, d_prev, self.d, cosine, success, collision, exit_, truncated)
        return self._get_obs(), reward, terminated, truncated, self._get_info(success, collision, exit_)

    def render(self) -> np.ndarray | None:
        """A top and a side view of the site, the containers, the path and the crane (``rgb_array``)."""
        if self.render_mode is None:
            gym.logger.warn("render() needs render_mode='rgb_array' at construction")
            return None
        from robocrane.env.render import render_rgb

        return render_rgb(self)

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
        gap = math.sqrt(dx * dx + dy * dy + dz * dz)  # as _distance() will find it
        if gap < MIN_START_DISTANCE:
            raise InvalidInputError(f"the scenario's start is {gap:.3g} m from its target; at least "
                                    f"{MIN_START_DISTANCE} m are needed")
        return scen

    def _unpack(self, scen: ScenarioSet) -> None:
        w = self.world
        self._k = int(scen.setup_row[0])
        self.hook = tuple(float(v) for v in scen.start[0])
        self.start = self.hook
        self.target = tuple(float(v) for v in scen.target[0])
        self.q = tuple(float(v) for v in scen.q_start[0])
        self._others = tuple(w.grown_container(c) for c in scen.others[0])
        self.steps = 0
        self.d0 = self._distance()
        self.v_tdm = tuple((t - s) / self.d0 for s, t in zip(self.start, self.target, strict=True))
        self.d = self.d0
        self.clear = min(w.clearance(self._k, self._others, *self.hook),
                         w.boom_distance(self._k, self.q, *self.hook))
        self.path = [self.hook]

    def _distance(self) -> float:
        hx, hy, hz = self.hook
        tx, ty, tz = self.target
        dx, dy, dz = tx - hx, ty - hy, tz - hz
        return math.sqrt(dx * dx + dy * dy + dz * dz)

    def _cosine(self) -> float:
        if self.d <= 0.0:
            return 0.0
        return sum((t - h) * v for h, t, v in zip(self.hook, self.target, self.v_tdm, strict=True)) / self.d

    def _get_obs(self) -> np.ndarray:
        cx, cy, cz, sx, sy, sz = self._obs_frame
        hx, hy, hz = self.hook
        tx, ty, tz = self.target
        d = self.d
        lidar = self.world.lidar_range
        if d > 0.0:
            direction = ((tx - hx) / d, (ty - hy) / d, (tz - hz) / d)
        else:
            direction = (0.0, 0.0, 0.0)
        obs = [(hx - cx) * sx, (hy - cy) * sy, (hz - cz) * sz, (tx - cx) * sx, (ty - cy) * sy, (tz - cz) * sz,
               *direction, *self.v_tdm, d / self.d0, min(self.clear, lidar) / lidar]
        return np.array(obs, dtype=np.float32)

    def _get_info(self, success: bool, collision: bool, exit_: bool) -> dict[str, Any]:
        return {"is_success": success, "q": np.array(self.q), "collision": collision, "out_of_workspace": exit_,
                "clearance": self.clear, "distance": self.d, "setup": self.world.setup_ids[self._k]}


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
