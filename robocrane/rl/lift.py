"""One lift with a trained policy: the step-by-step joint commands, and a drawing of the episode.

Detection-free: the scenario (from ``reset(seed=...)``) gives the pick-up position; the policy then
moves the hook step by step, and every step is a motion of the crane within its joint speeds
(``CraneLiftEnv``, ``robocrane/CraneLift-v2``).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from robocrane.rl.config import observation_of
from robocrane.rl.networks import Policy

__all__ = ["LiftTiming", "LiftTrajectory", "run_lift"]


@dataclass
class LiftTrajectory:
    """A lift: scenario, the commands step by step, and how it ended."""

    case: int
    seed: int
    setup: int
    """Crane setup position id (Figure 6b)."""
    start: list[float]
    """Hook start, site frame [m]."""
    target: list[float]
    """Hook target, site frame [m]."""
    q_start: list[float]
    """Joint configuration at the start [rad, m]."""
    steps: list[dict[str, Any]] = field(default_factory=list)
    """Per step: ``action_m`` (hook move command [m]), ``hook`` [m], ``q`` [rad, m], ``reward``, ``clearance`` [m]."""
    success: bool = False
    outcome: str = "running"
    """"success", "collision", "working_space" or "timeout"."""
    timing: LiftTiming | None = None
    """The timed joint trajectory of the lift, checked against its site
    (:func:`robocrane.planning.timing.time_lift_in_site`), when asked for."""

    def path_q(self) -> np.ndarray:
        """The crane's configurations: the start, then one per step where the crane moved, ``(n, 7)`` [rad, m]."""
        rows = [self.q_start] + [step["q"] for step in self.steps]
        q = np.asarray(rows, dtype=np.float64)
        keep = np.concatenate([[True], np.any(q[1:] != q[:-1], axis=1)])  # a refused last step repeats its row
        out: np.ndarray = q[keep]
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain data for ``--json`` (the full trajectory of configurations; the timed one when there is one)."""
        timed = {} if self.timing is None else self.timing.to_dict()
        return {
            "case": self.case,
            "seed": self.seed,
            "setup": self.setup,
            "start": self.start,
            "target": self.target,
            "q_start": self.q_start,
            "success": self.success,
            "outcome": self.outcome,
            "steps": self.steps,
            **timed,
        }


@dataclass
class LiftTiming:
    """A lift's configurations timed within the crane's joint speeds and accelerations, and what the load does."""

    t: np.ndarray
    """Sample times ``(n,)`` [s] from 0."""
    q: np.ndarray
    """Configurations ``(n, 7)`` [rad, m]."""
    qd: np.ndarray
    """Joint velocities ``(n, 7)`` [rad/s, m/s]."""
    max_swing_deg: float
    """The largest swing of the load from the vertical under the boom tip [deg] (:func:`robocrane.motion.swing`)."""
    max_utilization: float
    """The largest load / rated capacity along the trajectory (:func:`robocrane.motion.utilization`)."""

    @property
    def duration_s(self) -> float:
        """The trajectory's duration [s]."""
        return float(self.t[-1])

    def to_dict(self) -> dict[str, Any]:
        """``duration_s``, ``max_swing_deg``, ``max_utilization`` and ``trajectory: {t, q}`` for ``--json``."""
        return {"duration_s": self.duration_s, "max_swing_deg": self.max_swing_deg,
                "max_utilization": self.max_utilization, "trajectory": {"t": self.t.tolist(), "q": self.q.tolist()}}


def run_lift(policy: Policy, case: int, seed: int, image: str | os.PathLike[str] | None = None) -> LiftTrajectory:
    """Run the deterministic policy on the scenario ``reset(seed=seed)`` of ``case``.

    Args:
        policy: The policy.
        case: Case study 1-4.
        seed: Picks the scenario.
        image: If given, the episode's drawing (top and side view) is saved there.

    Returns:
        The trajectory (untimed: :func:`robocrane.planning.timing.time_lift_in_site` times it, checked against
        its site, as ``robocrane lift --trajectory`` does).
    """
    from robocrane.env import CraneLiftEnv

    env = CraneLiftEnv(case=case, observation=observation_of(policy))
    obs, info = env.reset(seed=seed)
    step_m = float(env.dynamics.step_size)
    lift = LiftTrajectory(case, seed, int(info["setup"]), list(map(float, env.hook)), list(map(float, env.target)),
                          np.asarray(info["q"], dtype=float).tolist())
    while True:
        action = policy.act(obs)
        obs, reward, terminated, truncated, info = env.step(action)
        lift.steps.append({
            "action_m": (np.asarray(action, dtype=float) * step_m).tolist(),
            "hook": list(map(float, env.hook)),
            "q": np.asarray(info["q"], dtype=float).tolist(),
            "reward": float(reward),
            "clearance": float(info["clearance"]),
        })
        if terminated or truncated:
            break
    lift.success = bool(info["is_success"])
    lift.outcome = _outcome(info, terminated)
    if image is not None:
        from robocrane.env.render import save_episode

        save_episode(env, image)
    env.close()
    return lift


def _outcome(info: dict[str, Any], terminated: bool) -> str:
    if info["is_success"]:
        return "success"
    if not terminated:
        return "timeout"
    return "collision" if info["collision"] else "working_space"
