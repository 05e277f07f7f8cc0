"""Sweep files: the grid's product, its forms of ``set``, and one clear error (exit 2) for each bad file."""

from __future__ import annotations

import subprocess
import sys

import pytest
from click.testing import CliRunner

from robocrane.cli import cli
from robocrane.errors import ModelFileError
from robocrane.rl.sweep_file import SweepTask, load_sweep, parse_sweep


def ids(text: str) -> list[str]:
    return [task.id for task in parse_sweep(text, "s.toml").tasks]


def test_the_grid_is_the_product_of_its_keys_in_id_order():
    text = '[grid]\ncase = [1, 3]\nseed = [0, 1, 2]\npreset = ["ppo", "default"]\nsteps = [1000, 2000]\n'
    got = ids(text)
    assert len(got) == 2 * 3 * 2 * 2 == len(set(got))
    assert got[:3] == ["case1/ppo/steps1000/seed0", "case1/ppo/steps1000/seed1", "case1/ppo/steps1000/seed2"]
    assert got[-1] == "case3/default/steps2000/seed2"


def test_a_single_value_and_the_defaults_make_one_task():
    (task,) = parse_sweep("[grid]\n", "s.toml").tasks
    assert task == SweepTask(case=1, seed=0, preset="default", steps=300_000)  # robocrane train's defaults
    assert task.eval_every == 20_000 and task.eval_episodes == 100 and task.stop_at is None


def test_set_as_one_text_one_combination_or_a_list_of_combinations():
    base = "[grid]\nsteps = 10\n"
    assert ids(base + 'set = "hidden=32"') == ["case1/default+hidden=32/steps10/seed0"]
    # a list of texts is applied together; the texts are sorted by field and written canonically
    assert ids(base + 'set = ["obs_norm=on", "hidden=32"]') == ["case1/default+hidden=32+obs_norm=true/steps10/seed0"]
    assert ids(base + 'set = [[], ["adam_eps=1e-8"], ["norm_adv=0"]]') == [
        "case1/default/steps10/seed0", "case1/default+adam_eps=1e-08/steps10/seed0",
        "case1/default+norm_adv=false/steps10/seed0"]
    assert ids(base + "set = []") == ["case1/default/steps10/seed0"]


def test_several_grids_make_their_union_each_task_once():
    text = ('[[grid]]\nseed = [0, 1]\nsteps = 10\n[[grid]]\nseed = [1, 2]\nsteps = 10\n'
            '[[grid]]\npreset = "ppo"\nsteps = 10\nset = ["init_log_std=-1"]\n')
    assert ids(text) == ["case1/default/steps10/seed0", "case1/default/steps10/seed1", "case1/default/steps10/seed2",
                         "case1/ppo+init_log_std=-1.0/steps10/seed0"]


def test_the_run_table_sets_every_task():
    text = ("[grid]\nseed = [0, 1]\n[run]\neval_every = 0\neval_episodes = 8\ncheckpoint_every = 5\nstop_at = 1\n"
            "test_episodes = 0\n")
    tasks = parse_sweep(text, "s.toml").tasks
    assert {(t.eval_every, t.eval_episodes, t.checkpoint_every, t.stop_at) for t in tasks} == {(0, 8, 5, 1.0)}
    assert tasks[0].settings() == {"case": 1, "seed": 0, "preset": "default", "steps": 300_000, "set": [],
                                   "eval_every": 0, "eval_episodes": 8, "checkpoint_every": 5, "stop_at": 1.0,
                                   "test_episodes": 0}


def test_known_presets_are_the_callers_choice():
    sweep = parse_sweep('[grid]\npreset = ["sb3-defaults", "sb3-matched"]\n', "s.toml",
                        presets=("sb3-defaults", "sb3-matched"))
    assert [t.preset for t in sweep.tasks] == ["sb3-defaults", "sb3-matched"]
    with pytest.raises(ModelFileError, match="unknown preset 'default'; choose one of sb3-defaults"):
        parse_sweep("[grid]\n", "s.toml", presets=("sb3-defaults",))


