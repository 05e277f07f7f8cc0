"""Fixtures of the kinematics tests."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np
import pytest

import robocrane

#: ``variant(crane, fold=(-20, 100), tele1=(0.0, 5.8), ...)``: the crane with some joint windows changed.
CraneVariant = Callable[..., robocrane.Crane]


def _variant(crane: robocrane.Crane, **limits: tuple[float, float]) -> robocrane.Crane:
    """``crane`` with some windows changed, e.g. ``fold=(-120, 130)`` [deg] or ``tele1=(0, 5.8)`` [m]; home clipped."""
    lo, hi = crane.spec.lower.copy(), crane.spec.upper.copy()
    for name, (a, b) in limits.items():
        j = crane.joint_names.index(name)
        scale = math.pi / 180.0 if crane.joint_kinds[j] == "revolute" else 1.0
        lo[j], hi[j] = a * scale, b * scale
    return robocrane.Crane(dataclasses.replace(crane.spec, lower=lo, upper=hi, home=np.clip(crane.spec.home, lo, hi)))


@pytest.fixture(scope="session")
def crane_variant() -> CraneVariant:
    """Cranes with other joint windows than the COPMA 510's (the comparison tests' crane families)."""
    return _variant
