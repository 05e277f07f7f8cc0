"""A lift in 3D: the lifting environment's scenario on its site, the crane animated in time.

:func:`record_lift` runs one episode of :class:`robocrane.env.CraneLiftEnv` (``reset(seed=seed)``, the
same scenario as ``robocrane lift --case C --seed S``) with a policy, or takes a given joint trajectory,
and returns a :class:`LiftRecord`; :func:`draw_lift` draws it; :func:`show_lift` does both.

Time: the environment is kinematic (its steps have no duration), so the view plays each step in
``STEP_DURATION_S``; a trajectory file brings its own times. Between two instants the joints move
linearly (:func:`resample`, at ``FPS`` frames per second), and every frame is posed through the crane's
forward kinematics, so the booms stay joined and the rope hangs from the boom tip. A slew flip of the
environment's IK (docs/env.md, "Poses, not motions") thus shows as the crane turning within one step.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane._checks import FloatArray
from robocrane.errors import InvalidInputError
from robocrane.viewer.recorder import offline_visualizer
from robocrane.viewer.scene import Camera, animate, draw_crane, motion, set_camera
from robocrane.viewer.show import frame_camera
from robocrane.viewer.site import draw_site
from robocrane.viewer.trajectory import JointTrajectory, read_trajectory

__all__ = ["FPS", "STEP_DURATION_S", "LiftRecord", "draw_lift", "record_lift", "resample", "show_lift"]

#: Display time of one environment step [s].
STEP_DURATION_S = 0.5
#: Frames per second of the animation (joint-space interpolation between instants).
FPS = 10.0
CASES = (1, 2, 3, 4)


@dataclass(frozen=True)
class LiftRecord:
    """What :func:`draw_lift` draws.

    Attributes:
        case: Case study 1-4.
        seed: The ``reset`` seed that picked the scenario.
        source: "scripted", "shipped", the policy file, "callable", or "trajectory".
        crane: The crane.
        site: The :class:`~robocrane.env.LiftSite`.
        setup: The crane's :class:`~robocrane.env.Setup`.
        scenario: The :class:`~robocrane.env.Scenario` (start, target, the other containers).
        rope_length: Boom tip to hook [m].
        t: Instants ``(N,)`` [s].
        q: Configurations ``(N, 7)`` [rad, m].
        hook: The environment's hook positions ``(N, 3)`` [m, site] at those instants; None for a trajectory.
        outcome: "success", "collision", "working_space" or "timeout" for an episode; "trajectory" otherwise.
    """

    case: int
    seed: int
    source: str
    crane: Any
    site: Any
    setup: Any
    scenario: Any
    rope_length: float
    t: FloatArray
    q: FloatArray
    hook: FloatArray | None
    outcome: str

    @property
    def steps(self) -> int:
        """Number of moves (instants after the first)."""
        return len(self.t) - 1


def record_lift(case: int, seed: int, policy: Any = "scripted", trajectory: Any = None, *, crane: Any = None,
                rope_length: float = 5.0) -> LiftRecord:
    """Run (or read) one lift on case ``case``'s site, scenario ``reset(seed=seed)``.

    Args:
        case: Case study 1-4.
        seed: Picks the scenario (a non-negative int).
        policy: "scripted" (:class:`~robocrane.env.ScriptedPlanner`, needs the env extra), "shipped" (the
            shipped PPO policy of the case, needs the rl extra), a policy file (``policy.pt`` or a
            checkpoint), an object with ``act(obs)``, or a callable ``obs -> action``.
        trajectory: A :class:`~robocrane.viewer.trajectory.JointTrajectory` or a CSV file
            (:func:`~robocrane.viewer.trajectory.read_trajectory`) to animate instead of running the policy.
        crane: The crane (the COPMA 510 when None).
        rope_length: Boom tip to hook [m].

    Raises:
        InvalidInputError: An unknown case, a bad seed or policy; ModelFileError: an unreadable
            policy or trajectory file.
    """
    if isinstance(case, bool) or not isinstance(case, (int, np.integer)) or int(case) not in CASES:
        raise InvalidInputError(f"unknown case {case!r}: the cases are {', '.join(map(str, CASES))}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInputError(f"seed must be a non-negative int, got {seed!r}")
    from robocrane.env import CraneLiftEnv, builtin_site
    from robocrane.kinematics.crane import copma510

    crane = copma510() if crane is None else crane
    if isinstance(trajectory, (str, os.PathLike)):
        trajectory = read_trajectory(trajectory, crane)  # before the environment: a bad file fails fast
    if trajectory is not None and not isinstance(trajectory, JointTrajectory):
        raise InvalidInputError(f"trajectory must be a JointTrajectory or a CSV file path, got {trajectory!r}")
    loaded, source = (None, "trajectory") if trajectory is not None else _loaded(policy, int(case))
    env = CraneLiftEnv(case=int(case), crane=crane, rope_length=rope_length, observation=_observation(loaded))
    site = builtin_site(int(case))
    act = None if trajectory is not None else _act(loaded, env)
    obs, info = env.reset(seed=int(seed))
    scenario = env.scenario_set.scenario(0, env.world)
    setup = next(s for s in site.setups if s.id == int(info["setup"]))
    hook: FloatArray | None = None
    if trajectory is not None:
        t, q, outcome = trajectory.t - trajectory.t[0], trajectory.q, "trajectory"
    else:
        q, hook, outcome = _episode(env, act, obs, info)
        t = STEP_DURATION_S * np.arange(len(q))
    env.close()
    return LiftRecord(int(case), int(seed), source, crane, site, setup, scenario, float(rope_length),
                      np.asarray(t, dtype=float), np.asarray(q, dtype=float), hook, outcome)


def resample(t: Any, q: Any, fps: float = FPS) -> tuple[FloatArray, FloatArray]:
    """``q(t)`` at ``fps`` frames per second by linear joint interpolation, keeping every given instant."""
    t, q = np.asarray(t, dtype=float), np.asarray(q, dtype=float)
    if len(t) == 1:
        return t, q
    grid = np.union1d(np.arange(t[0], t[-1], 1.0 / fps), t)
    return grid, np.stack([np.interp(grid, t, q[:, j]) for j in range(q.shape[1])], axis=1)


def draw_lift(record: LiftRecord, *, vis: Any = None, camera: Camera | None = None, play: bool = True) -> Any:
    """Draw ``record``'s site and scenario and animate its crane; returns the meshcat visualizer."""
    vis = offline_visualizer(f"robocrane view: case {record.case}, seed {record.seed}") if vis is None else vis
    base = record.setup.base
    t, q = resample(record.t, record.q)
    m = motion(record.crane, q, base.crane2site(), record.rope_length, record.site.container_size)
    hook_path = m.tips - [0.0, 0.0, record.rope_length]
    draw_site(vis, record.site, record.setup, record.scenario, path=hook_path)
    draw_crane(vis, record.site.container_size)
    animate(vis, m, t, play=play)
    if camera is None:
        size = np.asarray(record.site.container_size, dtype=float)
        points = np.vstack([m.tips, hook_path - [0.0, 0.0, size[2]], [[base.x, base.y, 0.0]],
                            [record.scenario.target], [record.scenario.start]])
        camera = frame_camera(points, azimuth_deg=float(np.degrees(base.heading)) + 130.0)
    set_camera(vis, camera)
    return vis


