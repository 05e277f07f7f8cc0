"""Sweeps on a real local Ray instance: ``robocrane sweep`` run once for the whole suite (Ray starts slowly).

The sweep has two tasks that train (tiny step counts) and one whose override the config refuses. The command
runs as a user runs it, in its own process, starting and stopping its local Ray instance; under pytest-xdist
the first worker to need it runs it and the others read what it left (a file lock orders them).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("torch")
pytest.importorskip("ray")
filelock = pytest.importorskip("filelock")  # installed with ray

from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.history import read_run, steps_to_success  # noqa: E402
from robocrane.rl.runs import RunSettings, run_training  # noqa: E402
from robocrane.rl.sweep import SweepCounts, run_sweep  # noqa: E402
from robocrane.rl.sweep_file import load_sweep  # noqa: E402

TINY = 'steps = 64\nset = ["demos=0", "num_envs=2", "num_steps=16", "num_minibatches=2", "update_epochs=1"{extra}]\n'
GOOD = "[[grid]]\ncase = 1\nseed = [0, 1]\n" + TINY.format(extra="")
BAD = "[[grid]]\ncase = 1\nseed = 0\n" + TINY.format(extra=', "num_minibatches=64"')  # 64 > 32 transitions
RUN = "[run]\neval_every = 16\neval_episodes = 4\ntest_episodes = 3\n"
GOOD_IDS = ["case1/default+demos=0+num_envs=2+num_minibatches=2+num_steps=16+update_epochs=1/steps64/seed0",
            "case1/default+demos=0+num_envs=2+num_minibatches=2+num_steps=16+update_epochs=1/steps64/seed1"]
BAD_ID = "case1/default+demos=0+num_envs=2+num_minibatches=64+num_steps=16+update_epochs=1/steps64/seed0"


def sweep_cli(*args: str, home: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = None if home is None else {**os.environ, "HOME": str(home)}
    return subprocess.run([sys.executable, "-m", "robocrane", "sweep", *args], capture_output=True, text=True,
                          timeout=600, env=env)


@pytest.fixture(scope="session")
def swept(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Any]]:
    """The sweep's folder and how its command ended (exit code, stdout, stderr, seconds), run once."""
    base = tmp_path_factory.getbasetemp()
    shared = base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base
    folder, record = shared / "sweep-on-ray", shared / "sweep-on-ray.json"
    with filelock.FileLock(str(shared / "sweep-on-ray.lock")):
        if not record.is_file():
            file = shared / "sweep.toml"
            file.write_text(GOOD + BAD + RUN)
            home = shared / "home"  # a new machine's: Ray has not run there yet
            home.mkdir()
            start = time.perf_counter()
            done = sweep_cli(str(file), "-o", str(folder), "--cpus", "2", home=home)
            record.write_text(json.dumps({"code": done.returncode, "stdout": done.stdout, "stderr": done.stderr,
                                          "seconds": time.perf_counter() - start}))
    return folder, json.loads(record.read_text())


def summary(folder: Path) -> dict[str, Any]:
    return json.loads((folder / "summary.json").read_text())


def test_each_task_writes_todays_run_folder_and_its_summary_entry(swept):
    folder, _ = swept
    data = summary(folder)
    assert data["format"] == "robocrane-sweep" and data["engine"] == "ray"
    entries = {e["id"]: e for e in data["tasks"]}
    assert sorted(entries) == sorted([*GOOD_IDS, BAD_ID])
    for seed, task_id in enumerate(GOOD_IDS):
        entry = entries[task_id]
        assert entry["status"] == "finished" and entry["error"] is None
        assert entry["settings"] == {"case": 1, "seed": seed, "preset": "default", "steps": 64,
                                     "set": ["demos=0", "num_envs=2", "num_minibatches=2", "num_steps=16",
                                             "update_epochs=1"],
                                     "eval_every": 16, "eval_episodes": 4, "checkpoint_every": 100_000,
                                     "stop_at": None, "test_episodes": 3}
        run = read_run(folder / entry["run_dir"])
        assert {p.name for p in (folder / task_id).iterdir()} == {"run.json", "history.json", "checkpoint.pt",
                                                                   "policy.pt"}
        assert run["settings"]["seed"] == seed and run["config"] == entry["config"]
        assert [e["global_step"] for e in run["evals"]] == [32, 64]  # 2 x 16 = 32 transitions per update
        assert entry["global_step"] == 64  # two updates
        assert entry["validation"] == {k: v for k, v in run["evals"][-1].items()
                                       if k not in ("global_step", "train_time_s", "train_cpu_s")}
        assert entry["validation_success"] == run["evals"][-1]["success"]
        assert entry["best_validation_success"] == max(e["success"] for e in run["evals"])
        assert entry["steps_to_97"] == steps_to_success(run["evals"], 0.97)
        # the final policy on the test pool's first 3 scenarios: the same figures as evaluating it again
        from robocrane.rl.checkpoint import load_policy
        from robocrane.rl.evaluation import evaluate

        again = evaluate(load_policy(folder / entry["run_dir"] / "policy.pt"), 1, 3, pool="test")
        assert entry["test"] == again.to_dict() and entry["test_success"] == again.success
        assert entry["train_cpu_s"] == run["evals"][-1]["train_cpu_s"] > 0
        assert entry["wall_s"] > entry["train_time_s"] > 0 and entry["cpu_s"] > entry["train_cpu_s"]


