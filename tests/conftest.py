"""Shared fixtures: the default crane and a seeded random generator."""

from __future__ import annotations

import numpy as np
import pytest

import robocrane


@pytest.fixture(scope="session")
def crane() -> robocrane.Crane:
    """The default COPMA 510 crane."""
    return robocrane.copma510()


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator, fresh for every test."""
    return np.random.default_rng(20261213)
