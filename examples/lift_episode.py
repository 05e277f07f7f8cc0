"""One lifting episode of case 3, driven by the scripted planner and by the shipped PPO policy.

Needs the env and rl extras (`pip install "robocrane[env,rl]"`). Prints how each episode ended, its length,
the hook's closest approach of an obstacle (the lidar's clearance, the crane's own booms included) and the
largest joint step the crane made (each step is a motion of 4 s: at most 48 deg of slew, 24 of luff, 40 of
fold), and draws the scripted episode to lift_episode.png.

    python examples/lift_episode.py
"""

from __future__ import annotations

import numpy as np

from robocrane.env import CraneLiftEnv, ScriptedPlanner
from robocrane.env.render import save_episode
from robocrane.rl import shipped_policy


def run(env: CraneLiftEnv, policy, seed: int) -> dict[str, float | str | int]:
    """Roll out ``policy(obs) -> action`` for one episode; a summary of how it went."""
    obs, info = env.reset(seed=seed)
    q_prev, clearance, joint_step = info["q"], info["clearance"], 0.0
    while True:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        clearance = min(clearance, info["clearance"])
        joint_step = max(joint_step, float(np.abs(info["q"] - q_prev)[:3].max()))
        q_prev = info["q"]
        if terminated or truncated:
            break
    end = "success" if info["is_success"] else "collision" if info["collision"] else \
        "working-space exit" if info["out_of_workspace"] else "timeout"
    return {"end": end, "steps": env.steps, "min clearance [m]": round(clearance, 2),
            "largest slew/luff/fold step [deg]": round(float(np.degrees(joint_step)), 1)}


def main() -> None:
    env = CraneLiftEnv(case=3)
    print("scripted planner:", run(env, ScriptedPlanner(env), seed=11))
    save_episode(env, "lift_episode.png")
    policy = shipped_policy(3)
    policy_env = CraneLiftEnv(case=3, observation=policy.config.observation)  # the states the policy was trained on
    print("shipped PPO policy:", run(policy_env, policy.act, seed=11))


if __name__ == "__main__":
    main()
