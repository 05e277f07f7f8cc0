"""``CraneLiftVectorEnv``: N lifting environments stepped together as numpy arrays, and :func:`make_vec`.

A native :class:`gymnasium.vector.VectorEnv`: one call of the compiled step kernel
(:func:`robocrane.env.step.step`) steps every environment, autoreset included. Autoreset is gymnasium
1.x's default **next-step** mode (``metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP``): the step
after an environment terminated or truncated resets it, ignores its action and returns its first
observation with reward 0 and ``terminated = truncated = False``.

Seeding follows :class:`gymnasium.vector.SyncVectorEnv`: ``reset(seed=s)`` seeds environment ``i`` with
``s + i``, and each environment draws its scenarios from its own generator, so environment ``i``
rolls out exactly like ``CraneLiftEnv`` reset with seed ``s + i`` and given the same actions. (Each
environment's uniform draws are taken from its generator in blocks of
:data:`~robocrane.env.step.DRAW_BLOCK`: ``rng.random(B)`` yields the same numbers as B calls of
``rng.random()``.)

``infos`` holds arrays for every environment (with gymnasium's ``_key`` masks, all True):
``is_success``, ``q`` ``(N, 7)``, ``collision``, ``out_of_workspace``, ``clearance`` [m], ``distance`` [m],
``setup``.
"""

from __future__ import annotations

import inspect
from collections.abc import Mapping
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from robocrane._checks import check_seed, non_real_type
from robocrane.env._build import build_world, observation_space
from robocrane.env.pool import scenario_pool
from robocrane.env.rewards import RewardParams
from robocrane.env.scenarios import ScenarioSet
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

__all__ = ["CraneLiftVectorEnv", "make_vec"]


