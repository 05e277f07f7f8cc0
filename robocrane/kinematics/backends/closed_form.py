"""robocrane's closed-form IK backend (issue 3). Work in progress: the scalar fast path is stable."""

from __future__ import annotations

from robocrane.kinematics.scalar import solve_point

__all__ = ["solve_point"]
