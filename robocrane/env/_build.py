"""Shared construction of the single and the vectorized environment: the world and the observation space."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from robocrane.env.sites import LiftSite, builtin_site
from robocrane.env.world import MIN_START_DISTANCE, LiftWorld
from robocrane.errors import InvalidInputError

__all__ = ["MIN_START_DISTANCE", "build_world", "observation_space"]



def build_world(case: int, crane: Any, site: LiftSite | None, rope_length: float, booms: str,
                observation: str = "paper") -> LiftWorld:
    """The world of ``site`` (or of case ``case``) for ``crane`` (the COPMA 510 when None)."""
    from robocrane.kinematics.crane import Crane, copma510

    if site is None:
        site = builtin_site(case)
    elif not isinstance(site, LiftSite):
        raise InvalidInputError(f"site must be a LiftSite (robocrane.env.load_site), got {site!r}")
    if crane is None:
        crane = copma510()
    elif not isinstance(crane, Crane):
        raise InvalidInputError(f"crane must be a robocrane.Crane, got {crane!r}")
    return LiftWorld(site, crane, rope_length=rope_length, booms=booms, observation=observation)


def observation_space(world: LiftWorld) -> gym.spaces.Box:
    """The observation space (14 or 25 states): finite bounds that every reachable state respects."""
    site = world.site
    pos_lo = (site.workspace_lo - site.obs_center) / site.obs_scale
    pos_hi = (site.workspace_hi - site.obs_center) / site.obs_scale
    diagonal = float(np.linalg.norm(site.workspace_hi - site.workspace_lo))
    pad = 1e-5  # float32 rounding of observations on the workspace's faces stays inside
    low = np.concatenate([pos_lo - pad, pos_lo - pad, -np.ones(6) - pad, [0.0, 0.0]])
    high = np.concatenate([pos_hi + pad, pos_hi + pad, np.ones(6) + pad, [diagonal / MIN_START_DISTANCE, 1.0]])
    if world.obs_size > len(low):  # the crane's states (step.py): distances, joints, from the slew axis, radius
        axes = world.setups["slew_axis"]
        rel_lo = (site.workspace_lo[:2] - axes.max(axis=0)) / site.obs_scale[:2]
        rel_hi = (site.workspace_hi[:2] - axes.min(axis=0)) / site.obs_scale[:2]
        corner = np.abs(np.concatenate([site.workspace_lo[:2] - axes, site.workspace_hi[:2] - axes])).max(axis=0)
        radius = float(np.hypot(*corner)) / world.max_radius
        low = np.concatenate([low, np.zeros(3), -np.ones(3) - pad, rel_lo - pad, rel_lo - pad, [0.0]])
        high = np.concatenate([high, np.ones(3), np.ones(3) + pad, rel_hi + pad, rel_hi + pad, [radius + pad]])
    return gym.spaces.Box(low.astype(np.float32), high.astype(np.float32), dtype=np.float32)
