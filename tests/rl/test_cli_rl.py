"""The rl commands through click's runner on the real lifting env and the shipped policies."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("gymnasium")

from click.testing import CliRunner  # noqa: E402

from robocrane.cli import cli  # noqa: E402

JSON_KEYS = ["case", "episodes", "success", "xi_ac", "collision", "working_space", "timeout"]


def invoke(*args: str):
    return CliRunner().invoke(cli, list(args))


def test_evaluate_json_has_exactly_the_documented_fields():
    result = invoke("evaluate", "--case", "1", "--episodes", "8", "--seed", "5", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert list(data) == ["cases"] and len(data["cases"]) == 1
    row = data["cases"][0]
    assert list(row) == JSON_KEYS
    assert row["case"] == 1 and row["episodes"] == 8
    assert row["success"] + row["collision"] + row["working_space"] + row["timeout"] == pytest.approx(1.0)


def test_evaluate_table_sits_beside_the_papers_figures():
    result = invoke("evaluate", "--case", "2", "--episodes", "5")
    assert result.exit_code == 0, result.output
    assert result.output.startswith("Table 6: 5 scenarios of the test pool per case, shipped policies\n")
    row = next(line for line in result.output.splitlines() if line.strip().startswith("2 "))
    assert row.split()[2] == "0.97" and row.split()[4] == "0.74"  # the paper's case-2 success and xi_ac


def test_evaluate_rejects_case_and_all_and_bad_checkpoints(tmp_path):
    both = invoke("evaluate", "--case", "1", "--all")
    assert both.exit_code == 2 and "give either --case or --all, not both" in both.output
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")
    bad = invoke("evaluate", "--case", "1", "--checkpoint", str(junk))
    assert bad.exit_code == 2
    assert "cannot be read (truncated, corrupted or not a torch file)" in bad.output
    assert "Traceback" not in bad.output


def test_lift_prints_commands_and_draws(tmp_path):
    image = tmp_path / "lift.png"
    result = invoke("lift", "--case", "2", "--seed", "3", "-o", str(image), "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert data["case"] == 2 and data["seed"] == 3 and len(data["q_start"]) == 7
    assert data["steps"] and all(len(step["q"]) == 7 and len(step["action_m"]) == 3 for step in data["steps"])
    assert data["outcome"] in ("success", "collision", "working_space", "timeout")
    assert image.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = invoke("lift", "--case", "2", "--seed", "3")
    assert table.exit_code == 0
    assert table.output.startswith(f"Case 2, scenario seed 3: {len(data['steps'])} steps, ")


def test_lift_and_train_to_a_place_they_cannot_write_are_one_line(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    lift = invoke("lift", "--case", "1", "-o", str(blocker / "lift.png"))
    assert lift.exit_code == 2 and "Traceback" not in lift.output
    assert lift.stderr.splitlines() == [f"Error: cannot write the episode figure to {blocker / 'lift.png'}: "
                                        f"{blocker} exists and is not a folder"]
    train = invoke("train", "--case", "1", "--steps", "256", "-o", str(blocker / "run"))
    assert train.exit_code == 2 and "Traceback" not in train.output
    assert train.stderr.splitlines() == [f"Error: cannot create the run folder {blocker / 'run'}: "
                                         f"{blocker} exists and is not a folder"]


def test_train_writes_a_run_and_resumes(tmp_path):
    out = tmp_path / "run"
    args = ["train", "--case", "1", "--steps", "2048", "--eval-every", "0", "--eval-episodes", "4", "-o", str(out)]
    quick = ("--set", "num_envs=8", "--set", "num_steps=64", "--set", "demos=0")
    first = invoke(*args, *quick)
    assert first.exit_code == 0, first.output
    assert "Validation evaluation (4 scenarios)" in first.output
    assert {p.name for p in out.iterdir()} >= {"run.json", "history.json", "checkpoint.pt", "policy.pt"}
    args[4] = "3072"
    resumed = invoke(*args, *quick, "--resume")
    assert resumed.exit_code == 0, resumed.output
    history = json.loads((out / "history.json").read_text())
    assert [u["global_step"] for u in history["updates"]][-1] == 3072
    other = invoke(*args, "--resume")
    assert other.exit_code == 2 and "the PPO config differs" in other.output
    kept = {p.name: p.read_bytes() for p in out.iterdir()}
    forgot = invoke(*args, *quick)  # issue 14: --resume forgotten
    assert forgot.exit_code == 2 and forgot.stderr.splitlines() == [
        f"Error: '{out}' already holds a training run (run.json, history.json, checkpoint.pt, policy.pt): "
        "continue it with --resume, or replace it with --force"]
    assert {p.name: p.read_bytes() for p in out.iterdir()} == kept
    missing = tmp_path / "missing"
    refused = invoke(*args[:-1], str(missing), "--resume")
    assert refused.exit_code == 2 and not missing.exists()
    replaced = invoke(*args, *quick, "--force")
    assert replaced.exit_code == 0, replaced.output
    assert json.loads((out / "history.json").read_text())["updates"][-1]["global_step"] == 3072
    assert "nan" not in replaced.stderr and "validation 0." in replaced.stderr  # the evaluation at the end


def test_evaluate_and_lift_warn_when_the_checkpoint_is_of_another_case_issue_14():
    from robocrane.rl.shipped import shipped_policy_path

    case1 = str(shipped_policy_path(1))
    result = invoke("evaluate", "--case", "2", "--episodes", "2", "--checkpoint", case1)
    assert result.exit_code == 0, result.output
    assert result.stderr.splitlines() == [
        f"Warning: {case1} was trained on case 1, not case 2: its figures there are not the paper's comparison "
        "(Table 6 has one policy per case)"]
    assert invoke("evaluate", "--case", "1", "--episodes", "2", "--checkpoint", case1).stderr == ""
    lift = invoke("lift", "--case", "3", "--checkpoint", case1)
    assert lift.exit_code == 0 and lift.stderr.startswith(f"Warning: {case1} was trained on case 1, not case 3")


def test_lift_help_says_what_a_row_is_and_its_columns_line_up_issue_14():
    help_text = " ".join(invoke("lift", "--help").output.split())
    assert "Each row is one step of the environment (4 s)" in help_text and "within its velocity limit" in help_text
    table = invoke("lift", "--case", "2", "--seed", "3")
    assert table.exit_code == 0
    body = [line for line in table.stdout.splitlines()[4:] if line.strip()]
    assert len(body) >= 8
    # Every number of every row ends at the same column as the number above it.
    ends = [[m.end() for m in re.finditer(r"-?\d+\.\d+", line)] for line in body]
    assert all(row == ends[0] for row in ends), table.stdout


def test_lift_is_a_motion_within_the_joint_speeds_and_times_it_issue_15(tmp_path):
    # issue 15: on CraneLift-v1, steps 4 to 5 of this lift slewed 193.6 deg; now no step moves a joint more
    # than its velocity limit times the 4 s step, and --trajectory / --json time the lift within the speeds
    import robocrane

    crane = robocrane.copma510()
    out = tmp_path / "traj.csv"
    result = invoke("lift", "--case", "2", "--seed", "3", "--json", "--trajectory", str(out))
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    q = np.array([data["q_start"]] + [step["q"] for step in data["steps"]])
    assert np.all(np.abs(np.diff(q, axis=0)) <= crane.velocity_limits * 4.0)
    assert list(data)[-6:] == ["duration_s", "max_swing_deg", "max_utilization", "trajectory", "corners_tightened",
                               "refused_motions"]
    assert data["corners_tightened"] == 0 and data["refused_motions"] == 0  # checked against the site: clear
    t, qt = np.array(data["trajectory"]["t"]), np.array(data["trajectory"]["q"])
    assert t[0] == 0.0 and t[-1] == pytest.approx(data["duration_s"]) and qt.shape == (len(t), 7)
    np.testing.assert_allclose(qt[0], q[0], atol=1e-12)
    np.testing.assert_allclose(qt[-1], q[-1], atol=1e-12)
    assert 0.0 < data["max_swing_deg"] < 90.0 and 0.0 < data["max_utilization"] <= 1.0
    rows = out.read_text().splitlines()
    assert rows[0] == "t," + ",".join(f"q{i}" for i in range(1, 8)) + "," + ",".join(f"qd{i}" for i in range(1, 8))
    table = np.array([[float(v) for v in row.split(",")] for row in rows[1:]])
    np.testing.assert_allclose(table[:, 0], t, rtol=0, atol=1e-12)
    assert np.all(np.abs(table[:, 8:]) <= crane.velocity_limits * (1 + 1e-9))


def test_train_rejects_bad_overrides():
    unknown = invoke("train", "-o", "x", "--set", "batch=3")
    assert unknown.exit_code == 2 and "expected KEY=VALUE with KEY one of num_envs" in unknown.output
    typed = invoke("train", "-o", "x", "--set", "num_envs=many")
    assert typed.exit_code == 2 and "num_envs takes a int value, got 'many'" in typed.output
    bad = invoke("train", "-o", "x", "--set", "gamma=2")
    assert bad.exit_code == 2 and "gamma must lie in [0.0, 1.0]" in bad.output


def test_missing_torch_gives_the_install_hint():
    code = (
        "import sys; sys.modules['torch'] = None\n"
        "from robocrane.cli import main\n"
        "main(['evaluate', '--case', '1'])"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 1
    assert 'needs torch and gymnasium: pip install "robocrane[rl]"' in proc.stderr
    assert "Traceback" not in proc.stderr


def test_cli_import_does_not_import_torch():
    code = "import robocrane.cli, sys; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