BAD_FILES = {
    "malformed TOML": ("[grid\ncase = 1", "sweep file {f} is not valid TOML: "),
    "no grid": ("[run]\neval_every = 1\n", "{f}: missing table [grid] (keys case, seed, preset, steps, set)"),
    "unknown top-level key": ("[grid]\n[runs]\n", "{f}: unknown key(s) runs; the keys are grid, run"),
    "unknown grid key": ("[grid]\nseeds = [0, 1]\n", "{f} [grid]: unknown key(s) seeds; the keys are case, seed, "
                                                     "preset, steps, set"),
    "unknown run key": ("[grid]\n[run]\nevery = 3\n", "{f} [run]: unknown key(s) every; the keys are eval_every"),
    "unknown preset": ('[grid]\npreset = ["default", "ppo2"]\n', "{f} [grid]: unknown preset 'ppo2'; choose one of "
                                                                 "default, ppo-i, ppo, a2c"),
    "empty grid": ("[grid]\nseed = []\n", "{f} [grid]: seed is an empty list, so the grid has no tasks"),
    "a case out of range": ("[grid]\ncase = [1, 5]\n", "{f} [grid]: case takes a case number 1-4 or a list of them, "
                                                       "got 5"),
    "a text for a number": ('[grid]\nsteps = "many"\n', "{f} [grid]: steps takes a step count (>= 1) or a list of "
                                                        "them, got 'many'"),
    "a boolean seed": ("[grid]\nseed = true\n", "{f} [grid]: seed takes a seed (a whole number >= 0) or a list"),
    "a negative seed": ("[grid]\nseed = -1\n", "{f} [grid]: seed takes a seed (a whole number >= 0)"),
    "a number for set": ("[grid]\nset = 3\n", "{f} [grid]: set takes FIELD=VALUE texts, a list of them or a list"),
    "set mixing texts and lists": ('[grid]\nset = ["hidden=8", ["hidden=16"]]\n', "{f} [grid]: set mixes texts "
                                                                                  "and lists"),
    "an unknown field": ('[grid]\nset = ["batch=3"]\n', "{f} [grid] set: expected KEY=VALUE with KEY one of "
                                                        "num_envs, "),
    "a value of the wrong type": ('[grid]\nset = ["hidden=wide"]\n', "{f} [grid] set: hidden takes a int value, "
                                                                     "got 'wide'"),
    "a path as a value": ('[grid]\nset = ["activation=../x"]\n', "{f} [grid] set: 'activation=../x': a value is "
                                                                 "a name or a number"),
    "a grid that is not a table": ("grid = 3\n", "{f} [grid]: must be a table of case, seed, preset, steps, set"),
    "a bad stop_at": ("[grid]\n[run]\nstop_at = 1.5\n", "{f} [run]: stop_at takes a success ratio in [0, 1], "
                                                        "got 1.5"),
    "a negative eval_every": ("[grid]\n[run]\neval_every = -1\n", "{f} [run]: eval_every takes a whole number >= 0"),
    "more test scenarios than the pool": ("[grid]\n[run]\ntest_episodes = 1001\n",
                                          "{f} [run]: test_episodes takes at most 1000 (the pool's scenarios)"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_a_bad_sweep_file_is_one_clear_error_exit_2(case, tmp_path):
    text, message = BAD_FILES[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ModelFileError) as info:
        load_sweep(path)
    assert str(info.value).startswith(message.format(f=path)), str(info.value)
    result = CliRunner().invoke(cli, ["sweep", str(path), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2
    assert result.output == f"Error: {info.value}\n"
    assert not (tmp_path / "out").exists()  # refused before anything is written


def test_a_missing_file_is_named():
    result = CliRunner().invoke(cli, ["sweep", "no/such.toml", "-o", "out"])
    assert result.exit_code == 2 and result.output == "Error: sweep file not found: no/such.toml\n"


def test_a_bad_file_from_the_shell_prints_no_traceback(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[grid]\nseed = []\n")
    proc = subprocess.run([sys.executable, "-m", "robocrane", "sweep", str(path), "-o", str(tmp_path / "o")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr.count("\n") == 1 and "seed is an empty list" in proc.stderr


def test_the_shipped_sweep_files_read(request):
    root = request.config.rootpath
    for path in [root / "examples" / "sweep.toml", *sorted((root / "tools" / "sweeps").glob("*.toml"))]:
        presets = ("sb3-defaults", "sb3-matched", "sb3-matched-relu") if path.name == "sb3.toml" else None
        sweep = load_sweep(path) if presets is None else load_sweep(path, presets)
        assert sweep.tasks, path
