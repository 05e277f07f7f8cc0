"""The command-line contract over every command (issue 14), taken from the CLI's own command list.

Each command's help shows its examples; each example is run as a user would (inputs it names are provided
in a scratch folder) and then again against an unwritable stdout (/dev/full), a closed pipe, an unwritable
output path and an existing output. A new command is covered as soon as its help has an example. The
long-running commands are interrupted with SIGINT in their longest phase, as a subprocess.
"""

from __future__ import annotations

import importlib
import json
import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import click
import pytest

import robocrane
from robocrane.cli import COMMAND_MODULES, cli, main

ROOT = Path(__file__).resolve().parents[1]
#: Exit codes of docs/conventions.md.
DONE, BAD_INPUT, INTERRUPTED, CLOSED_PIPE = 0, 2, 130, 141
#: Options an example may take a long time with, and the small values the tests use instead.
QUICK = {"--steps": "512", "--episodes": "2", "--n": "2", "--scale": "0.25"}
#: Extra options that keep a command's example quick (a training update of 512 steps, 2 validation scenarios).
QUICK_EXTRA = {("train",): ["--set", "num_envs=8", "--set", "num_steps=64", "--set", "demos=0", "--eval-every", "0",
                            "--eval-episodes", "2"],
               ("env", "check"): ["--steps", "20"], ("sweep",): ["--cpus", "1"]}
#: The sweep example trains 4 x 300,000 steps: the tests give it a one-task sweep of one 512-step update instead.
QUICK_SWEEP = ('[grid]\nsteps = 512\nset = ["num_envs=8", "num_steps=64", "demos=0"]\n'
               '[run]\neval_every = 0\neval_episodes = 2\n')
OUTPUT_OPTIONS = ("-o", "--output", "--out", "--html")
#: A command with this option serves until Ctrl-C when its example writes no file (robocrane view): the test
#: sends it SIGINT after SERVE_S seconds, which is how such a command is done.
SERVE_OPTION, SERVE_S = "--port", 4.0
#: No example may run longer than this in these tests [s].
HUNG_S = 300.0


def _leaf_commands(group: click.Group, prefix: tuple[str, ...] = ()) -> Iterator[tuple[tuple[str, ...], Any]]:
    ctx = click.Context(group)  # (the robocrane group loads its commands' modules when asked for them)
    for name in sorted(group.list_commands(ctx)):
        command = group.get_command(ctx, name)
        if isinstance(command, click.Group):
            yield from _leaf_commands(command, (*prefix, name))
        else:
            yield (*prefix, name), command


def _examples(command: click.Command) -> list[list[str]]:
    """The invocations shown under "Example(s):" in the command's help, without the leading "robocrane"."""
    found, inside = [], False
    for line in (command.help or "").splitlines():
        text = line.strip()
        if text.startswith(("Example:", "Examples:")):
            inside, text = True, text.partition(":")[2].strip()
        elif not text.startswith("robocrane "):
            inside = False
        if inside and text.startswith("robocrane "):
            found.append(shlex.split(text.split("  ")[0])[1:])
    return found


COMMANDS = list(_leaf_commands(cli))
#: (command path, the example's arguments after the command path).
EXAMPLES = [(path, tuple(tokens[len(path):])) for path, command in COMMANDS for tokens in _examples(command)
            if tuple(tokens[:len(path)]) == path]


def _quick(path: tuple[str, ...], args: tuple[str, ...]) -> list[str]:
    out = list(args)
    for i, token in enumerate(out[:-1]):
        if token in QUICK:
            out[i + 1] = QUICK[token]
    return out + QUICK_EXTRA.get(path, [])


def _output(command: click.Command, args: list[str]) -> tuple[int, bool] | None:
    """Index of the output path in ``args`` and whether it names a folder; None without an output option."""
    for param in command.params:
        if isinstance(param, click.Option) and set(param.opts) & set(OUTPUT_OPTIONS):
            for i, token in enumerate(args[:-1]):
                if token in param.opts:
                    folder = isinstance(param.type, click.Path) and not param.type.file_okay
                    return i + 1, folder
    return None


