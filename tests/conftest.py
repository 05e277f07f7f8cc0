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


@pytest.fixture(scope="session", autouse=True)
def compiled_kernels() -> None:
    """Compile (or load from numba's cache) the kernels the tests' commands use, before any test runs.

    The first call of a kernel after an install compiles it (seconds), and a command then says so in one line on
    stderr; compiling here, once per test process, keeps that line out of the tests that read a command's output.
    Under NUMBA_DISABLE_JIT=1 this only runs the same calls uncompiled.
    """
    crane = robocrane.copma510()
    crane.ik([6.0, 2.0, 8.0])
    crane.ik(np.array([30.0, 0.0, 5.0]), q0=crane.home.copy())  # a failure: its nearest configuration
    crane.ik([6.0, 2.0, 8.0], policy="min-extension")
    crane.ik_batch(np.array([[6.0, 2.0, 8.0], [30.0, 0.0, 5.0]]))
    crane.ik_batch(np.array([[6.0, 2.0, 8.0]]), q0=crane.home[None, :].copy())
    crane.ik_all([6.0, 2.0, 8.0])
    crane.ik([6.0, 2.0, 8.0], method="qp")  # the re-check of a numeric backend's answer