def test_a_task_runs_what_robocrane_train_runs(swept, tmp_path):
    folder, _ = swept
    settings = RunSettings(case=1, steps=64, seed=1, eval_every=16, eval_episodes=4)
    config = PPOConfig.default().replace(demos=0, num_envs=2, num_steps=16, num_minibatches=2, update_epochs=1)
    run_training(settings, config, tmp_path / "direct")
    direct, swept_run = read_run(tmp_path / "direct"), read_run(folder / GOOD_IDS[1])
    timing = ("train_time_s", "train_cpu_s")
    for key in ("updates", "evals"):
        assert [{k: v for k, v in r.items() if k not in timing} for r in swept_run[key]] == \
               [{k: v for k, v in r.items() if k not in timing} for r in direct[key]]


def test_a_task_with_a_bad_override_fails_alone(swept):
    folder, done = swept
    entry = next(e for e in summary(folder)["tasks"] if e["id"] == BAD_ID)
    assert entry["status"] == "failed"
    assert entry["error"] == "PPOConfig.num_minibatches (64) exceeds the batch size num_envs * num_steps = 32"
    assert not (folder / BAD_ID / "policy.pt").exists()
    assert done["code"] == 1  # the others finished; the command says one failed
    assert done["stderr"].endswith(f"Error: 1 task(s) failed; the first, {BAD_ID}: {entry['error']} (every error "
                                   f"is in {folder / 'summary.json'})\n")
    assert done["stdout"].startswith(f"2 of 3 tasks finished, 1 failed; summary: {folder / 'summary.json'}\n")


def test_a_first_run_on_a_machine_writes_nothing_to_the_home_folder(swept):
    folder, _ = swept
    assert not (folder.parent / "home" / ".ray").exists()  # no token of Ray's written there (nor said on stderr)


def test_progress_is_shown_on_stderr(swept):
    _, done = swept
    bar = done["stderr"].splitlines()[0]
    assert bar.startswith("sweep ") and " 3/3 " in bar and bar.endswith("ended: 2 done, 0 running, 1 failed")


def test_a_rerun_skips_the_finished_tasks(swept, tmp_path):
    folder, _ = swept
    copy = tmp_path / "sweep"
    shutil.copytree(folder, copy)
    file = tmp_path / "good.toml"
    file.write_text(GOOD + RUN)
    before = summary(copy)
    stamps = {p: p.stat().st_mtime_ns for p in copy.rglob("*.pt")}
    again = sweep_cli(str(file), "-o", str(copy))
    assert again.returncode == 0, again.stderr
    assert "2/2" in again.stderr and "(2 finished before)" in again.stderr
    assert {p: p.stat().st_mtime_ns for p in copy.rglob("*.pt")} == stamps  # no task ran again
    assert summary(copy)["tasks"] == before["tasks"]  # the other sweep's failed task is kept too


def test_nothing_left_to_run_starts_no_ray(swept, tmp_path, monkeypatch):
    import ray

    folder, _ = swept
    shutil.copytree(folder, tmp_path / "sweep")
    (tmp_path / "good.toml").write_text(GOOD + RUN)

    def no_start(*args: object, **kwargs: object) -> None:
        raise AssertionError("a sweep with nothing to run started Ray")

    monkeypatch.setattr(ray, "init", no_start)
    result = run_sweep(load_sweep(tmp_path / "good.toml"), tmp_path / "sweep")
    assert [e["id"] for e in result.entries] == GOOD_IDS
    assert result.counts == SweepCounts(total=2, skipped=2, done=2, running=0, failed=0)
