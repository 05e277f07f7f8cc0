"""Fixtures of the motion tests: toppra is the motion extra (pip install "robocrane[motion]")."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("toppra")

#: The example lift path: 20 waypoints of a scripted case-2 lift (examples/lift_path.csv).
LIFT_PATH = Path(__file__).resolve().parents[2] / "examples" / "lift_path.csv"


@pytest.fixture(scope="session")
def lift_path() -> np.ndarray:
    """The example's joint waypoints ``(20, 7)`` [rad, m]."""
    return np.loadtxt(LIFT_PATH, delimiter=",", skiprows=1)