def _serves(path: tuple[str, ...], args: list[str]) -> bool:
    command = dict(COMMANDS)[path]
    options = {opt for param in command.params if isinstance(param, click.Option) for opt in param.opts}
    return SERVE_OPTION in options and _output(command, args) is None


def test_every_command_shows_an_example_of_itself() -> None:
    missing = [" ".join(path) for path, command in COMMANDS if not _examples(command)]
    assert not missing, f"add an 'Example:' line to the help of: {', '.join(missing)}"
    wrong = [" ".join(tokens) for path, command in COMMANDS for tokens in _examples(command)
             if tuple(tokens[:len(path)]) != path]
    assert not wrong, f"examples that do not run their own command: {wrong}"
    assert len(COMMANDS) >= 13


@pytest.fixture(scope="session")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The files the examples read: the site file, CSV targets, a URDF, a timed trajectory, two training runs."""
    folder = tmp_path_factory.mktemp("inputs")
    shutil.copytree(ROOT / "examples", folder / "examples")
    (folder / "examples" / "sweep.toml").write_text(QUICK_SWEEP)
    (folder / "targets.csv").write_text("x,y,z\n6,2,8\n4,-3,6\n")
    robocrane.copma510().to_urdf(folder / "crane.urdf")
    try:
        import toppra  # noqa: F401
    except ImportError:
        pass
    else:  # the trajectory that plot-trajectory's example draws
        code, _, err = _run(["trajectory", str(folder / "examples" / "lift_path.csv"), "-o", str(folder / "traj.csv")],
                            folder / "trajectory.out")
        assert code == DONE, err
    try:
        import gymnasium  # noqa: F401
        import torch  # noqa: F401
    except ImportError:
        return folder
    try:  # the vision examples read a picture of setup 3's camera (robocrane detect view.png, pick --image)
        import numpy as np

        from robocrane.localization import Site
        from robocrane.vision import render, sample_scene
        site = Site.from_file(ROOT / "examples" / "vision_site.toml")
        picture = render(site, 3, sample_scene(site, 3, np.random.default_rng(3)), 3).image
        from PIL import Image

        Image.fromarray(picture).save(folder / "view.png")
    except ImportError:
        pass
    run = folder / "runs" / "ppo-s0"
    code, _, err = _run(["train", "--case", "1", "--steps", "512", *QUICK_EXTRA[("train",)], "-o", str(run)],
                        folder / "train.out")
    assert code == DONE, err
    shutil.copytree(run, folder / "runs" / "ppo-i-s0")
    return folder


@pytest.fixture(scope="session")
def ray_instance() -> Iterator[None]:
    """One local Ray instance for this process's sweep examples: a sweep uses a Ray connection the caller made,
    so the examples do not each start one (a start takes 5-10 s; tests/rl/test_sweep.py runs the command's own)."""
    try:
        import ray
    except ImportError:
        yield  # the example then says what to install, and is skipped
        return
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False, logging_level="warning")
    yield
    ray.shutdown()


@pytest.fixture
def workdir(inputs: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, request: pytest.FixtureRequest) -> Path:
    callspec = getattr(request.node, "callspec", None)
    if callspec is not None and callspec.params.get("path") == ("sweep",):
        request.getfixturevalue("ray_instance")
    shutil.copytree(inputs, tmp_path, dirs_exist_ok=True)
    monkeypatch.chdir(tmp_path)
    return tmp_path


class _Hung(BaseException):
    """An example ran longer than HUNG_S."""


def _alarm(signum: int, frame: Any) -> None:
    raise _PENDING[0]()


_PENDING: list[type[BaseException]] = [_Hung]