class CraneLiftVectorEnv(VectorEnv):
    """``num_envs`` copies of :class:`~robocrane.env.crane_env.CraneLiftEnv` as one array computation.

    Args:
        num_envs: Number of environments.
        case: Case of section 5.1 (1-4) whose site is loaded when ``site`` is None.
        crane: The crane (the COPMA 510 model when None).
        site: A site instead of the case's.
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
    """

    metadata = {"render_modes": [], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int, case: int = 1, crane: Any = None, site: LiftSite | None = None,
                 rewards: RewardParams | None = None, max_steps: int = 200, step_size: float = 1.0,
                 step_time: float = STEP_TIME_S, goal_tolerance: float = 0.5, rope_length: float = 5.0,
                 booms: str = "all", observation: str = "paper", pool_size: int = 2048, pool_seed: int = 0) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise InvalidInputError(f"num_envs must be a positive integer, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self.world = build_world(case, crane, site, rope_length, booms, observation)
        self.dynamics = LiftDynamics(step_size=step_size, step_time=step_time, max_steps=max_steps,
                                     goal_tolerance=goal_tolerance,
                                     rewards=rewards if rewards is not None else RewardParams())
        self._pool, self.pool_stats = scenario_pool(self.world, self.dynamics, pool_size, pool_seed)
        self.single_observation_space = observation_space(self.world)
        self.single_action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        w = self.world
        self._args = (w.geometry, w.params, w.setups, self.dynamics.record)
        #: the state of every environment, :data:`robocrane.env.step.STATE` records ``(num_envs,)``
        self.state = records(STATE, self.num_envs)
        self._outcome = records(OUTCOME, self.num_envs)
        #: the outcome records as rows of floats, in OUTCOME's field order (reward, the five flags, clearance,
        #: distance, hook, q): the five flags compared in one pass instead of one per field
        self._report = self._outcome.view(np.float64).reshape(self.num_envs, -1)
        self._all = np.ones(self.num_envs, dtype=bool)
        self._obs = np.zeros((self.num_envs, self.world.obs_size), dtype=np.float32)
        self._packed = pack(self.world, self._pool)
        self._rngs: list[np.random.Generator] = []
        self._draws = np.zeros((self.num_envs, DRAW_BLOCK))
        self._setup_ids = np.asarray(self.world.setup_ids)
        self.render_mode = None
        self.first_seed: int | None = None  # used by the first reset() without a seed (set by make_vec)

    @property
    def step_time(self) -> float:
        """Duration of one step [s]: no joint moves more than its velocity limit times this in a step."""
        return self.dynamics.step_time

    @property
    def pool(self) -> ScenarioSet:
        """The scenarios that resets draw from (assigning another set repacks it)."""
        return self._pool

    @pool.setter
    def pool(self, scenarios: ScenarioSet) -> None:
        self._pool = scenarios
        self._packed = pack(self.world, scenarios)

    def reset(self, *, seed: int | list[int | None] | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Reset every environment (seeds ``seed + i``, or one seed per environment in a list).

        ``options={"scenario": rows}``, ``rows`` a sequence of ``num_envs`` pool indices, starts environment
        ``i`` at pool scenario ``rows[i]`` instead of a drawn one (an evaluation on given scenarios); later
        resets draw as usual.
        """
        rows = self._scenario_rows(options)
        if seed is None and not self._rngs:
            seed = self.first_seed
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            if seed < 0:
                raise InvalidInputError(f"seed must be None, a non-negative integer or a list of {self.num_envs} "
                                        f"seeds, got {seed!r}")
            seeds = [int(seed) + i for i in range(self.num_envs)]
        elif isinstance(seed, list) and len(seed) == self.num_envs:
            seeds = [check_seed(s, f"seed[{i}]") for i, s in enumerate(seed)]
        else:
            raise InvalidInputError(f"seed must be None, a non-negative integer or a list of {self.num_envs} "
                                    f"seeds, got {seed!r}")
        if seed is not None or not self._rngs:
            self._rngs = [seeding.np_random(s)[0] for s in seeds]
            self._refill(np.arange(self.num_envs))
        # every row starts its next pool scenario: the kernel's autoreset, with no action taken
        self.state["done"] = True
        observe_only = np.zeros((self.num_envs, 3))
        self._run(observe_only)
        if rows is not None:
            draws = self.state["draw"].copy()
            self.state[:] = self._packed[rows]
            self.state["draw"] = draws
            self._outcome["q"], self._outcome["clear"], self._outcome["distance"] = \
                self.state["q"], self.state["clear"], self.state["d"]
            self._outcome["hook"] = self.state["hook"]
            observe(self.world.params, self.world.setups, self.state, self._obs)
        self.state["done"] = False
        flags = np.zeros((3, self.num_envs), dtype=bool)  # success, collision, exit: three separate rows
        return self._obs.copy(), self._infos(flags[0], flags[1], flags[2])

    def _scenario_rows(self, options: Any) -> np.ndarray | None:
        """The pool rows of ``options["scenario"]`` (None without the option), checked; changes nothing."""
        if options is None or (isinstance(options, Mapping) and not options):
            return None
        if not isinstance(options, Mapping) or set(options) != {"scenario"}:
            raise InvalidInputError(f"the vector environment's only reset option is 'scenario' (a sequence of "
                                    f"{self.num_envs} pool indices), got {options!r}")
        try:
            rows = np.asarray(options["scenario"])
        except (TypeError, ValueError):  # pragma: no cover (numpy turns nearly anything into an array)
            rows = np.zeros(0)
        size = len(self._pool)
        if rows.shape != (self.num_envs,) or rows.dtype.kind not in "iu" or rows.min() < 0 or rows.max() >= size:
            raise InvalidInputError(f"options['scenario'] must be {self.num_envs} pool indices in [0, {size}), "
                                    f"got {options['scenario']!r}")
        return rows.astype(np.intp)

    def step(self, actions: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every environment; those that ended on the previous step are reset instead."""
        if not self._rngs:
            raise InvalidInputError("step() called before reset()")
        self._run(_actions(actions, self.num_envs))
        report = self._report
        flags = np.empty((5, self.num_envs), dtype=bool)  # terminated, truncated, success, collision, exit
        np.greater(report[:, OUTCOME_COLUMN["terminated"]:OUTCOME_COLUMN["exit"] + 1].T, 0.0, out=flags)
        infos = self._infos(flags[2], flags[3], flags[4])
        return self._obs.copy(), self._outcome["reward"].copy(), flags[0], flags[1], infos

    def _run(self, acts: np.ndarray) -> None:
        spent = step(*self._args, self.state, acts, self._packed, self._draws, self._outcome, self._obs)
        if spent < 0:
            row = -1 - spent
            col = int(np.flatnonzero(~np.isfinite(acts[row]))[0])
            raise InvalidInputError(f"actions must be finite, got {acts[row, col]} at [{row}, {col}]")
        if spent:
            self._refill(np.flatnonzero(self.state["draw"] >= DRAW_BLOCK))

    def _refill(self, rows: np.ndarray) -> None:
        for i in rows.tolist():
            self._draws[i] = self._rngs[i].random(DRAW_BLOCK)
        self.state["draw"][rows] = 0

    def _infos(self, success: np.ndarray, collision: np.ndarray, exit_: np.ndarray) -> dict[str, Any]:
        st, out = self.state, self._outcome
        values = {"is_success": success, "q": out["q"].copy(), "collision": collision, "out_of_workspace": exit_,
                  "clearance": out["clear"].copy(), "distance": out["distance"].copy(),
                  "setup": self._setup_ids[st["setup"]]}
        infos: dict[str, Any] = {}
        for key, value in values.items():
            infos[key] = value
            infos[f"_{key}"] = self._all.copy()
        return infos


def make_vec(case: int = 1, num_envs: int = 8, seed: int | None = None, *, pool_seed: int = 0,
             **kwargs: Any) -> CraneLiftVectorEnv:
    """``num_envs`` lifting environments of case ``case`` as one native vector environment.

    Args:
        case: Case of section 5.1 (1-4).
        num_envs: Number of environments.
        seed: When given, the first ``reset()`` without a seed uses seeds ``seed + i`` (as
            ``reset(seed=seed)``), and the action space is seeded with ``seed``.
        pool_seed: Seed of the scenario pool (0 for training; robocrane.rl.pools: 1 validation, 2 test).
        **kwargs: Further :class:`CraneLiftVectorEnv` arguments (``rewards``, ``max_steps``, ``step_size``, ...).

    Returns:
        The vector environment.
    """
    first = check_seed(seed, "seed")
    accepted = [name for name in inspect.signature(CraneLiftVectorEnv.__init__).parameters
                if name not in ("self", "num_envs", "case", "pool_seed")]
    unknown = [name for name in kwargs if name not in accepted]
    if unknown:
        raise InvalidInputError(f"make_vec got unknown argument(s) {', '.join(unknown)}; besides case, num_envs, "
                                f"seed and pool_seed it accepts {', '.join(accepted)}")
    env = CraneLiftVectorEnv(num_envs, case=case, pool_seed=pool_seed, **kwargs)
    if first is not None:
        env.first_seed = first
        env.action_space.seed(first)
    return env


def _actions(actions: Any, num_envs: int) -> np.ndarray:
    """The actions as a float64 array ``(num_envs, 3)`` (the step kernel refuses non-finite ones), or one
    InvalidInputError saying what is wrong."""
    if isinstance(actions, np.ndarray) and actions.dtype.kind in "fiub":
        acts = np.asarray(actions, dtype=np.float64)
    else:
        dtype = non_real_type(actions)
        if dtype is not None:
            raise InvalidInputError(f"actions must be real numbers (an array of shape ({num_envs}, 3)), got values "
                                    f"of type {dtype}")
        try:
            acts = np.asarray(actions, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InvalidInputError(f"actions must be a numeric array of shape ({num_envs}, 3), got "
                                    f"{type(actions).__name__} that is not one ({exc})") from exc
    if acts.shape != (num_envs, 3):
        raise InvalidInputError(f"actions must have shape ({num_envs}, 3) (one hook displacement per environment), "
                                f"got shape {acts.shape}")
    return acts

