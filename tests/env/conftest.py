"""Fixtures of the env tests: environments are built once per session (their scenario pools are cached)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

pytest.importorskip("gymnasium")


def _coal_segment_box_distance(start: np.ndarray, end: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Distance [m] from the segment ``start -> end`` to the box ``[lo, hi]`` by coal (0 on contact)."""
    import coal

    length = float(np.linalg.norm(end - start))
    axis = (end - start) / length
    x = np.cross(axis, [1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.cross(axis, [0.0, 1.0, 0.0])
    x /= np.linalg.norm(x)
    rot = np.column_stack([x, np.cross(axis, x), axis])  # the capsule lies along its local z
    d = coal.distance(coal.Capsule(1e-9, length), coal.Transform3s(rot, (start + end) / 2),
                      coal.Box(*map(float, hi - lo)), coal.Transform3s(np.eye(3), (lo + hi) / 2),
                      coal.DistanceRequest(), coal.DistanceResult())
    return max(float(d), 0.0)


@pytest.fixture
def coal_segment_box_distance() -> Callable[[np.ndarray, np.ndarray, np.ndarray, np.ndarray], float]:
    """The independent reference of the boom distances: coal's distance from a zero-radius capsule to a box."""
    pytest.importorskip("coal")
    return _coal_segment_box_distance