def _run(args: list[str], stdout: Path | IO[str], ctrl_c_after_s: float | None = None) -> tuple[int, str, str]:
    """Run ``robocrane ARGS`` in this process with stdout on a file (or an open stream): (code, stdout, stderr).

    With ``ctrl_c_after_s``, Ctrl-C arrives after that many seconds (a KeyboardInterrupt in the main thread).
    """
    handle = open(stdout, "w") if isinstance(stdout, Path) else stdout  # noqa: SIM115
    error_path = Path(os.environ.get("TMPDIR", "/tmp")) / f"robocrane-test-stderr-{os.getpid()}.txt"
    saved = sys.stdout, sys.stderr
    previous = signal.signal(signal.SIGALRM, _alarm)
    _PENDING[0] = _Hung if ctrl_c_after_s is None else KeyboardInterrupt
    signal.setitimer(signal.ITIMER_REAL, HUNG_S if ctrl_c_after_s is None else ctrl_c_after_s)
    with open(error_path, "w+") as errors:
        sys.stdout, sys.stderr = handle, errors
        try:
            main(args)
            code = 0
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0.0)
            signal.signal(signal.SIGALRM, previous)
            sys.stdout, sys.stderr = saved
            try:
                handle.close()
            except OSError:
                pass
        errors.seek(0)
        err = errors.read()
    error_path.unlink()
    out = stdout.read_text() if isinstance(stdout, Path) else ""
    return code, out, err


#: (command path, arguments) -> what the example printed on stdout, or why it was skipped.
_BASELINES: dict[tuple[str, ...], tuple[bool, str]] = {}


def _baseline(path: tuple[str, ...], args: list[str], workdir: Path, *, keep: bool = False) -> str:
    """Run the example as it is (it must succeed), once per session unless ``keep`` (then its output stays)."""
    key = (*path, *args)
    if key not in _BASELINES or keep:
        serving = _serves(path, args)
        code, out, err = _run([*path, *args], workdir / "baseline.out", SERVE_S if serving else None)
        skipped = code != DONE and "pip install" in err
        assert skipped or code == (INTERRUPTED if serving else DONE), err
        _BASELINES[key] = (skipped, err.strip() if skipped else out)
        where = _output(dict(COMMANDS)[path], args)
        if where is not None and not keep and not skipped:
            target = workdir / args[where[0]]
            shutil.rmtree(target) if target.is_dir() else target.unlink()
    skipped, text = _BASELINES[key]
    if skipped:
        pytest.skip(text)
    return text


def _error_lines(err: str) -> list[str]:
    assert "Traceback" not in err
    return [line for line in err.splitlines() if line.startswith("Error")]


@pytest.mark.parametrize(("path", "example"), EXAMPLES, ids=[" ".join(p + e) for p, e in EXAMPLES])
def test_unwritable_stdout_is_one_line_and_exit_2(path: tuple[str, ...], example: tuple[str, ...],
                                                  workdir: Path) -> None:
    args = _quick(path, example)
    printed = _baseline(path, args, workdir)
    code, _, err = _run([*path, *args], open("/dev/full", "w"), SERVE_S if _serves(path, args) else None)  # noqa: SIM115
    if not printed:  # nothing goes to stdout: nothing to fail
        assert code == DONE, err
        return
    assert code == BAD_INPUT, err
    assert _error_lines(err) == ["Error: cannot write stdout: No space left on device"]
    assert err.splitlines()[-1].startswith("Error")


@pytest.mark.parametrize(("path", "example"), EXAMPLES, ids=[" ".join(p + e) for p, e in EXAMPLES])
def test_a_closed_pipe_ends_quietly(path: tuple[str, ...], example: tuple[str, ...], workdir: Path) -> None:
    args = _quick(path, example)
    printed = _baseline(path, args, workdir)
    read, write = os.pipe()
    os.close(read)  # the reader is gone, as after `| head -1`
    code, _, err = _run([*path, *args], os.fdopen(write, "w"), SERVE_S if _serves(path, args) else None)
    assert code == (CLOSED_PIPE if printed else DONE), err
    assert _error_lines(err) == []


OUTPUT_EXAMPLES = [(p, e) for p, e in EXAMPLES if _output(dict(COMMANDS)[p], list(e)) is not None]


def _output_args(path: tuple[str, ...], example: tuple[str, ...]) -> tuple[list[str], tuple[int, bool]]:
    """An example's quick arguments and where its output option's value sits (index, whether a folder)."""
    args = _quick(path, example)
    where = _output(dict(COMMANDS)[path], args)
    assert where is not None
    return args, where


