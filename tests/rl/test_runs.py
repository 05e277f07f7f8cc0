"""Run folders: periodic evaluation, checkpoints, resume, read back, Figure 8 (point-reaching env)."""

from __future__ import annotations

import json

import pytest

torch = pytest.importorskip("torch")

from click.testing import CliRunner  # noqa: E402
from gymnasium.vector import SyncVectorEnv  # noqa: E402

from robocrane.cli import cli  # noqa: E402
from robocrane.errors import InvalidInputError, ModelFileError  # noqa: E402
from robocrane.rl.checkpoint import load_checkpoint  # noqa: E402
from robocrane.rl.config import PPOConfig  # noqa: E402
from robocrane.rl.history import read_run, steps_to_success  # noqa: E402
from robocrane.rl.runs import RunSettings, run_training  # noqa: E402

FAST = PPOConfig.default().replace(demos=0, num_envs=8, num_steps=64, update_epochs=4, num_minibatches=2,
                                   learning_rate=1e-3)


@pytest.fixture(scope="module")
def env_fn(make_point_env):
    return lambda case, num_envs, seed: SyncVectorEnv([make_point_env] * num_envs)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, env_fn):
    folder = tmp_path_factory.mktemp("runs") / "point"
    settings = RunSettings(case=1, steps=4096, eval_every=1024, eval_episodes=20, checkpoint_every=2048)
    summary = run_training(settings, FAST, folder, env_fn=env_fn)
    return folder, summary


def test_run_folder_holds_config_history_evaluations_and_policies(run_dir):
    folder, summary = run_dir
    assert {p.name for p in folder.iterdir()} >= {"run.json", "history.json", "checkpoint.pt", "policy.pt"}
    run = read_run(folder)
    assert run["config"] == FAST.to_dict() and run["settings"]["steps"] == 4096
    assert [e["global_step"] for e in run["evals"]] == [1024, 2048, 3072, 4096]
    assert len(run["updates"]) == 8 and summary.final.success == run["evals"][-1]["success"]
    assert load_checkpoint(folder / "checkpoint.pt").trainer["global_step"] == 4096
    assert load_checkpoint(folder / "policy.pt").trainer is None


def test_steps_to_success_picks_the_first_evaluation_over_the_threshold():
    evals = [{"global_step": 10, "success": 0.5}, {"global_step": 20, "success": 0.97}]
    evals.append({"global_step": 30, "success": 1.0})
    assert steps_to_success(evals, 0.97) == 20
    assert steps_to_success(evals, 0.99) == 30
    assert steps_to_success(evals[:1], 0.97) is None


def test_resume_continues_the_run(tmp_path, env_fn):
    folder = tmp_path / "r"
    settings = RunSettings(case=1, steps=1024, eval_every=512, eval_episodes=10)
    run_training(settings, FAST, folder, env_fn=env_fn)
    longer = RunSettings(case=1, steps=2048, eval_every=512, eval_episodes=10)
    summary = run_training(longer, FAST, folder, resume=True, env_fn=env_fn)
    run = read_run(folder)
    assert [r.global_step for r in summary.history] == [512, 1024, 1536, 2048]
    assert [e["global_step"] for e in run["evals"]] == [512, 1024, 1536, 2048]
    with pytest.raises(InvalidInputError, match="the PPO config differs"):
        run_training(longer, FAST.replace(activation="relu"), folder, resume=True, env_fn=env_fn)
    with pytest.raises(InvalidInputError, match="it was run with seed=0, not 5"):
        run_training(RunSettings(case=1, steps=4096, seed=5), FAST, folder, resume=True, env_fn=env_fn)
    with pytest.raises(InvalidInputError, match="does not exist"):
        run_training(settings, FAST, tmp_path / "empty", resume=True, env_fn=env_fn)
    assert not (tmp_path / "empty").exists()  # a refused resume leaves nothing behind (issue 14)


def test_a_folder_holding_a_run_is_refused_without_resume_or_force_issue_14(tmp_path, env_fn):
    folder = tmp_path / "r"
    settings = RunSettings(case=1, steps=512, eval_every=0, eval_episodes=4)
    run_training(settings, FAST, folder, env_fn=env_fn)
    kept = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert sorted(kept) == ["checkpoint.pt", "history.json", "policy.pt", "run.json"]
    message = (f"'{folder}' already holds a training run (run.json, history.json, checkpoint.pt, policy.pt): "
               "continue it with --resume, or replace it with --force")
    with pytest.raises(InvalidInputError) as refused:
        run_training(settings, FAST, folder, env_fn=env_fn)
    assert str(refused.value) == message
    assert {p.name: p.read_bytes() for p in folder.iterdir()} == kept
    with pytest.raises(InvalidInputError, match="give either --resume .* or --force .*, not both"):
        run_training(settings, FAST, folder, resume=True, force=True, env_fn=env_fn)
    (folder / "policy.pt").unlink()  # an unfinished run must not survive beside a new one
    replaced = run_training(settings.__class__(case=1, steps=1024, eval_every=0, eval_episodes=4), FAST, folder,
                            force=True, env_fn=env_fn)
    assert replaced.global_step == 1024
    assert read_run(folder)["settings"]["steps"] == 1024
    assert load_checkpoint(folder / "checkpoint.pt").trainer["global_step"] == 1024
    assert sorted(p.name for p in folder.iterdir()) == ["checkpoint.pt", "history.json", "policy.pt", "run.json"]
    (tmp_path / "empty").mkdir()
    (tmp_path / "empty" / "notes.txt").write_text("mine")
    run_training(settings, FAST, tmp_path / "empty", env_fn=env_fn)  # a folder without a run is fine
    assert (tmp_path / "empty" / "notes.txt").read_text() == "mine"


def test_read_run_errors(tmp_path):
    with pytest.raises(ModelFileError, match="is not a training run folder"):
        read_run(tmp_path)
    (tmp_path / "run.json").write_text("{")
    (tmp_path / "history.json").write_text("{}")
    with pytest.raises(ModelFileError, match="malformed run file"):
        read_run(tmp_path)


def test_plot_training_cli_writes_figure8(run_dir, tmp_path):
    folder, _ = run_dir
    out = tmp_path / "fig8.png"
    result = CliRunner().invoke(cli, ["plot-training", str(folder), str(folder), "-o", str(out), "--label", "a",
                                      "--label", "b"])
    assert result.exit_code == 0, result.output
    assert result.output == f"Wrote {out} (2 runs)\n"
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = CliRunner().invoke(cli, ["plot-training", str(folder), "-o", str(out), "--label", "a", "--label", "b"])
    assert bad.exit_code == 2 and "got 2 --label values for 1 runs" in bad.output
    missing = CliRunner().invoke(cli, ["plot-training", str(tmp_path), "-o", str(out)])
    assert missing.exit_code == 2 and "is not a training run folder (no run.json)" in missing.output
    for target in (out / "fig8.png", tmp_path / "fig8.xyz"):  # out is a file, not a folder; an unknown format
        refused = CliRunner().invoke(cli, ["plot-training", str(folder), "-o", str(target)])
        assert refused.exit_code == 2 and "Traceback" not in refused.output
        assert refused.stderr.startswith(f"Error: cannot write the training figure to {target}: ")
        assert len(refused.stderr.splitlines()) == 1
    assert not (tmp_path / "fig8.xyz").exists()
    json.loads((folder / "history.json").read_text())
