"""One published lift of case 2 planned by PPO-I and by OMPL's RRT-Connect, each path replayed by the env's rules.

Needs the rl and plan extras (pip install "robocrane[rl,plan]").
"""

from robocrane.planning import LiftProblem, benchmark_scenarios, measure, plan
from robocrane.planning.plan import lift_env

case, index = 2, 0
env = lift_env(case)
problem = LiftProblem(env.world, benchmark_scenarios(case).scenarios[index], env.dynamics.goal_tolerance)
for planner in ("ppo-i", "rrtconnect"):
    result = plan(case, index, planner, time_limit=1.0, seed=0)
    episode = measure(problem, result, index)
    print(f"{planner:>10}: {result.reason}; {len(result.q_path)} waypoints in {result.planning_time_s * 1e3:.0f} ms; "
          f"replay: {episode.replay_reason}; hook path {episode.path_length_m:.1f} m, "
          f"smallest clearance {episode.min_clearance_m:.3f} m, executed in {episode.duration_s:.1f} s")