@pytest.mark.parametrize(("path", "example"), OUTPUT_EXAMPLES, ids=[" ".join(p + e) for p, e in OUTPUT_EXAMPLES])
def test_an_unwritable_output_path_is_one_line_and_exit_2(path: tuple[str, ...], example: tuple[str, ...],
                                                          workdir: Path) -> None:
    args, where = _output_args(path, example)
    blocker = workdir / "a-file"
    blocker.write_text("not a folder")
    args[where[0]] = str(blocker / Path(args[where[0]]).name)
    before = sorted(p.name for p in workdir.iterdir())
    code, out, err = _run([*path, *args], workdir / "stdout.txt")
    assert code == BAD_INPUT, err
    assert err.splitlines() == _error_lines(err)
    assert len(err.splitlines()) == 1 and str(blocker) in err
    assert sorted(p.name for p in workdir.iterdir()) == sorted([*before, "stdout.txt"])


def _snapshot(path: Path) -> dict[str, bytes]:
    if path.is_file():
        return {path.name: path.read_bytes()}
    return {str(p.relative_to(path)): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


@pytest.mark.parametrize(("path", "example"), OUTPUT_EXAMPLES, ids=[" ".join(p + e) for p, e in OUTPUT_EXAMPLES])
def test_an_existing_output_is_replaced_whole_or_kept(path: tuple[str, ...], example: tuple[str, ...],
                                                      workdir: Path) -> None:
    args, where = _output_args(path, example)
    target = workdir / args[where[0]]
    if where[1]:  # a folder: the example's own output is the existing one
        _baseline(path, args, workdir, keep=True)
    else:
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(b"old content")
    before = _snapshot(target)
    code, _, err = _run([*path, *args], workdir / "again.out")
    leftovers = [p.name for p in target.parent.rglob("*.tmp")]
    assert leftovers == []
    if code == BAD_INPUT:  # refused: the old output is untouched and the message names it
        assert _snapshot(target) == before and len(_error_lines(err)) == 1 and args[where[0]] in err
    else:
        assert code == DONE, err
        assert target.exists() and (where[1] or target.read_bytes() != b"old content")


# -- interrupts ------------------------------------------------------------------------------------
#: Runs the CLI with one function wrapped so that a marker file appears when the phase begins; PAUSE
#: seconds are slept after the wrapped call returns (inside the phase that called it).
PHASE = """
import functools, importlib, signal, sys, time
from pathlib import Path
signal.signal(signal.SIGINT, signal.default_int_handler)  # a background job may start with SIGINT ignored
target, marker, pause, *args = sys.argv[1:]
if target != "-":
    module_name, _, dotted = target.partition(":")
    owner = importlib.import_module(module_name)
    *path, name = dotted.split(".")
    for part in path:
        owner = getattr(owner, part)
    original = getattr(owner, name)
    def wrapped(*a, **k):
        Path(marker).touch()
        result = original(*a, **k)
        time.sleep(float(pause))
        return result
    setattr(owner, name, wrapped)
from robocrane.cli import main
main(args)
"""


def _interrupt(args: list[str], cwd: Path, ready: Any, target: str = "-", pause: float = 0.0,
               settle_s: float = 0.3, ready_within_s: float = 120.0) -> tuple[int, str]:
    """Start ``robocrane ARGS``, wait until ``ready()`` holds, send SIGINT: (exit code, stdout + stderr)."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    marker = cwd / "phase-started"
    process = subprocess.Popen([sys.executable, "-c", PHASE, target, str(marker), str(pause), *args], cwd=cwd,
                               env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.monotonic() + ready_within_s
    while not ready(marker):
        assert process.poll() is None, process.communicate()[0]
        if time.monotonic() >= deadline:  # stop it as a user would (a sweep then stops its Ray instance), then fail
            process.send_signal(signal.SIGINT)
            try:
                process.communicate(timeout=60)
            except subprocess.TimeoutExpired:
                process.kill()
                process.communicate()
            raise AssertionError("the command never reached the phase")
        time.sleep(0.01)
    time.sleep(settle_s)
    process.send_signal(signal.SIGINT)
    try:
        output, _ = process.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        process.kill()
        output, _ = process.communicate()
        raise AssertionError(f"still running 60 s after SIGINT; its output: {output}") from None
    return process.returncode, output


def _check_interrupted(code: int, output: str) -> str:
    assert code == INTERRUPTED, output
    assert "Traceback" not in output
    lines = output.splitlines()
    assert len(lines) == 1 and lines[0].startswith("Interrupted"), output
    return lines[0]


def test_interrupting_batch_ik_while_it_writes_keeps_the_old_file(tmp_path: Path) -> None:
    rows = "\n".join(f"{6 + (i % 50) * 0.1},{2 - (i % 7) * 0.2},{8 + (i % 11) * 0.1}" for i in range(4_000))
    (tmp_path / "targets.csv").write_text("x,y,z\n" + rows + "\n")
    (tmp_path / "out.csv").write_text("old solutions\n")
    # The longest phase is the write: each row's reason field is formatted there; a pause of 1 ms a row holds the
    # command in it (the header is already in the temporary file) until the interrupt.
    code, output = _interrupt(["ik", "--batch", "targets.csv", "-o", "out.csv"], tmp_path, Path.exists,
                              target="robocrane.commands.ik:csv_field", pause=0.001, settle_s=0.2)
    assert _check_interrupted(code, output) == "Interrupted"
    assert (tmp_path / "out.csv").read_text() == "old solutions\n"
    assert list(tmp_path.glob("*.tmp")) + list(tmp_path.glob(".*.tmp")) == []


def test_interrupting_workspace_inside_its_write_keeps_the_old_image(tmp_path: Path) -> None:
    (tmp_path / "ws.png").write_bytes(b"old image")
    # The pause holds the command after matplotlib wrote the temporary file, before it is renamed.
    code, output = _interrupt(["workspace", "-o", "ws.png"], tmp_path, Path.exists,
                              target="matplotlib.figure:Figure.savefig", pause=60.0)
    _check_interrupted(code, output)
    assert (tmp_path / "ws.png").read_bytes() == b"old image"
    assert [p.name for p in tmp_path.iterdir() if p.name != "phase-started"] == ["ws.png"]


def test_interrupting_training_keeps_the_run_resumable(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("gymnasium")
    run = tmp_path / "run"
    quick = QUICK_EXTRA[("train",)]
    first, _, err = _run(["train", "--case", "1", "--steps", "512", *quick, "-o", str(run)], tmp_path / "first.out")
    assert first == DONE, err
    kept = {name: (run / name).read_bytes() for name in ("checkpoint.pt", "policy.pt", "history.json")}
    code, output = _interrupt(["train", "--case", "1", "--steps", "100000000", *quick, "-o", "run", "--resume"],
                              tmp_path, Path.exists, target="robocrane.rl.runs:train")
    line = _check_interrupted(code, output)
    assert line.startswith("Interrupted: training stopped ")
    assert line.endswith("--resume continues the run in run from its last checkpoint")
    assert {name: (run / name).read_bytes() for name in kept} == kept
    assert json.loads((run / "run.json").read_text())["settings"]["steps"] == 100_000_000
    assert sorted(p.name for p in run.iterdir()) == ["checkpoint.pt", "history.json", "policy.pt", "run.json"]


def test_interrupting_evaluate_is_one_line(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("gymnasium")
    code, output = _interrupt(["evaluate", "--case", "1", "--episodes", "100000", "--seed", "5"], tmp_path, Path.exists,
                              target="robocrane.rl.evaluation:evaluate", settle_s=1.5)  # past the envs' setup
    _check_interrupted(code, output)


def test_interrupting_an_ompl_search_is_one_line(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    pytest.importorskip("ompl")
    # RRT* searches for its whole time limit: the interrupt lands inside OMPL's C++ search, in a validity check
    code, output = _interrupt(["benchmark", "--cases", "1", "--episodes", "1", "--planners", "rrtstar",
                               "--time-limit", "600"], tmp_path, Path.exists,
                              target="robocrane.planning.ompl_planners:ompl_plan", settle_s=1.0)
    _check_interrupted(code, output)


def test_interrupting_env_check_is_one_line(tmp_path: Path) -> None:
    pytest.importorskip("gymnasium")
    # The longest phase is the rollout: the marker is the first step (check_env's own steps come first).
    code, output = _interrupt(["env", "check", "--case", "1", "--steps", "100000000"], tmp_path, Path.exists,
                              target="robocrane.env:CraneLiftEnv.step", settle_s=1.0)
    _check_interrupted(code, output)


def test_interrupting_a_sweep_keeps_what_finished(tmp_path: Path) -> None:
    pytest.importorskip("ray")
    pytest.importorskip("torch")
    tiny = 'set = ["num_envs=8", "num_steps=64", "demos=0"]\n'
    (tmp_path / "s.toml").write_text(f"[[grid]]\nsteps = 512\n{tiny}[[grid]]\nsteps = 100000000\n{tiny}"
                                     "[run]\neval_every = 0\neval_episodes = 2\n")
    summary = tmp_path / "out" / "summary.json"

    def one_finished(marker: Path) -> bool:
        return summary.is_file() and '"finished"' in summary.read_text()

    # A Ray start, a worker's imports and one task come first: minutes on a loaded machine.
    code, output = _interrupt(["sweep", "s.toml", "-o", "out", "--cpus", "2"], tmp_path, one_finished, settle_s=1.0,
                              ready_within_s=HUNG_S)
    line = _check_interrupted(code, output)
    assert line == (f"Interrupted: sweep stopped: 1 of 2 tasks finished, 0 failed ({summary.resolve()}); "
                    "run it again to run the rest")
    statuses = {e["settings"]["steps"]: e["status"] for e in json.loads(summary.read_text())["tasks"]}
    assert statuses == {512: "finished", 100_000_000: "pending"}


def test_batch_ik_into_head_ends_quietly_issue_14(tmp_path: Path) -> None:
    rows = "\n".join(f"{6 + (i % 50) * 0.1},2,8" for i in range(5000))  # about 1 MB of CSV: more than a pipe holds
    (tmp_path / "t.csv").write_text("x,y,z\n" + rows + "\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, [str(ROOT), os.environ.get("PYTHONPATH")]))}
    process = subprocess.Popen([sys.executable, "-m", "robocrane", "ik", "--batch", "t.csv"], cwd=tmp_path, env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert process.stdout is not None and process.stderr is not None
    head = [process.stdout.readline() for _ in range(2)]  # what `| head -2` reads before it exits
    process.stdout.close()
    errors = process.stderr.read()
    assert process.wait(timeout=120) == CLOSED_PIPE
    assert head[0].startswith("x,y,z,success") and head[1].startswith("6.0,2.0,8.0,true")
    assert errors == ""


# -- the exit-code table ---------------------------------------------------------------------------
def test_the_exit_code_table_in_the_docs_is_the_cli_s() -> None:
    import robocrane.cli as cli_module

    text = (ROOT / "docs" / "conventions.md").read_text().partition("## Errors and exit codes")[2]
    table = dict(re.findall(r"^\| (\d+) \| ([^|]+) \|", text.partition("\n## ")[0], flags=re.MULTILINE))
    assert set(table) == {"0", "1", "2", "130", "141"}
    assert (cli_module.EXIT_FAILURE, cli_module.EXIT_USAGE, cli_module.EXIT_INTERRUPTED,
            cli_module.EXIT_CLOSED_PIPE) == (1, 2, 130, 141)


def test_the_command_table_names_each_module_s_commands() -> None:
    for module, names in COMMAND_MODULES.items():
        group = click.Group()
        importlib.import_module(f"robocrane.commands.{module}").register(group)
        assert tuple(group.commands) == names, module
    assert sorted(cli.list_commands(click.Context(cli))) == sorted(n for ns in COMMAND_MODULES.values() for n in ns)


def test_ik_imports_only_its_own_command_module() -> None:
    # A fresh interpreter: `robocrane ik` registers the ik module's commands, not the RL, planning, env ... ones.
    code = ("import sys; from robocrane.cli import main\n"
            "try:\n    main(['ik', '6', '2', '8', '--json'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith('robocrane.commands.')), file=sys.stderr)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    loaded = done.stderr.strip().splitlines()[-1]
    assert "robocrane.commands.ik" in loaded
    for other in ("rl", "planning", "env", "sweep", "view", "vision", "motion", "localization", "kinematics"):
        assert f"robocrane.commands.{other}'" not in loaded, other
