"""The measurement scripts of tools/ run as scripts, outside the package (issue 20 moved them there)."""

from __future__ import annotations

import json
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


def _entry(case: int, preset: str, overrides: list[str], seed: int, steps_to_97: int | None, final: float,
           best: float, wall: float | None, cpu: float | None) -> dict:
    return {"id": f"case{case}/{'+'.join([preset, *overrides])}/steps500000/seed{seed}", "status": "finished",
            "settings": {"case": case, "seed": seed, "preset": preset, "set": overrides, "steps": 500000},
            "steps_to_97": steps_to_97, "validation_success": final, "best_validation_success": best,
            "train_time_to_97_s": wall, "train_cpu_to_97_s": cpu, "test_success": None if seed else 0.9875}


def test_the_ablation_table_is_read_from_the_sweep_summary(tmp_path):
    tasks = [
        _entry(1, "default", [], 1, None, 0.91, 0.95, None, None),
        _entry(1, "default", [], 0, 141_000, 1.0, 1.0, 19.0, 15.0),
        _entry(1, "default", [], 2, 201_000, 0.99, 1.0, 25.0, 20.0),
        _entry(1, "default", ["norm_adv=false"], 0, 111_000, 1.0, 1.0, 12.0, 11.0),
        _entry(1, "ppo", ["init_log_std=-1.0"], 0, 72_000, 1.0, 1.0, 7.0, 6.0),
        _entry(1, "ppo", [], 0, None, 0.9, 0.93, None, None),
        {"id": "case1/ppo-i/steps500000/seed0", "status": "failed", "error": "x", "settings": {"case": 1}},
    ]
    (tmp_path / "summary.json").write_text(json.dumps({"format": "robocrane-sweep", "engine": "ray", "tasks": tasks}))
    done = run_tool(str(ROOT / "tools" / "ablation.py"), "--summary-only", "-o", str(tmp_path))
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[2:] == [
        "| 1 | ppo | not reached | not reached | - / - | 0.90 | 0.93 | 0.988 |",
        # seeds in order; the median of (141k, 201k, never) is 201k, of the times (19, 25, never) 25
        "| 1 | default | 141k, not reached, 201k | 201k | 25 / 20 | 1.00, 0.91, 0.99 | 1.00, 0.95, 1.00 | "
        "0.988, -, - |",
        "| 1 | default-no-adv-norm | 111k | 111k | 12 / 11 | 1.00 | 1.00 | 0.988 |",
        "| 1 | ppo-logstd-1 | 72k | 72k | 7 / 6 | 1.00 | 1.00 | 0.988 |",
    ]
