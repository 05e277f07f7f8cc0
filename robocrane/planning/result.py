"""The answer of every planner: :class:`PlanResult`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from robocrane.env.distances import FloatArray

__all__ = ["PlanResult"]


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A planned lift (:func:`robocrane.planning.plan`).

    Attributes:
        planner: The planner's name.
        case: The case study (1-4).
        success: Whether the planner reached the target (its own verdict; the benchmark replays the path).
        q_path: Joint waypoints ``(N, 7)`` [rad, m] from the start configuration, consecutive ones joined by the
            straight joint-space line; the start only when nothing was found.
        hook_path: The hook of every waypoint ``(N, 3)`` [m, site frame].
        planning_time_s: Wall time from the scenario to the answer [s].
        reason: How it ended, in words.
        planning_cpu_s: The process's CPU time over the same span [s] (every thread; less than the wall time
            when other processes share the cores).
    """

    planner: str
    case: int
    success: bool
    q_path: FloatArray
    hook_path: FloatArray
    planning_time_s: float
    reason: str
    planning_cpu_s: float = float("nan")

    def to_dict(self) -> dict[str, Any]:
        """Plain data (lists) for JSON."""
        return {"planner": self.planner, "case": self.case, "success": self.success,
                "q_path": np.asarray(self.q_path).tolist(), "hook_path": np.asarray(self.hook_path).tolist(),
                "planning_time_s": self.planning_time_s, "planning_cpu_s": self.planning_cpu_s,
                "reason": self.reason}
