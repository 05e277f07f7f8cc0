"""Lift planning: one interface for every planner, and the benchmark that compares them (docs/planning.md).

The layer above :mod:`robocrane.rl` and below the commands: it uses the env (its rules, its swept check,
its scenarios) and the shipped PPO-I policies, and OMPL through the ``plan`` extra
(``pip install "robocrane[plan]"``), imported only when an OMPL planner runs. :func:`time_lift_in_site` times a
lift of the env checked against its site (:meth:`LiftProblem.time_parametrize`).

>>> from robocrane.planning import PLANNERS
>>> PLANNERS
('ppo-i', 'scripted', 'rrtconnect', 'rrtstar', 'bitstar')
"""

from __future__ import annotations

from robocrane.planning.benchmark import BenchmarkRow, Episode, benchmark, measure
from robocrane.planning.plan import CASES, PLANNERS, plan
from robocrane.planning.problem import LiftProblem
from robocrane.planning.result import PlanResult
from robocrane.planning.scenarios import BenchmarkScenarios, benchmark_scenarios, read_scenarios
from robocrane.planning.timing import lift_problem, time_lift_in_site

__all__ = ["CASES", "PLANNERS", "BenchmarkRow", "BenchmarkScenarios", "Episode", "LiftProblem", "PlanResult",
           "benchmark", "benchmark_scenarios", "lift_problem", "measure", "plan", "read_scenarios", "time_lift_in_site"]
