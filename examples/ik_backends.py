"""Solve one boom-tip target with every IK backend and compare the answers.

The closed form is exact and instant; qp, pinocchio and placo iterate. Every answer is re-checked by
the closed-form FK and the joint limits, and an unreachable target comes back as a result with a reason.
"""

from __future__ import annotations

import math
import time

import robocrane

crane = robocrane.copma510()
target = [8.0, -3.0, 9.5]  # [m] in the crane's base frame
print(f"target {target} m, reachable: {bool(crane.reachable(target))}")
for method in ("closed-form", "qp", "pinocchio", "placo"):
    crane.ik(target, method=method)  # first use loads the backend (Pinocchio model, placo solver)
    start = time.perf_counter()
    result = crane.ik(target, method=method)
    elapsed_us = (time.perf_counter() - start) * 1e6
    angles = ", ".join(f"{math.degrees(v):7.2f}" for v in result.q[:3])
    extensions = ", ".join(f"{v:5.2f}" for v in result.q[3:])
    print(f"{method:12s} success={result.success} error={result.position_error:.1e} m  "
          f"theta=[{angles}] deg  d=[{extensions}] m  {elapsed_us:8.0f} us")

# Every closed-form branch (for the extension chosen above), for a caller that wants to choose.
for branch in crane.ik_all(target):
    print(f"  branch {branch.side:>12s} turns={branch.slew_turns:+d} knuckle={branch.knuckle:>4s} "
          f"D={branch.extension:5.2f} m reachable={branch.reachable} within_limits={branch.within_limits}")

far = [40.0, 0.0, 3.0]
result = crane.ik(far)
print(f"\n{far}: success={result.success}\n  {result.reason}")
print(f"  nearest reachable point: {crane.nearest_reachable(far).round(3).tolist()} m")