def show_lift(case: int, seed: int, policy: Any = "scripted", trajectory: Any = None, *, crane: Any = None,
              rope_length: float = 5.0, vis: Any = None, camera: Camera | None = None) -> Any:
    """Draw one lift of case ``case`` (scenario ``reset(seed=seed)``) and animate it in time.

    Arguments as :func:`record_lift`; ``vis`` and ``camera`` as :func:`robocrane.viewer.show`.

    Returns:
        The meshcat visualizer (``vis.static_html()`` is a page with the animation).
    """
    record = record_lift(case, seed, policy, trajectory, crane=crane, rope_length=rope_length)
    return draw_lift(record, vis=vis, camera=camera)


def _episode(env: Any, act: Any, obs: Any, info: dict[str, Any]) -> tuple[FloatArray, FloatArray, str]:
    """Step ``env`` with ``act`` to the episode's end: configurations and hooks (the start's first), the ending."""
    qs, hooks = [np.asarray(info["q"], dtype=float)], [np.asarray(env.hook, dtype=float)]
    terminated = truncated = False
    while not (terminated or truncated):
        obs, _, terminated, truncated, info = env.step(act(obs))
        qs.append(np.asarray(info["q"], dtype=float))
        hooks.append(np.asarray(env.hook, dtype=float))
    outcome = ("success" if info["is_success"] else "timeout" if not terminated
               else "collision" if info["collision"] else "working_space")
    return np.array(qs), np.array(hooks), outcome


def _loaded(policy: Any, case: int) -> tuple[Any, str]:
    """The policy (a robocrane Policy for "shipped" and files, "scripted", or the given object) and its name."""
    if isinstance(policy, str) and policy == "scripted":
        return "scripted", "scripted"
    if isinstance(policy, str) and policy == "shipped":
        from robocrane.rl import shipped_policy

        return shipped_policy(case), "shipped"
    if isinstance(policy, (str, os.PathLike)):
        from robocrane.rl import load_policy
        from robocrane.rl.runs import env_identity

        return load_policy(policy, expected_env=env_identity()), os.fspath(policy)
    if hasattr(policy, "act"):
        return policy, "callable"
    if callable(policy):
        return policy, "callable"
    raise InvalidInputError(f"policy must be 'scripted', 'shipped', a policy file, an object with act(obs) or a "
                            f"callable obs -> action, got {policy!r}")


def _observation(loaded: Any) -> str:
    """The observation a policy from :func:`_loaded` acts on (a robocrane Policy: what it was trained on)."""
    if loaded is None or isinstance(loaded, str):
        return "paper"
    from robocrane.rl.config import observation_of

    return observation_of(loaded)


def _act(loaded: Any, env: Any) -> Any:
    """``obs -> action`` of a policy from :func:`_loaded` in ``env``."""
    if isinstance(loaded, str):  # "scripted"
        from robocrane.env import ScriptedPlanner

        return ScriptedPlanner(env)
    return loaded.act if hasattr(loaded, "act") else loaded

