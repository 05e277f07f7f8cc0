"""The chosen dependency set imports together, loads robots, matches the pins, and stays out of ``import robocrane``."""

from __future__ import annotations

import importlib
import importlib.metadata
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

import robocrane

PYPROJECT = Path(__file__).resolve().parents[1] / "pyproject.toml"
MODULES = ["pinocchio", "placo", "example_robot_data", "yourdfpy", "numpy", "scipy", "click", "rich", "qpsolvers",
           "numba"]
HEAVY = ["pinocchio", "placo", "yourdfpy", "matplotlib", "scipy", "click", "rich", "gymnasium", "torch", "sympy",
         "numba"]


def _pinned() -> dict[str, str]:
    deps = tomllib.loads(PYPROJECT.read_text())["project"]["dependencies"]
    return {name.strip(): version.strip() for name, version in (d.split("==") for d in deps if "==" in d)}


@pytest.mark.parametrize("module", MODULES)
def test_imports(module: str) -> None:
    assert importlib.import_module(module) is not None


def test_pins_match_pyproject() -> None:
    pins = _pinned()
    assert (pins["pin"], pins["placo"]) == ("3.8.0", "0.10.2")  # placo 0.10.2 requires pin 3.8.0 exactly
    for dist, version in pins.items():
        assert importlib.metadata.version(dist) == version, f"{dist} is installed at a different version"
    import pinocchio

    assert pinocchio.__version__ == pins["pin"]


def test_installed_versions_satisfy_pyproject() -> None:
    requirements = pytest.importorskip("packaging.requirements")
    for line in tomllib.loads(PYPROJECT.read_text())["project"]["dependencies"]:
        req = requirements.Requirement(line)
        installed = importlib.metadata.version(req.name)
        assert req.specifier.contains(installed, prereleases=True), f"{req.name} {installed} violates {line!r}"


def test_daqp_is_available_to_qpsolvers() -> None:
    import qpsolvers

    assert "daqp" in qpsolvers.available_solvers
    # A tiny QP: min 1/2 |x|^2 - x.(1, 2) subject to x0 + x1 <= 1  ->  x = (0, 1).
    x = qpsolvers.solve_qp(np.eye(2), -np.array([1.0, 2.0]), np.array([[1.0, 1.0]]), np.array([1.0]), solver="daqp")
    np.testing.assert_allclose(x, [0.0, 1.0], atol=1e-9)


def test_example_robot_data_loads_ur5() -> None:
    import example_robot_data

    robot = example_robot_data.load("ur5")
    assert robot.model.nq == 6 and robot.model.existFrame("tool0")


def test_placo_loads_the_crane_urdf(crane: robocrane.Crane, tmp_path: Path) -> None:
    import placo

    path = crane.to_urdf(tmp_path / "crane.urdf")
    robot = placo.RobotWrapper(str(path), placo.Flags.ignore_collisions)
    assert list(robot.joint_names()) == list(crane.joint_names)
    for name, value in zip(crane.joint_names, crane.home, strict=True):
        robot.set_joint(name, float(value))
    robot.update_kinematics()
    np.testing.assert_allclose(robot.get_T_world_frame("boom_tip"), crane.fk(crane.home), atol=1e-12)


def test_import_robocrane_loads_numpy_only() -> None:
    code = ("import sys, json, robocrane; robocrane.copma510().fk([0, -0.7, 0.7, 3.2, 0, 0, 0]); "
            f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules] + ['numpy' in sys.modules]))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    *loaded, has_numpy = json.loads(result.stdout)
    assert loaded == [], f"import robocrane loaded {loaded}"
    assert has_numpy is True
