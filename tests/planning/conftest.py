"""Fixtures of the planning tests: a case-2 world with a thin wall between two open poses, the hand-made reference."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from robocrane.env import builtin_site  # noqa: E402
from robocrane.env.world import LiftWorld, records, setup_dtype  # noqa: E402
from robocrane.kinematics.crane import copma510  # noqa: E402

CRANE = copma510()


def site_hook(world: LiftWorld, row: int, q: np.ndarray) -> np.ndarray:
    """The hook of ``q`` in the site frame from the kinematics' own FK (``Crane.position``), not the env's."""
    tip = CRANE.position(q)
    setup = world.site.setups[row]
    c, s = math.cos(setup.base.heading), math.sin(setup.base.heading)
    return np.array([setup.base.x + c * tip[0] - s * tip[1], setup.base.y + s * tip[0] + c * tip[1],
                     tip[2] - world.rope_length])


@dataclasses.dataclass
class Walled:
    """A world whose setup row 0 has an extra wall box ``[lo, hi]`` across the motion q0 -> q1."""

    world: LiftWorld
    q0: np.ndarray
    q1: np.ndarray
    lo: np.ndarray
    hi: np.ndarray


@pytest.fixture
def walled() -> Walled:
    """Case 2's site with a small load (0.5 m cube) and a 0.3 m wall halfway along a 30 deg slew of setup row 0."""
    site = dataclasses.replace(builtin_site(2), container_size=np.array([0.5, 0.5, 0.5]))
    world = LiftWorld(site, CRANE)
    q0 = np.array([-math.pi, -0.6, 1.385, 5.8, 2.2, 0.0, 0.0])  # the hook about 7 m up, 10 m out, in the open
    q1 = q0.copy()
    q1[0] += math.radians(30.0)
    h0, h1, hm = (site_hook(world, 0, q) for q in (q0, q1, 0.5 * (q0 + q1)))
    along = (h1 - h0) / np.linalg.norm(h1 - h0)
    axis = int(np.argmax(np.abs(along[:2])))
    lo, hi = hm - 3.0, hm + 3.0
    lo[2], hi[2] = 0.0, hm[2] + 1.0
    lo[axis], hi[axis] = hm[axis] - 0.15, hm[axis] + 0.15
    count = int(world.setups[0]["n_boxes"])
    out = records(setup_dtype(count + 1), len(world.setups))
    for name in world.setups.dtype.names:
        if name not in ("box_lo", "box_hi"):
            out[name] = world.setups[name]
    out["box_lo"][:, :count], out["box_hi"][:, :count] = world.setups["box_lo"], world.setups["box_hi"]
    out["box_lo"][:, count], out["box_hi"][:, count] = lo - world.half, hi + world.half  # grown, as the env's boxes
    out["n_boxes"] = count + 1
    out.flags.writeable = False
    world.setups = out
    return Walled(world, q0, q1, lo, hi)


def container_overlaps(world: LiftWorld, hook: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> bool:
    """Whether the container hanging from ``hook`` overlaps the box ``[lo, hi]`` (plain interval arithmetic)."""
    c_lo = hook - np.array([world.half[0], world.half[1], world.height])
    c_hi = hook + np.array([world.half[0], world.half[1], 0.0])
    return bool(np.all(c_lo < hi) and np.all(lo < c_hi))
