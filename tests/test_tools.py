"""The measurement scripts of tools/ run as scripts, outside the package (issue 20 moved them there)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = {
    "ablation.py": "The ablation of docs/benchmarks.md",
    "chart_radii.py": "The radii the cases' lifts use against the load chart",
    "compare_sb3.py": "stable-baselines3 PPO on the lifting environment.",
    "train_shipped.py": "Regenerate the shipped lifting policies.",
}


def run_tool(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("script", sorted(SCRIPTS))
def test_help_runs_as_a_script(script):
    done = run_tool(str(ROOT / "tools" / script), "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: ") and SCRIPTS[script] in done.stdout


@pytest.mark.parametrize("script", ["ablation.py", "compare_sb3.py"])
def test_summary_of_an_empty_folder_is_the_table_header(script, tmp_path):
    done = run_tool(str(ROOT / "tools" / script), "--summary-only", "-o", str(tmp_path))
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert len(lines) == 2 and lines[0].startswith("| case |") and lines[1].startswith("|---|")


def test_the_scripts_are_not_in_the_package():
    for script in SCRIPTS:
        assert not (ROOT / "robocrane" / "rl" / script).exists()
